#include "perception/registration/fast_registration.h"

#include <chrono>
#include <cmath>
#include <string>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/core/stopwatch.h"
#include "perception/registration/alignment_score.h"
#include "perception/registration/fast_judge.h"
#include "perception/registration/fast_problem.h"
#include "perception/registration/fast_refiner.h"
#include "perception/registration/fast_sampler.h"
#include "perception/registration/fast_starts.h"
#include "perception/registration/surface_polish.h"

namespace meshgrasp {
namespace {

[[noreturn]] void Fail(const char* field, const std::string& message) {
  throw InputError("", std::string("FastRansacOptions.") + field, message);
}

std::string Got(double value) { return ", got " + std::to_string(value); }
std::string Got(int value) { return ", got " + std::to_string(value); }

// What one round hands back: its result and the judge's score of it (0 unless kOk).
struct RoundResult {
  RegistrationResult result;
  double score = 0.0;
};

// A pose chosen on thinned registration points is judged again on the whole scene cloud.
void JudgeOnWholeScene(const FastProblem& problem, const IcpOptions& icp,
                       RegistrationResult* result) {
  if (result->status != RegistrationStatus::kOk &&
      result->status != RegistrationStatus::kNeedsNewViewpoint) {
    return;
  }
  if (!(result->fitness > 0.0 && problem.thinned)) return;
  const AlignmentScore score =
      ScoreAlignment(problem.surface != nullptr ? problem.surface->tree : problem.model_tree_M,
                     problem.whole_scene_C, result->X_CM, icp.inlier_distance_m);
  result->fitness = score.fitness;
  result->inlier_rmse_m = score.inlier_rmse_m;
  result->status = result->fitness < problem.options.min_fitness
                       ? RegistrationStatus::kNeedsNewViewpoint
                       : RegistrationStatus::kOk;
}

// One round: the judge and the sampler from `seed`, then the starts compete. The deeper
// centroid starts are tried only when no other start fits the segment (on a cup with its handle
// hidden, their turn of the body scores as well as the right one), the winner's turns whenever
// it fits.
RoundResult RunRound(const FastProblem& problem, const IcpOptions& icp,
                     const RegistrationView& view, std::uint64_t seed) {
  const FastRansacOptions& options = problem.options;
  const auto start = std::chrono::steady_clock::now();
  const HypothesisJudge judge(problem, view, seed);
  const SampledHypotheses sampled = SampleHypotheses(problem, judge, seed);
  const double ransac_ms = MillisecondsSince(start);
  const CentroidSphere model_sphere = ComputeCentroidSphere(problem.model_M);
  const StartSet starts = MakeStarts(problem, sampled, model_sphere);
  StartRefiner refiner(problem, judge, icp);
  refiner.Refine(starts.first, options.screen_finalists);
  if (refiner.best().status != RegistrationStatus::kOk ||
      refiner.best().fitness < options.retry_below_fitness) {
    refiner.Refine(starts.deeper, 1);
  }
  if (options.turned_hypotheses > 0 && refiner.best().status == RegistrationStatus::kOk) {
    refiner.Refine(
        TurnedStarts(problem, judge, refiner.best().X_CM, model_sphere.centroid, starts.support),
        options.turned_finalists);
  }
  RoundResult round;
  round.result = refiner.best();
  JudgeOnWholeScene(problem, icp, &round.result);
  round.result.icp_ms = refiner.icp_ms();
  round.result.correspondences = static_cast<int>(problem.pairs.size());
  round.result.ransac_iterations = sampled.iterations;
  round.result.ransac_ms = ransac_ms;
  round.score = round.result.status == RegistrationStatus::kOk ? refiner.best_score() : 0.0;
  return round;
}

}  // namespace

void FastRansacOptions::Validate() const {
  if (!(sim >= -1.0 && sim < 1.0)) Fail("sim", "must be in [-1, 1)" + Got(sim));
  if (!(std::isfinite(mad) && mad > 0.0)) Fail("mad", "must be positive" + Got(mad));
  if (mi < 1) Fail("mi", "must be at least 1" + Got(mi));
  if (an < 0) Fail("an", "must not be negative" + Got(an));
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) {
    Fail("min_fitness", "must be in [0, 1]" + Got(min_fitness));
  }
  if (max_scene_points < 3) Fail("max_scene_points", "must be at least 3" + Got(max_scene_points));
  if (!(edge_similarity > 0.0 && edge_similarity <= 1.0)) {
    Fail("edge_similarity", "must be in (0, 1]" + Got(edge_similarity));
  }
  if (!(confidence > 0.0 && confidence < 1.0))
    Fail("confidence", "must be in (0, 1)" + Got(confidence));
  if (!(probe_ratio >= 0.0 && probe_ratio <= 1.0)) {
    Fail("probe_ratio", "must be in [0, 1]" + Got(probe_ratio));
  }
  if (refined_hypotheses < 1) {
    Fail("refined_hypotheses", "must be at least 1" + Got(refined_hypotheses));
  }
  if (probe_points < 3) Fail("probe_points", "must be at least 3" + Got(probe_points));
  if (!(std::isfinite(free_space_m) && free_space_m > 0.0)) {
    Fail("free_space_m", "must be positive" + Got(free_space_m));
  }
  if (!(upright_tolerance_rad > 0.0 && upright_tolerance_rad <= M_PI)) {
    Fail("upright_tolerance_rad", "must be in (0, pi]" + Got(upright_tolerance_rad));
  }
  if (centroid_depth_starts < 0 || centroid_depth_starts > 10) {
    Fail("centroid_depth_starts", "must be 0..10" + Got(centroid_depth_starts));
  }
  if (turned_hypotheses < 0 || turned_hypotheses > 31) {
    Fail("turned_hypotheses", "must be 0..31" + Got(turned_hypotheses));
  }
  if (turned_finalists < 1) {
    Fail("turned_finalists", "must be at least 1" + Got(turned_finalists));
  }
  if (turn_settle_steps < 0 || turn_settle_steps > 50) {
    Fail("turn_settle_steps", "must be 0..50" + Got(turn_settle_steps));
  }
  if (screen_iterations < 0)
    Fail("screen_iterations", "must not be negative" + Got(screen_iterations));
  if (screen_finalists < 1) Fail("screen_finalists", "must be at least 1" + Got(screen_finalists));
  if (converge_iterations < 0) {
    Fail("converge_iterations", "must not be negative" + Got(converge_iterations));
  }
  if (!(retry_below_fitness >= 0.0 && retry_below_fitness <= 1.0)) {
    Fail("retry_below_fitness", "must be in [0, 1]" + Got(retry_below_fitness));
  }
  if (!(retry_below_score >= 0.0 && retry_below_score <= 1.0)) {
    Fail("retry_below_score", "must be in [0, 1]" + Got(retry_below_score));
  }
  if (retries < 0 || retries > 10) Fail("retries", "must be 0..10" + Got(retries));
  polish.Validate();
}

