// GCC 12 reports a false -Warray-bounds inside Eigen's float Umeyama, instantiated here by PCL's
// SampleConsensusPrerejective (an SSE load of a 3-vector); it is not in our code.
#pragma GCC diagnostic ignored "-Warray-bounds"
#include "perception/registration/prerejective_registration.h"

#include <pcl/registration/sample_consensus_prerejective.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

#include "perception/core/error.h"
#include "perception/core/stopwatch.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/pcl_conversion_internal.h"
#include "perception/registration/ransac_hypothesis.h"
#include "perception/registration/rigid_transform.h"

namespace meshgrasp {
namespace {

PointCloud Select(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  for (int i : indices) {
    out.points.push_back(cloud.points[i]);
    if (cloud.HasNormals()) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

}  // namespace

void PrerejectiveOptions::Validate() const {
  const auto fail = [](const char* field, const std::string& message) {
    throw InputError("", std::string("PrerejectiveOptions.") + field, message);
  };
  if (max_iterations < 1) {
    fail("max_iterations", "must be at least 1, got " + std::to_string(max_iterations));
  }
  if (!(std::isfinite(max_correspondence_distance_m) && max_correspondence_distance_m > 0.0)) {
    fail("max_correspondence_distance_m",
         "must be positive, got " + std::to_string(max_correspondence_distance_m));
  }
  if (!(similarity_threshold > 0.0 && similarity_threshold <= 1.0)) {
    fail("similarity_threshold", "must be in (0, 1], got " + std::to_string(similarity_threshold));
  }
  if (!(inlier_fraction >= 0.0 && inlier_fraction <= 1.0)) {
    fail("inlier_fraction", "must be in [0, 1], got " + std::to_string(inlier_fraction));
  }
  if (correspondence_randomness < 1) {
    fail("correspondence_randomness",
         "must be at least 1, got " + std::to_string(correspondence_randomness));
  }
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) {
    fail("min_fitness", "must be in [0, 1], got " + std::to_string(min_fitness));
  }
}

RegistrationResult RegisterPrerejective(const ModelFeatures& model, const SceneFeatures& scene,
                                        const PrerejectiveOptions& options, const IcpOptions& icp,
                                        std::uint64_t seed) {
  options.Validate();
  icp.Validate();
  RegistrationResult result;
  if (!CheckRegistrationInputs(model, scene, &result)) return result;
  const auto start = std::chrono::steady_clock::now();
  const CloudKdTree model_tree(model.cloud);
  // Model (source) onto scene (target): the estimate is X_CM directly.
  pcl::SampleConsensusPrerejective<internal::PclPoint, internal::PclPoint, pcl::FPFHSignature33>
      align;
  align.setInputSource(internal::ToPcl(model.cloud));
  align.setSourceFeatures(internal::ToPclFeatures(model.features));
  align.setInputTarget(
      internal::ToPcl(scene.thinned() ? Select(scene.cloud, scene.points) : scene.cloud));
  align.setTargetFeatures(internal::ToPclFeatures(scene.features));
  align.setMaximumIterations(options.max_iterations);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(options.correspondence_randomness);
  align.setSimilarityThreshold(static_cast<float>(options.similarity_threshold));
  align.setMaxCorrespondenceDistance(options.max_correspondence_distance_m);
  align.setInlierFraction(static_cast<float>(options.inlier_fraction));
  internal::PclCloud aligned;
  std::srand(static_cast<unsigned>(seed));
  align.align(aligned);
  Hypothesis best;
  if (align.hasConverged()) {
    const Eigen::Isometry3d X_CM = internal::ToIsometry(align.getFinalTransformation());
    if (IsFinite(X_CM)) best = {X_CM, static_cast<int>(align.getInliers().size())};
  }
  const double ransac_ms = MillisecondsSince(start);
  result = RefineHypothesis(model_tree, scene.cloud, best, icp, options.min_fitness);
  result.ransac_iterations = options.max_iterations;
  result.correspondences = static_cast<int>(scene.points.size());
  result.ransac_ms = ransac_ms;
  return result;
}

}  // namespace meshgrasp
