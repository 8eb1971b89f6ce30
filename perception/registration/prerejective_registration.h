#pragma once
// PCL's SampleConsensusPrerejective (Buch, Kraft, Kamarainen, Petersen, Krueger 2013,
// "Pose estimation using local structure-specific shape and appearance context") then classic
// ICP, for comparison with Algorithm 2.

#include <cstdint>

#include "perception/registration/icp_refinement.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// SampleConsensusPrerejective's parameters (PCL's names).
struct PrerejectiveOptions {
  int max_iterations = 20000;                   ///< >= 1
  double max_correspondence_distance_m = 0.01;  ///< inlier distance of the posed model
  /// Min ratio of corresponding edge lengths of a 3-point sample, in (0, 1].
  double similarity_threshold = 0.9;
  double inlier_fraction = 0.25;      ///< share of model points that must be inliers, in [0, 1]
  int correspondence_randomness = 3;  ///< each sample point's match drawn from its k best, >= 1
  /// After ICP, a fitness below this (in [0, 1]) is kNeedsNewViewpoint, the estimate kept.
  double min_fitness = 0.3;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// Aligns the model (source) to the scene's registration points (target) with their features,
/// then refines by classic ICP on the whole scene cloud (RefineHypothesis). PCL draws with
/// std::rand, which is seeded from `seed` so runs repeat. `ransac_iterations` is
/// max_iterations (PCL runs them all); `correspondences` the scene's registration points;
/// `score` is left 0.
RegistrationResult RegisterPrerejective(const ModelFeatures& model, const SceneFeatures& scene,
                                        const PrerejectiveOptions& options, const IcpOptions& icp,
                                        std::uint64_t seed);

}  // namespace meshgrasp
