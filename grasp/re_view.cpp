#include "grasp/re_view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "perception/core/error.h"
#include "perception/registration/alignment_score.h"
#include "perception/registration/registration.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::grasp {
namespace {

constexpr double kDegree = M_PI / 180.0;

sim::CameraPlacement Clamped(sim::CameraPlacement placement, const ReViewOptions& options) {
  placement.distance_m =
      std::clamp(placement.distance_m, options.distance_min_m, options.distance_max_m);
  placement.elevation_rad =
      std::clamp(placement.elevation_rad, options.elevation_min_rad, options.elevation_max_rad);
  placement.azimuth_rad = std::remainder(placement.azimuth_rad, 2.0 * M_PI);
  placement.look_at_offset_m = Eigen::Vector3d::Zero();
  placement.roll_rad = 0.0;
  return placement;
}

// Whether `a` looks from about where `b` does (within 10 degrees of azimuth and elevation and
// 5 cm of distance): a view there would show the same again.
bool SameViewpoint(const sim::CameraPlacement& a, const sim::CameraPlacement& b) {
  return std::abs(std::remainder(a.azimuth_rad - b.azimuth_rad, 2.0 * M_PI)) < 10.0 * kDegree &&
         std::abs(a.elevation_rad - b.elevation_rad) < 10.0 * kDegree &&
         std::abs(a.distance_m - b.distance_m) < 0.05;
}

sim::CameraPlacement SimpleNextView(const ViewChoice& choice, const ReViewOptions& options) {
  const sim::CameraPlacement& current = choice.used.back();
  sim::CameraPlacement next = current;
  const bool too_small = choice.reason == "not_segmented" || choice.reason == "small_segment";
  if (too_small && current.distance_m * options.closer_factor >= options.distance_min_m - 1e-9) {
    next.distance_m = current.distance_m * options.closer_factor;
    return Clamped(next, options);
  }
  if (too_small) next.distance_m = options.distance_min_m;
  // Orbit about the first view's azimuth, alternating sides: +a, -a, +2a, -2a, ...
  const int n = static_cast<int>(choice.used.size());
  const double step = options.orbit_deg * kDegree * ((n + 1) / 2);
  next.azimuth_rad = choice.used.front().azimuth_rad + (n % 2 == 1 ? step : -step);
  return Clamped(next, options);
}

// A coarse depth image of what a camera at X_WC would see: per pixel the nearest depth (m) of
// the points splatted into it, +inf where none.
struct CoarseImage {
  CameraIntrinsics K;
  std::vector<float> depth;
};

CoarseImage MakeCoarse(const CameraIntrinsics& full, int scale) {
  CoarseImage image;
  image.K = full;
  image.K.width_px = std::max(1, full.width_px / scale);
  image.K.height_px = std::max(1, full.height_px / scale);
  image.K.fx_px /= scale;
  image.K.fy_px /= scale;
  image.K.cx_px /= scale;
  image.K.cy_px /= scale;
  image.depth.assign(static_cast<size_t>(image.K.width_px) * image.K.height_px,
                     std::numeric_limits<float>::infinity());
  return image;
}

// The pixel of p_C in `image`, or -1 off the image or behind the camera.
long PixelOf(const CoarseImage& image, const Eigen::Vector3d& p_C) {
  if (!(p_C.z() > 0.0)) return -1;
  const Eigen::Vector2d uv = image.K.Project(p_C);
  const long u = std::lround(uv.x()), v = std::lround(uv.y());
  if (u < 0 || v < 0 || u >= image.K.width_px || v >= image.K.height_px) return -1;
  return v * image.K.width_px + u;
}

// Splats p_C into `image` as a disc of `spacing_m` (the points' spacing), so that a surface of
// such points leaves no holes between them.
void Splat(CoarseImage* image, const Eigen::Vector3d& p_C, double spacing_m) {
  if (!(p_C.z() > 0.0)) return;
  const Eigen::Vector2d uv = image->K.Project(p_C);
  const long u0 = std::lround(uv.x()), v0 = std::lround(uv.y());
  // At least a pixel each way: a surface whose points fall under a pixel apart still leaves
  // holes in a one-pixel splat, and holes would read as the hypotheses' disagreement.
  const int r =
      std::max(1, static_cast<int>(std::ceil(0.5 * spacing_m * image->K.fx_px / p_C.z())));
  const float z = static_cast<float>(p_C.z());
  for (long v = v0 - r; v <= v0 + r; ++v) {
    for (long u = u0 - r; u <= u0 + r; ++u) {
      if (u < 0 || v < 0 || u >= image->K.width_px || v >= image->K.height_px) continue;
      float& at = image->depth[v * image->K.width_px + u];
      at = std::min(at, z);
    }
  }
}

// The model's camera-facing points posed at X_CM, z-buffered, with the pixels `obstacles`
// covers nearer than the model (by 1 cm) cleared: what the camera would see of it.
CoarseImage ModelView(const CoarseImage& obstacles, const PointCloud& model_M,
                      const Eigen::Isometry3d& X_CM, double spacing_m) {
  CoarseImage view = obstacles;
  std::fill(view.depth.begin(), view.depth.end(), std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < model_M.size(); ++i) {
    const Eigen::Vector3d p = X_CM * model_M.points[i];
    if (model_M.HasNormals() && (X_CM.linear() * model_M.normals[i]).dot(-p) <= 0.0) continue;
    Splat(&view, p, spacing_m);
  }
  for (size_t k = 0; k < view.depth.size(); ++k) {
    if (obstacles.depth[k] + 0.01f < view.depth[k]) view.depth[k] = -1.0f;  // occluded
  }
  return view;
}

bool Shows(float z) { return std::isfinite(z) && z > 0.0f; }

}  // namespace

