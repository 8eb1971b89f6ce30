#include "perception/registration/ransac_hypothesis.h"

namespace meshgrasp {

RegistrationResult RefineHypothesis(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                                    const Hypothesis& hypothesis, const IcpOptions& icp,
                                    double min_fitness, bool point_to_plane) {
  RegistrationResult result;
  if (hypothesis.also_inliers < 3) {
    // No transform found (fewer than 3 also-inliers is the project's bar): the paper's identity
    // case, reported as such.
    result.status = RegistrationStatus::kNeedsNewViewpoint;
    return result;
  }
  IcpOptions options = icp;
  options.variant =
      point_to_plane ? IcpOptions::Variant::kWithNormals : IcpOptions::Variant::kClassic;
  const RegistrationResult refined =
      RefineIcpWithTree(model_tree_M, scene_C, hypothesis.X_CM, options);
  result.status = refined.status;
  result.X_CM = refined.X_CM;
  result.fitness = refined.fitness;
  result.inlier_rmse_m = refined.inlier_rmse_m;
  result.icp_iterations = refined.icp_iterations;
  result.icp_without_correspondences = refined.icp_without_correspondences;
  result.icp_ms = refined.icp_ms;
  if (result.status == RegistrationStatus::kOk && result.fitness < min_fitness) {
    result.status = RegistrationStatus::kNeedsNewViewpoint;
  }
  return result;
}

}  // namespace meshgrasp
