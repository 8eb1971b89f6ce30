#pragma once
// The fast form's first step, done once per registration and shared by every round: the scene's
// registration points (thinned when there are more than FastRansacOptions::max_scene_points)
// and their FPFH correspondences with the model.

#include <cstdint>
#include <vector>

#include "perception/registration/fast_registration.h"
#include "perception/registration/feature_matching.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// Indices of at most `count` of `size` items, spread by a seeded draw (a partial Fisher-Yates
/// shuffle; all of them when there are no more than `count`), ascending.
std::vector<int> SpreadSubset(int size, int count, std::uint64_t seed);

/// What every step of every round reads: the model, the registration points, the pairs, the
/// options. Holds references to the caller's model, scene and options, which must outlive it.
struct FastProblem {
  /// Thins `scene`'s registration points with FastRegistrationPoints(`seed`) when there are more
  /// than options.max_scene_points (retries keep them), and pairs each of them with its most
  /// similar model point above options.sim (MatchFeatures).
  FastProblem(const ModelFeatures& model, const SceneFeatures& scene,
              const FastRansacOptions& options, std::uint64_t seed);

  const PointCloud& model_M;         ///< the model's cloud, frame M, with normals
  const PointCloud& whole_scene_C;   ///< every point of the scene cloud (the final score)
  const FastRansacOptions& options;  ///< the caller's
  CloudKdTree model_tree_M;          ///< over model_M
  /// The model's dense surface when it has one and options.polish is on, else null.
  const ModelSurface* surface = nullptr;
  PointCloud scene_C;              ///< the registration points (with normals), in their order
  bool thinned = false;            ///< scene_C holds fewer points than whole_scene_C
  std::vector<FeaturePair> pairs;  ///< model index, index into scene_C
};

}  // namespace meshgrasp