const char* ToString(ReViewPolicy policy) {
  return policy == ReViewPolicy::kSimple ? "simple" : "nbv";
}

ReViewPolicy ParseReViewPolicy(const std::string& text, const std::string& field) {
  if (text == "simple") return ReViewPolicy::kSimple;
  if (text == "nbv") return ReViewPolicy::kNextBestView;
  throw InputError("", field, "'" + text + "' is not a re-view policy (simple, nbv)");
}

void ReViewOptions::Validate() const {
  if (max_views < 1) {
    throw InputError("", "--max-views", "must be at least 1, not " + std::to_string(max_views));
  }
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) {
    throw InputError("", "ReViewOptions.min_fitness",
                     "must be in [0, 1], not " + std::to_string(min_fitness));
  }
  if (min_segment_pixels < 0 || min_region_points < 0) {
    throw InputError("", "ReViewOptions.min_segment_pixels", "counts must not be negative");
  }
  if (!(distance_min_m > 0.0 && distance_min_m <= distance_max_m)) {
    throw InputError("", "ReViewOptions.distance_min_m",
                     "the distances " + std::to_string(distance_min_m) + ".." +
                         std::to_string(distance_max_m) + " m are not a range above 0");
  }
  if (!(elevation_min_rad > 0.0 && elevation_min_rad <= elevation_max_rad &&
        elevation_max_rad < M_PI / 2)) {
    throw InputError("", "ReViewOptions.elevation_min_rad",
                     "invalid elevation range (the camera stays above the table)");
  }
  if (!(closer_factor > 0.0 && closer_factor < 1.0)) {
    throw InputError("", "ReViewOptions.closer_factor",
                     "must be in (0, 1), not " + std::to_string(closer_factor));
  }
  if (obstacle_depth_m < 0.0 || obstacle_depth_step_m < 0.0) {
    throw InputError("", "ReViewOptions.obstacle_depth_m", "must not be negative");
  }
  if (azimuth_steps < 1 || elevations_deg.empty() || distances_m.empty()) {
    throw InputError("", "ReViewOptions.azimuth_steps", "the candidate set is empty");
  }
}

namespace {

// The rule's conditions in order, each with the reason a view that fails it is given.
std::vector<std::pair<bool, std::string>> ReViewConditions(const ViewEvidence& view,
                                                           const ReViewOptions& options) {
  return {{view.segmented, "not_segmented"},
          {view.classified, "misclassified"},
          {view.registration_failure.empty(), view.registration_failure},
          {view.fitness >= options.min_fitness, "low_fitness"},
          {view.segment_pixels >= options.min_segment_pixels, "small_segment"},
          {view.feasible_grasp, "no_feasible_grasp"},
          {view.region_points_confirmed >= options.min_region_points, "grasp_region_unseen"}};
}

}  // namespace

