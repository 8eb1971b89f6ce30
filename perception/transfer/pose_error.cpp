#include "perception/transfer/pose_error.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "perception/core/error.h"

namespace meshgrasp {

double RotationAngle(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0));
}

double AddS(const std::vector<Eigen::Vector3d>& points_O, const Eigen::Isometry3d& X_a,
            const Eigen::Isometry3d& X_b) {
  MESHGRASP_DEMAND(!points_O.empty());
  std::vector<Eigen::Vector3d> b(points_O.size());
  for (size_t i = 0; i < points_O.size(); ++i) b[i] = X_b * points_O[i];
  // Brute force: model samples are a few thousand, so this stays in the milliseconds.
  double sum = 0.0;
  for (const Eigen::Vector3d& p_O : points_O) {
    const Eigen::Vector3d p = X_a * p_O;
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& q : b) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(points_O.size());
}

PoseError ComputePoseError(const ObjectModel& model, const std::vector<Eigen::Vector3d>& points_O,
                           const Eigen::Isometry3d& X_CO_estimate,
                           const Eigen::Isometry3d& X_CO_true) {
  PoseError error;
  const Symmetry& symmetry = model.symmetry;
  const Eigen::Matrix3d& R_est = X_CO_estimate.linear();
  const Eigen::Matrix3d& R_true = X_CO_true.linear();
  switch (symmetry.type) {
    case Symmetry::Type::kNone:
      error.rotation_rad = RotationAngle(R_est.transpose() * R_true);
      error.translation_m = (X_CO_estimate.translation() - X_CO_true.translation()).norm();
      break;
    case Symmetry::Type::kContinuous: {
      // Rotations about the axis are invisible: compare where the axis and its point go.
      const Eigen::Vector3d axis_est = R_est * symmetry.axis_O;
      const Eigen::Vector3d axis_true = R_true * symmetry.axis_O;
      const double cosine = axis_est.dot(axis_true);
      error.rotation_rad =
          std::acos(std::clamp(symmetry.flip ? std::abs(cosine) : cosine, -1.0, 1.0));
      error.translation_m =
          (X_CO_estimate * symmetry.point_O - X_CO_true * symmetry.point_O).norm();
      break;
    }
    case Symmetry::Type::kDiscrete: {
      // X_true o S for each symmetry S (identity included); S fixes point_O.
      const Eigen::Vector3d& c = symmetry.point_O;
      error.rotation_rad = RotationAngle(R_est.transpose() * R_true);
      error.translation_m = (X_CO_estimate.translation() - X_CO_true.translation()).norm();
      for (const Eigen::Matrix3d& S : symmetry.rotations) {
        const double rotation = RotationAngle(R_est.transpose() * R_true * S);
        if (rotation < error.rotation_rad) {
          error.rotation_rad = rotation;
          const Eigen::Vector3d t = X_CO_true.translation() + R_true * (c - S * c);
          error.translation_m = (X_CO_estimate.translation() - t).norm();
        }
      }
      break;
    }
  }
  error.add_s_m = AddS(points_O, X_CO_estimate, X_CO_true);
  MESHGRASP_DEMAND(model.diameter_m > 0.0);
  error.add_s_relative = error.add_s_m / model.diameter_m;
  error.add_s_pass = error.add_s_relative < 0.1;
  error.strict_pass =
      error.rotation_rad < kStrictRotationRad && error.translation_m < kStrictTranslationM;
  return error;
}

}  // namespace meshgrasp