std::vector<int> FastRegistrationPoints(int scene_size, const FastRansacOptions& options,
                                        std::uint64_t seed) {
  // A large segment (a box seen close up: thousands of points) is thinned to a spread subset
  // for correspondences and ICP; the final score uses every point.
  return SpreadSubset(scene_size, options.max_scene_points, seed ^ 0x51ce);
}

RegistrationResult RegisterFastRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                      const FastRansacOptions& options, const IcpOptions& icp,
                                      std::uint64_t seed, const RegistrationView& view) {
  options.Validate();
  icp.Validate();
  if (!view.upright_axis_C.allFinite()) {
    throw InputError("", "RegistrationView.upright_axis_C", "must be finite");
  }
  RegistrationResult result;
  if (!CheckRegistrationInputs(model, scene, &result)) return result;
  if (view.frame != nullptr) {
    MESHGRASP_DEMAND(view.frame->depth_m.size() == static_cast<size_t>(view.frame->width()) *
                                                       static_cast<size_t>(view.frame->height()));
  }
  const auto start = std::chrono::steady_clock::now();
  const FastProblem problem(model, scene, options, seed);
  const double problem_ms = MillisecondsSince(start);  // the pairs: counted as RANSAC time
  RoundResult best = RunRound(problem, icp, view, seed);
  // A poor fit is often a round that stopped on a wrong consensus: draw again. With the frame, a
  // fit that leaves much of the model unconfirmed by the depth image is poor too (a cup fitted
  // across its body: a high fitness, much of its seen side unconfirmed).
  Random reseed(seed ^ 0x2545f4914f6cdd1dULL);
  const bool scored_on_view = view.frame != nullptr && options.free_space_check;
  const auto poor = [&](const RoundResult& round) {
    return round.result.fitness < options.retry_below_fitness ||
           (scored_on_view && round.score < options.retry_below_score);
  };
  for (int retry = 0; retry < options.retries && poor(best); ++retry) {
    RoundResult other = RunRound(problem, icp, view, reseed.Fork());
    other.result.ransac_ms += best.result.ransac_ms;
    other.result.icp_ms += best.result.icp_ms;
    other.result.ransac_iterations += best.result.ransac_iterations;
    if (other.score > best.score) {
      best = other;
    } else {
      best.result.ransac_ms = other.result.ransac_ms;
      best.result.icp_ms = other.result.icp_ms;
      best.result.ransac_iterations = other.result.ransac_iterations;
    }
  }
  // The winner was polished on the registration points; a thinned segment's every point then
  // settles it once more (more points average out more of the sensor's noise).
  if (problem.surface != nullptr && problem.thinned &&
      best.result.status == RegistrationStatus::kOk) {
    const auto polish_start = std::chrono::steady_clock::now();
    const KeptPolish kept =
        PolishIfNoWorse(*problem.surface, problem.whole_scene_C, best.result.X_CM, options.polish,
                        icp.inlier_distance_m);
    if (kept.polished) {
      best.result.X_CM = kept.X_CM;
      best.result.fitness = kept.score.fitness;
      best.result.inlier_rmse_m = kept.score.inlier_rmse_m;
    }
    best.result.icp_ms += MillisecondsSince(polish_start);
  }
  best.result.ransac_ms += problem_ms;
  best.result.score = best.result.status == RegistrationStatus::kOk ? best.score : 0.0;
  return best.result;
}

}  // namespace meshgrasp
