#pragma once
// The fast form's refiner: each start is refined by ICP (RefineHypothesis) and the refined poses
// compete on the judge's score; when there are many starts, a few ICP iterations on the probe
// screen them first and only the most promising converge.

#include <vector>

#include "perception/registration/fast_judge.h"
#include "perception/registration/fast_problem.h"
#include "perception/registration/fast_starts.h"
#include "perception/registration/icp_refinement.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// Keeps the best refined pose of a round across the calls of Refine.
class StartRefiner {
 public:
  /// `problem` and `judge` must outlive the refiner. Screening runs screen_iterations of `icp`
  /// on the probe points; converging at most converge_iterations (when non-zero) of its
  /// max_iterations on every registration point.
  StartRefiner(const FastProblem& problem, const HypothesisJudge& judge, const IcpOptions& icp);

  /// Refines `candidates`: each to convergence when there are no more than `finalists` of them
  /// (or screening is off), else each screened and the `finalists` best screened ones (by the
  /// judge's score, ties in candidate order) converge from their screened poses. A converged
  /// pose replaces the best when the judge scores it higher.
  void Refine(const std::vector<Start>& candidates, int finalists);

  /// The best converged pose so far (kNeedsNewViewpoint, fitness 0, until a start refines to a
  /// fit) and its judge's score (-1 until then).
  const RegistrationResult& best() const { return best_; }
  double best_score() const { return best_score_; }
  /// Every refinement's ICP time, screened or converged.
  double icp_ms() const { return icp_ms_; }

 private:
  // Refines one start to convergence and keeps it when it scores better.
  void Compete(const Start& start);

  const FastProblem& problem_;
  const HypothesisJudge& judge_;
  IcpOptions screen_;
  IcpOptions converge_;
  PointCloud probe_cloud_;  ///< the judge's probe points of the scene
  RegistrationResult best_;
  double best_score_ = -1.0;
  double icp_ms_ = 0.0;
};

}  // namespace meshgrasp
