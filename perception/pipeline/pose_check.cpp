#include "perception/pipeline/pose_check.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "perception/core/error.h"
#include "perception/registration/alignment_score.h"

namespace meshgrasp {
namespace {

// The 2nd to 98th percentile span of the points along their principal axis; 0 for fewer than
// three points.
double PrincipalExtent(const PointCloud& cloud) {
  const size_t n = cloud.size();
  if (n < 3) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : cloud.points) mean += p;
  mean /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : cloud.points) {
    covariance.noalias() += (p - mean) * (p - mean).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return 0.0;
  const Eigen::Vector3d axis = solver.eigenvectors().col(2);  // eigenvalues ascend
  std::vector<double> along(n);
  for (size_t i = 0; i < n; ++i) along[i] = axis.dot(cloud.points[i] - mean);
  const size_t lo = static_cast<size_t>(0.02 * (n - 1));
  const size_t hi = static_cast<size_t>(0.98 * (n - 1));
  std::nth_element(along.begin(), along.begin() + lo, along.end());
  const double low = along[lo];
  std::nth_element(along.begin(), along.begin() + hi, along.end());
  return along[hi] - low;
}

}  // namespace

void PoseCheckOptions::Validate() const {
  const auto check = [](bool ok, const char* field, double value) {
    if (!ok) throw InputError("PoseCheckOptions", field, "invalid value " + std::to_string(value));
  };
  check(std::isfinite(free_space_m) && free_space_m > 0.0, "free_space_m", free_space_m);
  check(max_seen_through >= 0.0 && max_seen_through <= 1.0, "max_seen_through", max_seen_through);
  check(min_counted_points >= 0, "min_counted_points", min_counted_points);
  check(std::isfinite(max_extent_ratio) && max_extent_ratio > 0.0, "max_extent_ratio",
        max_extent_ratio);
  check(std::isfinite(extent_margin_m) && extent_margin_m >= 0.0, "extent_margin_m",
        extent_margin_m);
}

PoseCheck CheckPose(const RgbdFrame& frame, const PointCloud& model_M, double model_diameter_m,
                    const PointCloud& segment_C, const Eigen::Isometry3d& X_CM,
                    const PoseCheckOptions& options) {
  PoseCheck check;
  check.model_diameter_m = model_diameter_m;
  if (!options.enabled) return check;
  std::vector<int> every(model_M.size());
  std::iota(every.begin(), every.end(), 0);
  const FreeSpaceCounts counts = CountFreeSpace(frame, model_M, every, X_CM, options.free_space_m);
  check.supported = counts.supported;
  check.violated = counts.violated;
  const int counted = counts.supported + counts.violated;
  check.seen_through = counted > 0 ? static_cast<double>(counts.violated) / counted : 0.0;
  check.segment_extent_m = PrincipalExtent(segment_C);
  if (counted >= options.min_counted_points && check.seen_through > options.max_seen_through) {
    check.passed = false;
    check.reason = "seen_through";
  } else if (check.segment_extent_m >
             options.max_extent_ratio * model_diameter_m + options.extent_margin_m) {
    check.passed = false;
    check.reason = "larger_than_model";
  }
  return check;
}

}  // namespace meshgrasp
