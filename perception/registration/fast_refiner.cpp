#include "perception/registration/fast_refiner.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "perception/core/stopwatch.h"
#include "perception/registration/ransac_hypothesis.h"
#include "perception/registration/surface_polish.h"

namespace meshgrasp {

StartRefiner::StartRefiner(const FastProblem& problem, const HypothesisJudge& judge,
                           const IcpOptions& icp)
    : problem_(problem), judge_(judge), screen_(icp), converge_(icp) {
  const FastRansacOptions& options = problem.options;
  screen_.max_iterations = std::max(1, options.screen_iterations);
  if (options.converge_iterations > 0) {
    converge_.max_iterations = std::min(icp.max_iterations, options.converge_iterations);
  }
  const PointCloud& scene = problem.scene_C;
  for (int i : judge.probe()) {
    probe_cloud_.points.push_back(scene.points[i]);
    if (scene.HasNormals()) probe_cloud_.normals.push_back(scene.normals[i]);
  }
}

void StartRefiner::Compete(const Start& start) {
  RegistrationResult other =
      RefineHypothesis(problem_.model_tree_M, problem_.scene_C, start.hypothesis, converge_,
                       problem_.options.min_fitness, start.point_to_plane);
  icp_ms_ += other.icp_ms;
  if (problem_.surface != nullptr && other.status == RegistrationStatus::kOk) {
    const auto polish_start = std::chrono::steady_clock::now();
    const KeptPolish kept = PolishIfNoWorse(*problem_.surface, problem_.scene_C, other.X_CM,
                                            problem_.options.polish, converge_.inlier_distance_m);
    other.X_CM = kept.X_CM;
    other.fitness = kept.score.fitness;
    other.inlier_rmse_m = kept.score.inlier_rmse_m;
    if (other.fitness < problem_.options.min_fitness) {
      other.status = RegistrationStatus::kNeedsNewViewpoint;
    }
    const double polish_ms = MillisecondsSince(polish_start);
    other.icp_ms += polish_ms;
    icp_ms_ += polish_ms;
  }
  const double other_score = judge_.Judge(other);
  if (other_score > best_score_) {
    best_ = other;
    best_score_ = other_score;
  }
}

void StartRefiner::Refine(const std::vector<Start>& candidates, int finalists) {
  if (problem_.options.screen_iterations <= 0 || static_cast<int>(candidates.size()) <= finalists) {
    for (const Start& start : candidates) Compete(start);
    return;
  }
  std::vector<std::pair<double, Start>> screened;
  for (const Start& start : candidates) {
    const RegistrationResult early =
        RefineHypothesis(problem_.model_tree_M, probe_cloud_, start.hypothesis, screen_,
                         problem_.options.min_fitness, start.point_to_plane);
    icp_ms_ += early.icp_ms;
    if (early.status != RegistrationStatus::kOk) continue;
    screened.push_back(
        {judge_.Judge(early), {{early.X_CM, start.hypothesis.also_inliers}, start.point_to_plane}});
  }
  std::stable_sort(screened.begin(), screened.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (int k = 0; k < std::min<int>(finalists, screened.size()); ++k) {
    Compete(screened[k].second);
  }
}

}  // namespace meshgrasp
