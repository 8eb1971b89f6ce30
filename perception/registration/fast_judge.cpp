#include "perception/registration/fast_judge.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "perception/core/error.h"
#include "perception/frame/hole_labels.h"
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
      min_up_cos_(std::cos(problem.options.upright_tolerance_rad)) {
  if (!use_view_ || view.colour_holes == nullptr || view.colour_holes->empty()) return;
  const RgbdFrame& frame = *view.frame;
  MESHGRASP_DEMAND(view.colour_holes->size() == frame.depth_m.size());
  int x1 = -1, y1 = -1;
  holes_x0_ = frame.width(), holes_y0_ = frame.height();
  for (size_t i = 0; i < view.colour_holes->size(); ++i) {
    const std::uint8_t label = (*view.colour_holes)[i];
    if (label != kObjectHole && label != kBackgroundHole) continue;
    const int u = static_cast<int>(i % frame.width()), v = static_cast<int>(i / frame.width());
    (label == kObjectHole ? object_holes_ : background_holes_).push_back(static_cast<int>(i));
    holes_x0_ = std::min(holes_x0_, u), holes_y0_ = std::min(holes_y0_, v);
    x1 = std::max(x1, u), y1 = std::max(y1, v);
  }
  if (object_holes_.empty()) return;
  holes_w_ = x1 - holes_x0_ + 1, holes_h_ = y1 - holes_y0_ + 1;
  // The silhouette's points: the dense surface's when there is one, else the model cloud's; and
  // their mean distance to the nearest other point, over a spread sample of them.
  const bool dense = problem.surface != nullptr;
  silhouette_ = dense ? &problem.surface->points_M : &problem.model_M;
  const CloudKdTree& tree = dense ? problem.surface->tree : problem.model_tree_M;
  const std::vector<int> sample = SpreadSubset(static_cast<int>(silhouette_->size()), 64, seed);
  double sum = 0.0;
  int counted = 0;
  std::vector<int> indices;
  std::vector<float> squared;
  constexpr double kSearch_m = 0.02;
  for (int i : sample) {
    float nearest = std::numeric_limits<float>::infinity();
    tree.RadiusSearch(silhouette_->points[i], kSearch_m, &indices, &squared);
    for (float d : squared) {
      if (d > 0.0f) nearest = std::min(nearest, d);
    }
    if (std::isfinite(nearest)) {
      sum += std::sqrt(static_cast<double>(nearest));
      ++counted;
    }
  }
  silhouette_spacing_m_ = counted > 0 ? sum / counted : 0.0;
}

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

double HypothesisJudge::ColourExplained(const Eigen::Isometry3d& X_CM) const {
  if (object_holes_.empty()) return 1.0;
  const CameraIntrinsics& K = view_.frame->intrinsics;
  std::vector<std::uint8_t> covered(static_cast<size_t>(holes_w_) * holes_h_, 0);
  for (const Eigen::Vector3d& point : silhouette_->points) {
    const Eigen::Vector3d p = X_CM * point;
    if (!(p.z() > 0.0)) continue;
    const Eigen::Vector2d uv = K.Project(p);
    // A point stands for the surface around it, to about its spacing.
    const int r =
        std::max(1, static_cast<int>(std::ceil(silhouette_spacing_m_ * K.fx_px / p.z() - 0.5)));
    const long u0 = std::lround(uv.x()) - holes_x0_, v0 = std::lround(uv.y()) - holes_y0_;
    if (u0 + r < 0 || v0 + r < 0 || u0 - r >= holes_w_ || v0 - r >= holes_h_) continue;
    for (long v = std::max(0L, v0 - r); v <= std::min<long>(holes_h_ - 1, v0 + r); ++v) {
      for (long u = std::max(0L, u0 - r); u <= std::min<long>(holes_w_ - 1, u0 + r); ++u) {
        covered[static_cast<size_t>(v) * holes_w_ + u] = 1;
      }
    }
  }
  const int width = K.width_px;
  const auto is_covered = [&](int i) {
    return covered[static_cast<size_t>(i / width - holes_y0_) * holes_w_ + i % width - holes_x0_] !=
           0;
  };
  int unexplained = 0;
  for (int i : object_holes_) unexplained += is_covered(i) ? 0 : 1;
  for (int i : background_holes_) unexplained += is_covered(i) ? 1 : 0;
  const double seen = view_.segment_pixels > 0 ? static_cast<double>(view_.segment_pixels)
                                               : static_cast<double>(problem_.whole_scene_C.size());
  return std::max(0.0, 1.0 - unexplained / (seen + object_holes_.size()));
}

double HypothesisJudge::Plausible(const Eigen::Isometry3d& X_CM) const {
  return !has_up_ || X_CM.linear().col(2).dot(up_) >= min_up_cos_ ? 1.0 : 0.0;
}

double HypothesisJudge::Judge(const RegistrationResult& refined) const {
  return refined.status == RegistrationStatus::kOk
             ? refined.fitness * Agreement(refined.X_CM, true) * Plausible(refined.X_CM) *
                   ColourExplained(refined.X_CM)
             : -1.0;
}

}  // namespace meshgrasp
