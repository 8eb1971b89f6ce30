#pragma once
// Pose-error metrics that respect an object's symmetry: rotation and translation error, and
// ADD-S (Hinterstoisser et al. 2012: mean distance from each model point under the estimate to
// the closest model point under the truth), judged against the object's diameter.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "perception/model/object_model.h"

namespace meshgrasp {

struct PoseError {
  double rotation_rad = 0.0;   ///< smallest over the symmetry; for a continuous symmetry, the
                               ///< angle between the symmetry axis under both poses (either
                               ///< way round when the symmetry flips, Symmetry::flip)
  double translation_m = 0.0;  ///< of the symmetry's fixed point (the frame origin if none)
  double add_s_m = 0.0;
  double add_s_relative = 0.0;  ///< add_s_m / diameter
  bool add_s_pass = false;      ///< add_s_m < 0.1 * diameter (the common threshold)
  /// rotation_rad < kStrictRotationRad and translation_m < kStrictTranslationM: the strict
  /// criterion, which ADD-S's 0.1 x diameter is not (a box a quarter turn off can pass ADD-S).
  bool strict_pass = false;
};

/// The strict criterion's bounds: 5 degrees and 1 cm (the project's choice; the paper scores
/// grasp regions, not poses).
inline constexpr double kStrictRotationRad = 5.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kStrictTranslationM = 0.01;

/// Errors of X_CO_estimate against X_CO_true for `model`, ADD-S over `points_O` (surface
/// samples of the model; the more, the closer to the continuous metric).
PoseError ComputePoseError(const ObjectModel& model, const std::vector<Eigen::Vector3d>& points_O,
                           const Eigen::Isometry3d& X_CO_estimate,
                           const Eigen::Isometry3d& X_CO_true);

/// Rotation angle of R (radians, in [0, pi]).
double RotationAngle(const Eigen::Matrix3d& R);

/// ADD-S: mean over p in points of min over q in points |X_a p - X_b q|.
double AddS(const std::vector<Eigen::Vector3d>& points_O, const Eigen::Isometry3d& X_a,
            const Eigen::Isometry3d& X_b);

}  // namespace meshgrasp
