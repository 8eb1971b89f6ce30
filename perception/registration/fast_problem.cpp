#include "perception/registration/fast_problem.h"

#include <algorithm>
#include <utility>

#include "perception/core/random.h"

namespace meshgrasp {

std::vector<int> SpreadSubset(int size, int count, std::uint64_t seed) {
  std::vector<int> indices = EveryPoint(size);
  if (size <= count) return indices;
  Random random(seed);
  for (int i = 0; i < count; ++i) std::swap(indices[i], indices[i + random.Index(size - i)]);
  indices.resize(count);
  std::sort(indices.begin(), indices.end());
  return indices;
}

FastProblem::FastProblem(const ModelFeatures& model, const SceneFeatures& scene,
                         const FastRansacOptions& options, std::uint64_t seed)
    : model_M(model.cloud),
      whole_scene_C(scene.cloud),
      options(options),
      model_tree_M(model.cloud),
      surface(model.surface.tree.size() > 0 && options.polish.surface_samples > 0 ? &model.surface
                                                                                  : nullptr) {
  const std::vector<int> kept =
      FastRegistrationPoints(static_cast<int>(scene.points.size()), options, seed);
  std::vector<FpfhDescriptor> kept_features;
  kept_features.reserve(kept.size());
  for (int k : kept) {
    const int i = scene.points[k];
    scene_C.points.push_back(scene.cloud.points[i]);
    if (scene.cloud.HasNormals()) scene_C.normals.push_back(scene.cloud.normals[i]);
    kept_features.push_back(scene.features[k]);
  }
  thinned = scene_C.size() < scene.cloud.size();
  pairs = MatchFeatures(model.features, kept_features, options.sim);
}

}  // namespace meshgrasp
