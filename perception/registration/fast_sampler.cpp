#include "perception/registration/fast_sampler.h"

#include <algorithm>
#include <cmath>

#include "perception/core/random.h"
#include "perception/registration/rigid_transform.h"

namespace meshgrasp {
namespace {

// A rigid motion keeps lengths: each corresponding edge of the sampled triangles must agree to
// edge_similarity, and be longer than 2 mad (nearly coincident points give no stable fit).
bool EdgesConsistent(const std::vector<Eigen::Vector3d>& from,
                     const std::vector<Eigen::Vector3d>& to, const FastRansacOptions& options) {
  bool consistent = true;
  for (int a = 0; a < 3 && consistent; ++a) {
    const int b = (a + 1) % 3;
    const double edge_model = (from[a] - from[b]).norm();
    const double edge_scene = (to[a] - to[b]).norm();
    const double shorter = std::min(edge_model, edge_scene);
    const double longer = std::max(edge_model, edge_scene);
    consistent = longer > 2.0 * options.mad && shorter >= options.edge_similarity * longer;
  }
  return consistent;
}

// The iterations the standard RANSAC bound asks for, at an inlier ratio of `inliers` / `pairs`,
// to have drawn one all-inlier 3-point sample with probability `confidence`; `needed` unchanged
// when the ratio is 0.
int IterationsNeeded(int inliers, int pairs, double confidence, int needed) {
  const double ratio = static_cast<double>(inliers) / pairs;
  const double miss = 1.0 - ratio * ratio * ratio;
  if (miss <= 0.0) return 0;
  if (miss < 1.0) return static_cast<int>(std::ceil(std::log(1.0 - confidence) / std::log(miss)));
  return needed;
}

}  // namespace

void TopHypotheses::Offer(const Hypothesis& hypothesis, double score) {
  for (ScoredHypothesis& other : top_) {
    const double angle =
        Eigen::AngleAxisd(other.hypothesis.X_CM.linear().transpose() * hypothesis.X_CM.linear())
            .angle();
    if (angle < 0.2 &&
        (other.hypothesis.X_CM.translation() - hypothesis.X_CM.translation()).norm() < 0.02) {
      if (score > other.score) other = {hypothesis, score};
      return;
    }
  }
  top_.push_back({hypothesis, score});
  std::sort(top_.begin(), top_.end(),
            [](const ScoredHypothesis& a, const ScoredHypothesis& b) { return a.score > b.score; });
  if (static_cast<int>(top_.size()) > capacity_) top_.pop_back();
}

SampledHypotheses SampleHypotheses(const FastProblem& problem, const HypothesisJudge& judge,
                                   std::uint64_t seed) {
  const FastRansacOptions& options = problem.options;
  const std::vector<FeaturePair>& pairs = problem.pairs;
  const PointCloud& model = problem.model_M;
  const PointCloud& scene = problem.scene_C;
  const int n_pairs = static_cast<int>(pairs.size());
  SampledHypotheses out;
  TopHypotheses top(options.refined_hypotheses);
  double best_fitness = -1.0;
  double best_score = -1.0;
  int best_pair_inliers = 0;
  int iteration = 0;
  if (n_pairs >= 3) {
    const int an = options.an > 0 ? options.an : std::max(3, static_cast<int>(0.3 * n_pairs));
    const double mad_squared = options.mad * options.mad;
    Random random(seed);
    int needed = options.mi;  // shrinks with the standard RANSAC bound as the inlier ratio grows
    std::vector<Eigen::Vector3d> from(3), to(3);
    for (; iteration < std::min(options.mi, needed); ++iteration) {
      const int i0 = random.Index(n_pairs), i1 = random.Index(n_pairs), i2 = random.Index(n_pairs);
      if (i0 == i1 || i1 == i2 || i0 == i2) continue;
      const FeaturePair sample[3] = {pairs[i0], pairs[i1], pairs[i2]};
      for (int a = 0; a < 3; ++a) {
        from[a] = model.points[sample[a].model];
        to[a] = scene.points[sample[a].scene];
      }
      if (!EdgesConsistent(from, to, options)) continue;
      const Eigen::Isometry3d X_CM = EstimateRigidTransform(from, to);
      if (!IsFinite(X_CM)) continue;
      int also = -3;  // the three sampled pairs are inliers, not also-inliers
      for (const FeaturePair& pair : pairs) {
        also += (X_CM * model.points[pair.model] - scene.points[pair.scene]).squaredNorm() <
                mad_squared;
      }
      if (also < 3 || also + 3 < options.probe_ratio * best_pair_inliers) continue;
      const double fitness = judge.ProbeFitness(X_CM);
      if (also + 3 > best_pair_inliers) {
        best_pair_inliers = also + 3;
        needed = IterationsNeeded(best_pair_inliers, n_pairs, options.confidence, needed);
      }
      if (fitness >= options.probe_ratio * best_fitness) {
        best_fitness = std::max(best_fitness, fitness);
        const double score = judge.ProbeScore(X_CM, fitness);
        top.Offer({X_CM, also}, score);
        if (score > best_score) {
          best_score = score;
          out.best = {X_CM, also};
        }
      }
      if (also > an) {
        ++iteration;
        break;
      }
    }
  }
  out.top = top.best();
  out.iterations = iteration;
  return out;
}

}  // namespace meshgrasp
