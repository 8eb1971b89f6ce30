#include "perception/registration/paper_ransac.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/core/stopwatch.h"
#include "perception/registration/feature_matching.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/ransac_hypothesis.h"
#include "perception/registration/rigid_transform.h"

namespace meshgrasp {

void PaperRansacOptions::Validate() const {
  const auto fail = [](const char* field, const std::string& message) {
    throw InputError("", std::string("PaperRansacOptions.") + field, message);
  };
  if (!(sim >= -1.0 && sim < 1.0)) fail("sim", "must be in [-1, 1), got " + std::to_string(sim));
  if (!(std::isfinite(mad) && mad > 0.0)) {
    fail("mad", "must be positive, got " + std::to_string(mad));
  }
  if (mi < 1) fail("mi", "must be at least 1, got " + std::to_string(mi));
  if (an < 0) fail("an", "must not be negative, got " + std::to_string(an));
  if (subset_size < 3) {
    fail("subset_size", "must be at least 3, got " + std::to_string(subset_size));
  }
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) {
    fail("min_fitness", "must be in [0, 1], got " + std::to_string(min_fitness));
  }
}

RegistrationResult RegisterPaperRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                       const PaperRansacOptions& options, const IcpOptions& icp,
                                       std::uint64_t seed) {
  options.Validate();
  icp.Validate();
  RegistrationResult result;
  if (!CheckRegistrationInputs(model, scene, &result)) return result;
  const auto start = std::chrono::steady_clock::now();
  const CloudKdTree model_tree(model.cloud);
  const Eigen::MatrixXf model_f = NormalisedFeatures(model.features);
  const Eigen::MatrixXf scene_f = NormalisedFeatures(scene.features);
  const int n_model = static_cast<int>(model.cloud.size());
  const int n_scene = static_cast<int>(scene.points.size());
  // The scene point of registration point k.
  const auto scene_point = [&](int k) -> const Eigen::Vector3d& {
    return scene.cloud.points[scene.points[k]];
  };
  const int subset = std::min({options.subset_size, n_model, n_scene});
  const int an = options.an > 0 ? options.an : std::max(3, static_cast<int>(0.3 * subset));
  Random random(seed);
  Hypothesis best;
  int iteration = 0;
  // Random-Select without replacement: the first `subset` entries of a permutation shuffled
  // that far (a partial Fisher-Yates), anew each iteration.
  std::vector<int> model_order(n_model), scene_order(n_scene);
  for (int i = 0; i < n_model; ++i) model_order[i] = i;
  for (int i = 0; i < n_scene; ++i) scene_order[i] = i;
  const auto draw = [&random, subset](std::vector<int>* order) {
    const int n = static_cast<int>(order->size());
    for (int i = 0; i < subset; ++i) std::swap((*order)[i], (*order)[i + random.Index(n - i)]);
  };
  const float sim = static_cast<float>(options.sim);
  std::vector<Eigen::Vector3d> from, to;
  std::vector<char> paired(subset, 0);
  for (; iteration < options.mi; ++iteration) {
    // mrs <- Random-Select(Model); pcrs <- Random-Select(PointCloud).
    draw(&model_order);
    draw(&scene_order);
    const int* mrs = model_order.data();
    const int* pcrs = scene_order.data();
    // similar-pairs: every model-scene pair whose similarity exceeds sim; inliers: the model
    // points in a pair.
    from.clear();
    to.clear();
    std::fill(paired.begin(), paired.end(), 0);
    for (int a = 0; a < subset; ++a) {
      for (int b = 0; b < subset; ++b) {
        if (model_f.col(mrs[a]).dot(scene_f.col(pcrs[b])) <= sim) continue;
        paired[a] = 1;
        from.push_back(model.cloud.points[mrs[a]]);
        to.push_back(scene_point(pcrs[b]));
      }
    }
    if (from.size() < 3) continue;
    const Eigen::Isometry3d X_CM = EstimateRigidTransform(from, to);
    if (!IsFinite(X_CM)) continue;
    // alsoinliers: points of mrs - inliers within mad of pcrs under (R, t).
    int also = 0;
    for (int a = 0; a < subset; ++a) {
      if (paired[a]) continue;
      const Eigen::Vector3d p = X_CM * model.cloud.points[mrs[a]];
      for (int b = 0; b < subset; ++b) {
        if ((p - scene_point(pcrs[b])).squaredNorm() < options.mad * options.mad) {
          ++also;
          break;
        }
      }
    }
    if (also > best.also_inliers) best = {X_CM, also};
    if (also > an) {
      ++iteration;
      break;
    }
  }
  const double ransac_ms = MillisecondsSince(start);
  result = RefineHypothesis(model_tree, scene.cloud, best, icp, options.min_fitness);
  result.ransac_iterations = iteration;
  result.correspondences = 0;
  result.ransac_ms = ransac_ms;
  return result;
}

}  // namespace meshgrasp
