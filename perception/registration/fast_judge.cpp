#include "perception/registration/fast_judge.h"

#include <algorithm>
#include <cmath>

#include "perception/registration/alignment_score.h"

namespace meshgrasp {

HypothesisJudge::HypothesisJudge(const FastProblem& problem, const RegistrationView& view,
                                 std::uint64_t seed)
    : problem_(problem),
      view_(view),
      probe_(SpreadSubset(static_cast<int>(problem.scene_C.size()), problem.options.probe_points,
                          seed ^ 0x9e37)),
      scene_tree_(problem.scene_C),
      model_probe_(SpreadSubset(static_cast<int>(problem.model_M.size()),
                                problem.options.probe_points * 2, seed ^ 0x7f4a)),
      all_model_points_(EveryPoint(static_cast<int>(problem.model_M.size()))),
      use_view_(view.frame != nullptr && problem.options.free_space_check),
      has_up_(view.upright_axis_C.squaredNorm() > 0.0),
      up_(has_up_ ? view.upright_axis_C.normalized() : Eigen::Vector3d::UnitZ()),
      min_up_cos_(std::cos(problem.options.upright_tolerance_rad)) {}

double HypothesisJudge::ProbeFitness(const Eigen::Isometry3d& X_CM) const {
  const Eigen::Isometry3d X_MC = X_CM.inverse();
  const double mad = problem_.options.mad;
  int inliers = 0;
  int index = 0;
  double squared = 0.0;
  for (int i : probe_) {
    if (problem_.model_tree_M.Nearest(X_MC * problem_.scene_C.points[i], &index, &squared) &&
        squared < mad * mad) {
      ++inliers;
    }
  }
  return static_cast<double>(inliers) / std::max<size_t>(1, probe_.size());
}

double HypothesisJudge::Coverage(const Eigen::Isometry3d& X_CM) const {
  const PointCloud& model = problem_.model_M;
  const double mad = problem_.options.mad;
  int facing = 0, seen = 0, index = 0;
  double squared = 0.0;
  for (int i : model_probe_) {
    const Eigen::Vector3d p = X_CM * model.points[i];
    if (model.HasNormals() && (X_CM.linear() * model.normals[i]).dot(-p) <= 0.0) continue;
    ++facing;
    seen += scene_tree_.Nearest(p, &index, &squared) && squared < 4.0 * mad * mad;
  }
  return facing > 0 ? static_cast<double>(seen) / facing : 0.0;
}

double HypothesisJudge::FreeSpaceConsistency(const Eigen::Isometry3d& X_CM,
                                             const std::vector<int>& points) const {
  const FreeSpaceCounts counts =
      CountFreeSpace(*view_.frame, problem_.model_M, points, X_CM, problem_.options.free_space_m);
  return static_cast<double>(counts.supported) / (counts.supported + counts.violated + 1.0);
}

double HypothesisJudge::Agreement(const Eigen::Isometry3d& X_CM, bool all) const {
  if (!use_view_) return Coverage(X_CM);
  return FreeSpaceConsistency(X_CM, all ? all_model_points_ : model_probe_);
}

double HypothesisJudge::Plausible(const Eigen::Isometry3d& X_CM) const {
  return !has_up_ || X_CM.linear().col(2).dot(up_) >= min_up_cos_ ? 1.0 : 0.0;
}

double HypothesisJudge::Judge(const RegistrationResult& refined) const {
  return refined.status == RegistrationStatus::kOk
             ? refined.fitness * Agreement(refined.X_CM, true) * Plausible(refined.X_CM)
             : -1.0;
}

}  // namespace meshgrasp