std::string ReViewReason(const ViewEvidence& view, const ReViewOptions& options) {
  for (const auto& [met, reason] : ReViewConditions(view, options)) {
    if (!met) return reason;
  }
  return "";
}

int ReViewConditionsMet(const ViewEvidence& view, const ReViewOptions& options) {
  int met = 0;
  for (const auto& condition : ReViewConditions(view, options)) met += condition.first;
  return met;
}

Eigen::Vector3d TurnCentre(const ObjectModel& model, const PointCloud& model_M) {
  const AxisAlignedBox box = ComputeBoundingBox(model.mesh);
  if (model_M.size() == 0) return box.Center();
  std::vector<double> xs, ys;
  for (const Eigen::Vector3d& p : model_M.points) {
    xs.push_back(p.x());
    ys.push_back(p.y());
  }
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
  return {xs[xs.size() / 2], ys[ys.size() / 2], box.Center().z()};
}

std::vector<PoseHypothesis> PoseHypotheses(const ObjectModel& model, const PointCloud& model_M,
                                           const Eigen::Isometry3d* X_WO_estimate,
                                           const Eigen::Vector3d& centre_W, double table_top_z,
                                           int turns) {
  const AxisAlignedBox box = ComputeBoundingBox(model.mesh);
  const Eigen::Vector3d centre_O = TurnCentre(model, model_M);
  std::vector<PoseHypothesis> hypotheses;
  Eigen::Vector3d centre = centre_W;
  if (X_WO_estimate != nullptr) {
    centre = *X_WO_estimate * centre_O;
    hypotheses.push_back({*X_WO_estimate});
    for (int k = 1; k < turns; ++k) {
      const Eigen::Isometry3d turn =
          Eigen::Translation3d(centre) *
          Eigen::AngleAxisd(2.0 * M_PI * k / turns, Eigen::Vector3d::UnitZ()) *
          Eigen::Translation3d(-centre);
      hypotheses.push_back({turn * *X_WO_estimate});
    }
  }
  // Standing upright (model +z up, its lowest point on the table) at the centre's x, y.
  for (int k = 0; k < turns; ++k) {
    const Eigen::Matrix3d R(Eigen::AngleAxisd(2.0 * M_PI * k / turns, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d centre_up(centre.x(), centre.y(),
                                    table_top_z + (centre_O.z() - box.min.z()));
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() = R;
    X_WO.translation() = centre_up - R * centre_O;
    hypotheses.push_back({X_WO});
  }
  return hypotheses;
}

std::vector<PoseHypothesis> OpenHypotheses(const std::vector<PoseHypothesis>& hypotheses,
                                           const std::vector<SeenView>& views,
                                           const PointCloud& model_M) {
  if (hypotheses.empty()) return {};
  const std::vector<int> every = EveryPoint(static_cast<int>(model_M.size()));
  const auto seen_through = [&](const PoseHypothesis& h, const SeenView& view) {
    const FreeSpaceCounts counts =
        CountFreeSpace(*view.frame, model_M, every, view.X_WC.inverse() * h.X_WO, 0.01);
    const int facing = counts.supported + counts.violated;
    return facing > 0 ? static_cast<double>(counts.violated) / facing : 0.0;
  };
  std::vector<double> estimate_share;
  for (const SeenView& view : views) estimate_share.push_back(seen_through(hypotheses[0], view));
  std::vector<PoseHypothesis> open = {hypotheses[0]};
  for (size_t h = 1; h < hypotheses.size(); ++h) {
    bool contradicted = false;
    for (size_t v = 0; v < views.size() && !contradicted; ++v) {
      contradicted = seen_through(hypotheses[h], views[v]) > estimate_share[v] + 0.1;
    }
    if (!contradicted) open.push_back(hypotheses[h]);
  }
  return open;
}

ViewpointScore ScoreViewpoint(const sim::CameraPlacement& placement, const ViewChoice& choice,
                              const ReViewOptions& options) {
  ViewpointScore score;
  if (choice.model_M == nullptr || choice.hypotheses.empty()) return score;
  const Eigen::Isometry3d X_CW = sim::CameraPoseLookingAt(placement, choice.look_at_W).inverse();
  constexpr int kScale = 4;
  CoarseImage obstacles = MakeCoarse(choice.intrinsics, kScale);
  for (const Eigen::Vector3d& p_W : choice.obstacles_W) {
    Splat(&obstacles, X_CW * p_W, options.obstacle_spacing_m);
  }

  const Eigen::Isometry3d X_CM0 = X_CW * choice.hypotheses.front().X_WO;
  const CoarseImage estimate =
      ModelView(obstacles, *choice.model_M, X_CM0, options.model_spacing_m);
  int shown = 0;
  for (float z : estimate.depth) shown += Shows(z);
  score.size = std::min(1.0, static_cast<double>(shown) * kScale * kScale /
                                 std::max(1, 2 * options.min_segment_pixels));

  if (!choice.region_points_O.empty()) {
    int visible = 0;
    for (size_t i = 0; i < choice.region_points_O.size(); ++i) {
      const Eigen::Vector3d p = X_CM0 * choice.region_points_O[i];
      if (i < choice.region_normals_O.size() &&
          (X_CM0.linear() * choice.region_normals_O[i]).dot(-p) <= 0.0) {
        continue;
      }
      const long pixel = PixelOf(estimate, p);
      if (pixel < 0 || !Shows(estimate.depth[pixel])) continue;
      visible += p.z() <= estimate.depth[pixel] + 0.01;
    }
    score.region = std::min(1.0, 2.0 * visible / choice.region_points_O.size());
  }

  double disagreement = 0.0;
  for (size_t h = 1; h < choice.hypotheses.size(); ++h) {
    const CoarseImage other = ModelView(obstacles, *choice.model_M,
                                        X_CW * choice.hypotheses[h].X_WO, options.model_spacing_m);
    int either = 0, differ = 0;
    for (size_t k = 0; k < other.depth.size(); ++k) {
      const bool a = Shows(estimate.depth[k]), b = Shows(other.depth[k]);
      if (!a && !b) continue;
      ++either;
      differ += a != b || std::abs(estimate.depth[k] - other.depth[k]) > 0.015f;
    }
    disagreement += either > 0 ? static_cast<double>(differ) / either : 0.0;
  }
  if (choice.hypotheses.size() > 1) {
    score.disagreement = disagreement / static_cast<double>(choice.hypotheses.size() - 1);
  }
  score.score = score.disagreement + 0.5 * score.region + 0.5 * score.size;
  return score;
}

void AddSeenObstacles(const std::vector<Eigen::Vector3d>& seen_W, const Eigen::Vector3d& camera_W,
                      const ReViewOptions& options, ViewChoice* choice) {
  const int steps = options.obstacle_depth_step_m > 0.0
                        ? static_cast<int>(std::floor(
                              options.obstacle_depth_m / options.obstacle_depth_step_m + 1e-9))
                        : 0;
  for (const Eigen::Vector3d& p : seen_W) {
    const Eigen::Vector3d away = (p - camera_W).normalized();
    for (int k = 0; k <= steps; ++k) {
      choice->obstacles_W.push_back(p + (k * options.obstacle_depth_step_m) * away);
    }
  }
}

sim::CameraPlacement NextView(const ViewChoice& choice, const ReViewOptions& options) {
  MESHGRASP_DEMAND(!choice.used.empty());
  if (options.policy == ReViewPolicy::kSimple || choice.model_M == nullptr ||
      choice.hypotheses.empty()) {
    return SimpleNextView(choice, options);
  }
  const sim::CameraPlacement& current = choice.used.back();
  sim::CameraPlacement best = SimpleNextView(choice, options);
  double best_score = -1.0;
  for (int a = 0; a < options.azimuth_steps; ++a) {
    for (const double elevation_deg : options.elevations_deg) {
      for (const double distance_m : options.distances_m) {
        sim::CameraPlacement candidate = current;
        candidate.azimuth_rad = current.azimuth_rad + 2.0 * M_PI * a / options.azimuth_steps;
        candidate.elevation_rad = elevation_deg * kDegree;
        candidate.distance_m = distance_m;
        candidate = Clamped(candidate, options);
        bool seen = false;
        for (const sim::CameraPlacement& used : choice.used) {
          seen = seen || SameViewpoint(candidate, used);
        }
        if (seen) continue;
        const double score = ScoreViewpoint(candidate, choice, options).score;
        if (score > best_score + 1e-12) {
          best_score = score;
          best = candidate;
        }
      }
    }
  }
  return best;
}

}  // namespace meshgrasp::grasp
