#pragma once
// The fast form's sampler: RANSAC over the FPFH pairs, 3-point samples prerejected by edge-length
// consistency, each kept hypothesis scored by the judge.

#include <cstdint>
#include <vector>

#include "perception/registration/fast_judge.h"
#include "perception/registration/fast_problem.h"
#include "perception/registration/ransac_hypothesis.h"

namespace meshgrasp {

/// A hypothesis with the judge's score.
struct ScoredHypothesis {
  Hypothesis hypothesis;
  double score = 0.0;
};

/// The few best distinct hypotheses, best score first: ICP can turn the second-best sample into
/// the better pose (a box's faces make several nearly equal starts), so each is refined.
class TopHypotheses {
 public:
  explicit TopHypotheses(int capacity) : capacity_(capacity) {}
  /// A hypothesis within 0.2 rad and 2 cm of a kept one replaces it when it scores higher (and is
  /// dropped otherwise); any other joins, and the lowest is dropped beyond the capacity.
  void Offer(const Hypothesis& hypothesis, double score);
  const std::vector<ScoredHypothesis>& best() const { return top_; }

 private:
  int capacity_;
  std::vector<ScoredHypothesis> top_;
};

struct SampledHypotheses {
  /// At most refined_hypotheses distinct ones, best score first (TopHypotheses).
  std::vector<ScoredHypothesis> top;
  Hypothesis best;     ///< the best-scored hypothesis; also_inliers -1 when none was kept
  int iterations = 0;  ///< samples drawn
};

/// Each iteration draws 3 of the pairs (from `seed`), prerejects them unless every edge of the
/// sampled triangle is longer than 2 mad in both clouds and the shorter of each corresponding
/// pair is at least edge_similarity of the longer (a rigid motion keeps lengths), fits them
/// (EstimateRigidTransform) and counts the also-inliers among all pairs. A hypothesis with at
/// least probe_ratio of the best pair count so far is scored on the probe; one whose probe
/// fitness is at least probe_ratio of the best so far is scored by the judge (ProbeScore) and
/// offered to the top. The iterations stop after mi, when the standard RANSAC bound (with the
/// best pair count's inlier ratio) says another `confidence` sample is unlikely to do better, or
/// at a hypothesis with more than `an` also-inliers. Fewer than 3 pairs: no iterations.
SampledHypotheses SampleHypotheses(const FastProblem& problem, const HypothesisJudge& judge,
                                   std::uint64_t seed);

}  // namespace meshgrasp
