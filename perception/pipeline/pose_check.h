#pragma once
// The pose check that lets a class stand: a registered model must not contradict the depth image
// nor be far smaller than the segment. A classifier trained on synthetic images names a real
// bowl "bottle" and registration fits a bottle along the bowl's rim; the posed bottle then claims
// surface where the camera sees the table behind it, and no bottle is as wide as the bowl. Such a
// segment is background (DetectWithClassifier, and the grasp trial's class decision).

#include <Eigen/Geometry>
#include <string>

#include "perception/frame/camera.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {

struct PoseCheckOptions {
  bool enabled = true;  ///< false: every registered class stands (the paper: no check)
  /// The free-space test's distance (CountFreeSpace), looser than the registration judge's
  /// (FastRansacOptions::free_space_m): real depth is noisier than its model and its edges bleed.
  double free_space_m = 0.02;
  /// The most of the posed model's facing points with a reading that may see through it
  /// (violated / (supported + violated)), in [0, 1].
  double max_seen_through = 0.3;
  /// Fewer facing points with a reading than this say nothing (an object almost all hidden).
  int min_counted_points = 30;
  /// The segment's extent (the 2nd to 98th percentile span of its points along their principal
  /// axis) may exceed the model's diameter by this factor, > 0.
  double max_extent_ratio = 1.3;
  double extent_margin_m = 0.01;  ///< ... plus this, for the depth noise at a segment's edge

  /// Throws InputError naming "PoseCheckOptions" and the field.
  void Validate() const;
};

struct PoseCheck {
  bool passed = true;
  int supported = 0;              ///< facing model points the depth confirms (CountFreeSpace)
  int violated = 0;               ///< facing model points the camera sees through
  double seen_through = 0.0;      ///< violated / (supported + violated), 0 when none counted
  double segment_extent_m = 0.0;  ///< the segment's principal span
  double model_diameter_m = 0.0;
  /// Why it failed: "seen_through" or "larger_than_model"; empty when it passed.
  std::string reason;
};

/// Checks the model posed at X_CM (its cloud `model_M` in M, with normals) against `frame` and
/// the segment's cloud `segment_C` (camera frame C). Always passes when options.enabled is off.
PoseCheck CheckPose(const RgbdFrame& frame, const PointCloud& model_M, double model_diameter_m,
                    const PointCloud& segment_C, const Eigen::Isometry3d& X_CM,
                    const PoseCheckOptions& options);

}  // namespace meshgrasp
