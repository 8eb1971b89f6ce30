#pragma once
// The paper's Algorithm 2 (RANSAC over FPFH correspondences, then ICP), in the form the caller
// selects: as written (paper_ransac.h) or the faster form (fast_registration.h), side by side
// with PCL's SampleConsensusPrerejective (prerejective_registration.h). One options struct holds
// all three and the seed they draw from; a scene is prepared once for the form that reads it.

#include <cstdint>
#include <vector>

#include "perception/registration/fast_registration.h"
#include "perception/registration/icp_refinement.h"
#include "perception/registration/paper_ransac.h"
#include "perception/registration/prerejective_registration.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

struct RansacOptions {
  /// kPaper: Algorithm 2 exactly as written (PaperRansacOptions). kFast (default): the faster
  /// form (FastRansacOptions). Both run side by side in the benchmarks.
  enum class Variant { kPaper, kFast };
  Variant variant = Variant::kFast;
  PaperRansacOptions paper;
  FastRansacOptions fast;
  /// For RegistrationMethod::kPrerejective (RegisterPrerejective), with the same seed.
  PrerejectiveOptions prerejective;
  std::uint64_t seed = 0;  ///< the caller's seed: the same seed gives the same result

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// The scene points (indices, ascending) RegisterFpfhRansac reads of a scene cloud of
/// `scene_size` points: for kFast, FastRegistrationPoints(seed) (a spread subset of at most
/// fast.max_scene_points; every point of a smaller segment); for kPaper, all. Features elsewhere
/// need not be computed (ComputeSceneFeatures), which saves most of a large segment's FPFH time.
std::vector<int> RegistrationPoints(int scene_size, const RansacOptions& ransac);

/// Algorithm 2 in the selected form (RegisterPaperRansac or RegisterFastRansac, with
/// ransac.seed). The scene cloud must have normals and features from the same options as the
/// model's. `view` is read by the fast form only. The paper form leaves `score` 0.
RegistrationResult RegisterFpfhRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                      const RansacOptions& ransac, const IcpOptions& icp,
                                      const RegistrationView& view = {});

}  // namespace meshgrasp
