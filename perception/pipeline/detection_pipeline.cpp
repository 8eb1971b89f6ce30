#include "perception/pipeline/detection_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "perception/core/error.h"
#include "perception/core/stopwatch.h"
#include "perception/registration/alignment_score.h"

namespace meshgrasp {

std::vector<std::uint8_t> TransferMask(const SegmentationResult& segmentation) {
  std::vector<std::uint8_t> mask;
  if (!segmentation.plane_found) return mask;  // empty: every pixel
  mask.resize(segmentation.plane_mask.size());
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = segmentation.plane_mask[i] == 0;
  return mask;
}
RegistrationView WithUprightPrior(RegistrationView view, const ObjectModel& model,
                                  const SegmentationResult& segmentation, bool upright_prior) {
  if (!segmentation.plane_found) return view;
  view.support_normal_C = segmentation.plane.head<3>();
  if (upright_prior && model.symmetry.type == Symmetry::Type::kNone) {
    view.upright_axis_C = view.support_normal_C;
  }
  return view;
}

DetectorOptions::BaselineStart ParseBaselineStart(const std::string& name,
                                                  const std::string& field) {
  if (name == "centroid") return DetectorOptions::BaselineStart::kCentroid;
  if (name == "upright") return DetectorOptions::BaselineStart::kUpright;
  throw InputError("", field, "unknown start '" + name + "' (known: centroid, upright)");
}

const char* ToString(DetectorOptions::BaselineStart start) {
  return start == DetectorOptions::BaselineStart::kCentroid ? "centroid" : "upright";
}

DetectorOptions PaperPipelineOptions(DetectorOptions options) {
  options.method = RegistrationMethod::kPaper;
  options.segmentation.remove_support_plane = false;
  options.segmentation.min_region_pixels = 1;
  options.segmentation.topk = 5;
  options.verify_margin = 0.0;
  options.ransac.variant = RansacOptions::Variant::kPaper;
  options.ransac.paper.min_fitness = 0.0;
  options.icp.variant = IcpOptions::Variant::kClassic;
  options.complete_segments = false;
  options.upright_prior = false;
  options.transfer.rule = RegionTransferOptions::Rule::kProjection;
  options.pose_check.enabled = false;
  return options;
}

namespace {

bool BetterDetection(const Detection& a, const Detection& b) {
  const bool a_ok = a.registration.status == RegistrationStatus::kOk;
  const bool b_ok = b.registration.status == RegistrationStatus::kOk;
  if (a_ok != b_ok) return a_ok;
  if (a.score != b.score) return a.score > b.score;
  return a.segment < b.segment;
}

}  // namespace

const char* ToString(RegistrationMethod method) {
  for (const RegistrationMethodName& entry : kRegistrationMethodNames) {
    if (entry.method == method) return entry.name;
  }
  return "unknown";
}

const char* MethodKey(RegistrationMethod method) {
  for (const RegistrationMethodName& entry : kRegistrationMethodNames) {
    if (entry.method == method) return entry.key;
  }
  return "unknown";
}

RegistrationMethod ParseRegistrationMethod(const std::string& name, const std::string& field) {
  std::string known;
  for (const RegistrationMethodName& entry : kRegistrationMethodNames) {
    if (name == entry.name) return entry.method;
    known += (known.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw InputError("", field, "unknown method '" + name + "' (known: " + known + ")");
}

void DetectorOptions::Validate() const {
  segmentation.Validate();
  cloud.Validate();
  fpfh.Validate();
  ransac.Validate();
  icp.Validate();
  transfer.Validate();
  pose_check.Validate();
  colour_hole_options.Validate("DetectorOptions.colour_hole_options");
  if (model_samples < 100) throw InputError("", "DetectorOptions.model_samples", "at least 100");
  if (region_samples < 10) throw InputError("", "DetectorOptions.region_samples", "at least 10");
  if (min_segment_points < 3)
    throw InputError("", "DetectorOptions.min_segment_points", "at least 3");
  if (!(std::isfinite(verify_margin) && verify_margin >= 0.0)) {
    throw InputError("", "DetectorOptions.verify_margin", "must be finite and non-negative");
  }
  if (verify_classes < 2) throw InputError("", "DetectorOptions.verify_classes", "at least 2");
  if (baseline_turns < 1) throw InputError("", "DetectorOptions.baseline_turns", "at least 1");
  if (!(verify_min_score >= 0.0 && verify_min_score <= 1.0)) {
    throw InputError("", "DetectorOptions.verify_min_score", "must be in [0, 1]");
  }
}

ModelDatabase::ModelDatabase(const DetectorOptions& options) : options_(options) {
  options_.Validate();
}

const PreparedModel& ModelDatabase::Get(const ObjectModel& model) {
  const auto found = models_.find(model.name);
  if (found != models_.end()) return *found->second;
  auto prepared = std::make_unique<PreparedModel>();
  prepared->model = &model;
  prepared->features.cloud =
      SampleModelCloud(model.mesh, options_.cloud, options_.model_samples, options_.seed);
  prepared->features.features = ComputeFpfh(prepared->features.cloud, options_.fpfh);
  prepared->features.surface =
      SampleModelSurface(model.mesh, options_.ransac.fast.polish, options_.seed + 3);
  prepared->regions = SampleGraspRegions(model, options_.region_samples, options_.seed + 1);
  for (const SurfaceSample& s : SampleSurfaceUniform(model.mesh, 2000, options_.seed + 2)) {
    prepared->error_points_O.push_back(s.p_O);
  }
  const PreparedModel& reference = *prepared;
  models_[model.name] = std::move(prepared);
  return reference;
}

SegmentCloud MakeSegmentCloud(const RgbdFrame& frame, const Segment& segment,
                              const DetectorOptions& options) {
  SegmentCloud out;
  const PointCloud raw = BackProjectDepth(frame, segment.mask);
  out.cloud = EstimateNormals(VoxelDownsample(raw, options.cloud.voxel_size_m), options.cloud,
                              Eigen::Vector3d::Zero());
  if (static_cast<int>(out.cloud.size()) >= options.min_segment_points) {
    ComputeSegmentFeatures(&out, options);
  }
  return out;
}

void ComputeSegmentFeatures(SegmentCloud* segment, const DetectorOptions& options) {
  const int size = static_cast<int>(segment->cloud.size());
  const bool fast_only = options.method == RegistrationMethod::kProposed &&
                         options.ransac.variant == RansacOptions::Variant::kFast;
  ComputeSceneFeatures(segment, options.fpfh,
                       fast_only ? RegistrationPoints(size, options.ransac) : EveryPoint(size));
}

namespace {

// RegistrationResult::score for the methods without a judge of their own: the fitness.
RegistrationResult WithFitnessScore(RegistrationResult result) {
  result.score = result.status == RegistrationStatus::kOk ? result.fitness : 0.0;
  return result;
}

// The ICP baselines' starts (DetectorOptions::baseline_start), centroids matched.
std::vector<Eigen::Isometry3d> BaselineStarts(const PointCloud& model, const PointCloud& scene,
                                              const RegistrationView& view,
                                              const DetectorOptions& options) {
  if (options.baseline_start == DetectorOptions::BaselineStart::kCentroid) {
    return {CentroidInitialGuess(model, scene)};
  }
  const Eigen::Vector3d up_C = view.support_normal_C.squaredNorm() > 0.0
                                   ? view.support_normal_C.normalized()
                                   : Eigen::Vector3d(0.0, -1.0, 0.0);
  // R_up takes the model's z to up_C; lying turns the model's z across it first.
  const Eigen::Matrix3d R_up =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up_C).toRotationMatrix();
  const Eigen::Matrix3d R_lying =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d orientations[] = {Eigen::Matrix3d::Identity(), R_lying};
  std::vector<Eigen::Isometry3d> starts;
  for (const Eigen::Matrix3d& R_O : orientations) {
    for (int k = 0; k < options.baseline_turns; ++k) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(2.0 * M_PI * k / options.baseline_turns, up_C).toRotationMatrix();
      starts.push_back(CentroidInitialGuess(model, scene, turn * R_up * R_O));
    }
  }
  return starts;
}

// The segment as a feature-based `method` reads it: as it is for the fast form and for a segment
// with every point; else (a thinned segment, a method that reads every point) its cloud with
// features at every point, computed into `storage`.
const SceneFeatures& SceneFor(const SegmentCloud& segment, RegistrationMethod method,
                              const DetectorOptions& options, SceneFeatures* storage) {
  const bool fast = method == RegistrationMethod::kProposed &&
                    options.ransac.variant == RansacOptions::Variant::kFast;
  if (fast || !segment.thinned()) return segment;
  storage->cloud = segment.cloud;
  ComputeSceneFeatures(storage, options.fpfh, EveryPoint(static_cast<int>(segment.cloud.size())));
  return *storage;
}

}  // namespace

RegistrationResult RegisterModel(const PreparedModel& model, const SegmentCloud& segment,
                                 RegistrationMethod method, const DetectorOptions& options,
                                 const RegistrationView& view) {
  if (static_cast<int>(segment.cloud.size()) < options.min_segment_points ||
      model.features.cloud.size() < 3) {
    RegistrationResult result;
    result.status = RegistrationStatus::kTooFewPoints;
    return result;
  }
  IcpOptions icp = options.icp;
  SceneFeatures computed;  // features a method needs that the segment lacks
  switch (method) {
    case RegistrationMethod::kProposed:
      if (options.ransac.variant == RansacOptions::Variant::kFast) {
        return RegisterFpfhRansac(model.features, SceneFor(segment, method, options, &computed),
                                  options.ransac, icp, view);  // sets its own score
      }
      return WithFitnessScore(RegisterFpfhRansac(model.features,
                                                 SceneFor(segment, method, options, &computed),
                                                 options.ransac, icp, view));
    case RegistrationMethod::kPaper: {
      RansacOptions paper = options.ransac;
      paper.variant = RansacOptions::Variant::kPaper;
      return WithFitnessScore(RegisterFpfhRansac(
          model.features, SceneFor(segment, method, options, &computed), paper, icp, view));
    }
    case RegistrationMethod::kPrerejective:
      return WithFitnessScore(
          RegisterPrerejective(model.features, SceneFor(segment, method, options, &computed),
                               options.ransac.prerejective, icp, options.ransac.seed));
    case RegistrationMethod::kIcpClassic:
      icp.variant = IcpOptions::Variant::kClassic;
      break;
    case RegistrationMethod::kIcpWithNormals:
      icp.variant = IcpOptions::Variant::kWithNormals;
      break;
    case RegistrationMethod::kIcpNonLinear:
      icp.variant = IcpOptions::Variant::kNonLinear;
      break;
  }
  // The baselines of Table 1: ICP alone from each start (DetectorOptions::baseline_start) with
  // the proposed method's correspondence distance, the best fit kept and judged by the proposed
  // method's fitness rule (FastRansacOptions::min_fitness), so that every column is judged alike.
  const CloudKdTree model_tree(model.features.cloud);
  // With several starts, each gets a short ICP (kCoarseIterations) and the best of them the full
  // one.
  constexpr int kCoarseIterations = 8;
  const std::vector<Eigen::Isometry3d> starts =
      BaselineStarts(model.features.cloud, segment.cloud, view, options);
  IcpOptions coarse = icp;
  if (starts.size() > 1) coarse.max_iterations = std::min(icp.max_iterations, kCoarseIterations);
  RegistrationResult best;
  double icp_ms = 0.0;
  int without_correspondences = 0;
  for (size_t k = 0; k < starts.size(); ++k) {
    RegistrationResult fit = RefineIcpWithTree(model_tree, segment.cloud, starts[k], coarse);
    icp_ms += fit.icp_ms;
    without_correspondences += fit.icp_without_correspondences;
    const bool ok = fit.status == RegistrationStatus::kOk;
    if (k == 0 || (ok && (best.status != RegistrationStatus::kOk || fit.fitness > best.fitness))) {
      best = std::move(fit);
    }
  }
  if (starts.size() > 1 && best.status == RegistrationStatus::kOk) {
    best = RefineIcpWithTree(model_tree, segment.cloud, best.X_CM, icp);
    icp_ms += best.icp_ms;
    without_correspondences += best.icp_without_correspondences;
  }
  best.icp_ms = icp_ms;
  best.icp_without_correspondences = without_correspondences;  // every run's, not the best's
  if (best.status == RegistrationStatus::kOk && best.fitness < options.ransac.fast.min_fitness) {
    best.status = RegistrationStatus::kNeedsNewViewpoint;
  }
  return WithFitnessScore(best);
}

std::vector<int> SplitOffSegments(const RgbdFrame& frame, const SegmentationResult& segmentation,
                                  int segment, const PreparedModel& model,
                                  const Eigen::Isometry3d& X_CM) {
  constexpr int kTouchPx = 2, kShadowPx = 12;
  constexpr double kSphereMarginM = 0.01, kInsideShare = 0.8;
  const int width = frame.width(), height = frame.height();
  const Segment& own = segmentation.segments[segment];
  // The segment's mask, spread through pixels without depth up to kShadowPx away (the shadow a
  // structured-light sensor leaves beside a depth jump: a handle seen beside its body can lie
  // across one), then grown by kTouchPx; within its box grown as much.
  const int reach = kShadowPx + kTouchPx;
  const int x0 = std::max(0, own.x - reach), y0 = std::max(0, own.y - reach);
  const int x1 = std::min(width - 1, own.x + own.w - 1 + reach);
  const int y1 = std::min(height - 1, own.y + own.h - 1 + reach);
  const int box_w = x1 - x0 + 1, box_h = y1 - y0 + 1;
  const auto at = [&](int u, int v) { return static_cast<size_t>(v - y0) * box_w + (u - x0); };
  std::vector<int> steps(static_cast<size_t>(box_w) * box_h, -1);
  std::vector<std::pair<int, int>> queue;
  for (int v = own.y; v < own.y + own.h; ++v) {
    for (int u = own.x; u < own.x + own.w; ++u) {
      if (!own.mask[static_cast<size_t>(v) * width + u]) continue;
      steps[at(u, v)] = 0;
      queue.emplace_back(u, v);
    }
  }
  for (size_t head = 0; head < queue.size(); ++head) {  // breadth first: steps are distances
    const auto [u, v] = queue[head];
    const int next = steps[at(u, v)] + 1;
    if (next > kShadowPx) continue;
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < x0 || uu > x1 || vv < y0 || vv > y1 || steps[at(uu, vv)] >= 0) continue;
        if (IsValidDepth(frame.depth_m[static_cast<size_t>(vv) * width + uu])) continue;
        steps[at(uu, vv)] = next;
        queue.emplace_back(uu, vv);
      }
    }
  }
  std::vector<std::uint8_t> grown(steps.size(), 0);
  for (const auto& [u, v] : queue) {
    for (int dv = -kTouchPx; dv <= kTouchPx; ++dv) {
      for (int du = -kTouchPx; du <= kTouchPx; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < x0 || uu > x1 || vv < y0 || vv > y1) continue;
        grown[at(uu, vv)] = 1;
      }
    }
  }
  // The posed model's bounding sphere.
  const CentroidSphere sphere = ComputeCentroidSphere(model.features.cloud);
  const Eigen::Vector3d centre_C = X_CM * sphere.centroid;
  const double reach_squared =
      (sphere.radius_m + kSphereMarginM) * (sphere.radius_m + kSphereMarginM);
  std::vector<int> out;
  for (int t = 0; t < static_cast<int>(segmentation.segments.size()); ++t) {
    if (t == segment) continue;
    const Segment& other = segmentation.segments[t];
    if (other.x > x1 || other.y > y1 || other.x + other.w - 1 < x0 || other.y + other.h - 1 < y0) {
      continue;  // boxes apart: the masks cannot touch
    }
    bool touches = false;
    int with_depth = 0, inside = 0;
    for (int v = other.y; v < other.y + other.h; ++v) {
      for (int u = other.x; u < other.x + other.w; ++u) {
        const size_t i = static_cast<size_t>(v) * width + u;
        if (!other.mask[i]) continue;
        if (u >= x0 && u <= x1 && v >= y0 && v <= y1 && grown[at(u, v)]) {
          touches = true;
        }
        const float z = frame.depth_m[i];
        if (!IsValidDepth(z)) continue;
        ++with_depth;
        inside += (frame.intrinsics.BackProject(u, v, z) - centre_C).squaredNorm() <= reach_squared;
      }
    }
    if (touches && with_depth > 0 && inside >= kInsideShare * with_depth) out.push_back(t);
  }
  return out;
}

Segment JoinSegments(const SegmentationResult& segmentation, int segment,
                     const std::vector<int>& parts) {
  Segment joined = segmentation.segments[segment];
  int x1 = joined.x + joined.w - 1, y1 = joined.y + joined.h - 1;
  for (int t : parts) {
    const Segment& part = segmentation.segments[t];
    for (size_t i = 0; i < joined.mask.size(); ++i) joined.mask[i] |= part.mask[i];
    joined.pixel_count += part.pixel_count;
    x1 = std::max(x1, part.x + part.w - 1), y1 = std::max(y1, part.y + part.h - 1);
    joined.x = std::min(joined.x, part.x), joined.y = std::min(joined.y, part.y);
  }
  joined.w = x1 - joined.x + 1, joined.h = y1 - joined.y + 1;
  return joined;
}

RegistrationResult RegisterProposedCompleted(const PreparedModel& model, const SegmentCloud& cloud,
                                             const RgbdFrame& frame,
                                             const SegmentationResult& segmentation, int segment,
                                             const DetectorOptions& options,
                                             std::vector<int>* merged) {
  if (merged != nullptr) merged->clear();
  RegistrationView view =
      WithUprightPrior({&frame}, *model.model, segmentation, options.upright_prior);
  // One mask for the segment's own registration and the joined one: the parts a join adds are
  // the object's too, and their holes lie inside the same margin.
  const std::vector<std::uint8_t> holes =
      options.colour_holes
          ? ColourSupportedHoles(frame, segmentation.segments[segment], options.colour_hole_options)
          : std::vector<std::uint8_t>();
  if (!holes.empty()) view.colour_holes = &holes;
  view.segment_pixels = segmentation.segments[segment].pixel_count;
  RegistrationResult first =
      RegisterModel(model, cloud, RegistrationMethod::kProposed, options, view);
  if (!options.complete_segments || first.status != RegistrationStatus::kOk) return first;
  const std::vector<int> parts = SplitOffSegments(frame, segmentation, segment, model, first.X_CM);
  if (parts.empty()) return first;
  const SegmentCloud joined_cloud =
      MakeSegmentCloud(frame, JoinSegments(segmentation, segment, parts), options);
  RegistrationResult second =
      RegisterModel(model, joined_cloud, RegistrationMethod::kProposed, options, view);
  second.ransac_ms += first.ransac_ms;
  second.icp_ms += first.icp_ms;
  if (second.status != RegistrationStatus::kOk) return first;
  // The first pose judged on the joined cloud: its agreement with the view (score / fitness)
  // times its fitness there.
  double fitness_joined = 0.0, rmse = 0.0;
  ScoreAlignment(model.features.cloud, joined_cloud.cloud, first.X_CM,
                 options.icp.inlier_distance_m, &fitness_joined, &rmse);
  const double first_joined =
      first.fitness > 0.0 ? first.score / first.fitness * fitness_joined : 0.0;
  if (second.score <= first_joined) return first;
  if (merged != nullptr) *merged = parts;
  return second;
}

Detection DetectInSegment(const RgbdFrame& frame, const SegmentationResult& segmentation,
                          int segment, const SegmentCloud& cloud, const PreparedModel& model,
                          RegistrationMethod method, const DetectorOptions& options,
                          DetectionTiming* timing, std::vector<int>* merged) {
  if (merged != nullptr) merged->clear();
  Detection detection;
  detection.class_id = model.model->class_id;
  detection.class_name = model.model->name;
  detection.segment = segment;
  auto start = std::chrono::steady_clock::now();
  detection.registration =
      method == RegistrationMethod::kProposed && options.complete_segments
          ? RegisterProposedCompleted(model, cloud, frame, segmentation, segment, options, merged)
          : RegisterModel(
                model, cloud, method, options,
                WithUprightPrior({&frame}, *model.model, segmentation, options.upright_prior));
  if (timing != nullptr) timing->register_ms += MillisecondsSince(start);
  // The registration's own judge: for the proposed method the fitness x the share of facing
  // model points the depth image confirms, so that a small segment a model swallows whole
  // (fitness 1, most of the model unseen where the camera looks) does not outrank the object.
  detection.score = detection.registration.score;
  if (detection.registration.status == RegistrationStatus::kOk) {
    start = std::chrono::steady_clock::now();
    detection.regions = TransferGraspRegions(model.regions, detection.registration.X_CM, frame,
                                             TransferMask(segmentation), options.transfer);
    if (timing != nullptr) timing->transfer_ms += MillisecondsSince(start);
  }
  return detection;
}

PoseCheck CheckRegisteredPose(const RgbdFrame& frame, const PreparedModel& model,
                              const SegmentCloud& segment, const RegistrationResult& registration,
                              const DetectorOptions& options) {
  if (registration.status != RegistrationStatus::kOk) return PoseCheck{};
  return CheckPose(frame, model.features.cloud, model.model->diameter_m, segment.cloud,
                   registration.X_CM, options.pose_check);
}

FrameDetections DetectObject(const RgbdFrame& frame, const ObjectModel& model,
                             ModelDatabase* database, const DetectorOptions& given) {
  const DetectorOptions options =
      given.method == RegistrationMethod::kPaper ? PaperPipelineOptions(given) : given;
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  FrameDetections out;
  auto stage = std::chrono::steady_clock::now();
  out.segmentation = SegmentDepth(frame, options.segmentation);
  out.timing.segment_ms = MillisecondsSince(stage);
  const PreparedModel& prepared = database->Get(model);
  for (size_t s = 0; s < out.segmentation.segments.size(); ++s) {
    stage = std::chrono::steady_clock::now();
    const SegmentCloud cloud = MakeSegmentCloud(frame, out.segmentation.segments[s], options);
    out.timing.cloud_ms += MillisecondsSince(stage);
    out.detections.push_back(DetectInSegment(frame, out.segmentation, static_cast<int>(s), cloud,
                                             prepared, options.method, options, &out.timing));
  }
  std::stable_sort(out.detections.begin(), out.detections.end(), BetterDetection);
  out.timing.total_ms = MillisecondsSince(start);
  return out;
}

ClassDecision DecideClass(const std::vector<ClassScore>& ranking, const RgbdFrame& frame,
                          const SegmentationResult& segmentation, const SegmentCloud& cloud,
                          const ObjectLibrary& library, ModelDatabase* database,
                          const DetectorOptions& options) {
  MESHGRASP_DEMAND(!ranking.empty());
  ClassDecision decision;
  decision.classifier = ranking.front();
  decision.class_id = ranking.front().class_id;
  decision.score = ranking.front().score;
  if (decision.class_id <= 0 || options.verify_margin <= 0.0) return decision;
  std::vector<const ObjectModel*> rivals;
  for (const ClassScore& c : ranking) {
    if (c.class_id <= 0) continue;
    if (decision.classifier.score - c.score > options.verify_margin) break;  // ranking is sorted
    if (const ObjectModel* model = library.FindClass(c.class_id)) rivals.push_back(model);
    if (static_cast<int>(rivals.size()) == options.verify_classes) break;
  }
  if (rivals.size() < 2) return decision;
  DetectorOptions proposed = options;
  proposed.method = RegistrationMethod::kProposed;
  // The classifier's class stands unless a rival's model explains the view (verify_min_score)
  // better than its own: where no model fits (a failed registration), fits decide nothing.
  double best = -1.0;
  for (const ObjectModel* model : rivals) {
    const RegistrationResult fit =
        RegisterModel(database->Get(*model), cloud, RegistrationMethod::kProposed, proposed,
                      WithUprightPrior({&frame}, *model, segmentation, options.upright_prior));
    decision.fits.push_back({model->class_id, fit.score});
    if (model->class_id == decision.classifier.class_id) {
      best = std::max(best, fit.score);
    } else if (fit.score >= options.verify_min_score && fit.score > best) {
      best = fit.score;  // ties keep the classifier's order
      decision.class_id = model->class_id;
    }
  }
  for (const ClassScore& c : ranking) {
    if (c.class_id == decision.class_id) decision.score = c.score;
  }
  return decision;
}

FrameDetections DetectWithClassifier(const RgbdFrame& frame, const ObjectLibrary& library,
                                     const SegmentClassifier& classifier, ModelDatabase* database,
                                     const DetectorOptions& given) {
  const DetectorOptions options =
      given.method == RegistrationMethod::kPaper ? PaperPipelineOptions(given) : given;
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  FrameDetections out;
  auto stage = std::chrono::steady_clock::now();
  out.segmentation = SegmentDepth(frame, options.segmentation);
  out.timing.segment_ms = MillisecondsSince(stage);
  for (size_t s = 0; s < out.segmentation.segments.size(); ++s) {
    stage = std::chrono::steady_clock::now();
    const std::vector<ClassScore> ranking = classifier.Rank(frame, out.segmentation.segments[s]);
    MESHGRASP_DEMAND(!ranking.empty());
    out.timing.classify_ms += MillisecondsSince(stage);
    const ClassScore& label = ranking.front();
    if (label.class_id <= 0 || library.FindClass(label.class_id) == nullptr) continue;
    stage = std::chrono::steady_clock::now();
    const SegmentCloud cloud = MakeSegmentCloud(frame, out.segmentation.segments[s], options);
    out.timing.cloud_ms += MillisecondsSince(stage);
    stage = std::chrono::steady_clock::now();
    const ClassDecision decision =
        DecideClass(ranking, frame, out.segmentation, cloud, library, database, options);
    out.timing.classify_ms += MillisecondsSince(stage);
    const ObjectModel* model = library.FindClass(decision.class_id);
    MESHGRASP_DEMAND(model != nullptr);
    Detection detection =
        DetectInSegment(frame, out.segmentation, static_cast<int>(s), cloud, database->Get(*model),
                        options.method, options, &out.timing);
    detection.score = decision.score;
    detection.pose_check =
        CheckRegisteredPose(frame, database->Get(*model), cloud, detection.registration, options);
    if (!detection.pose_check.passed) {
      detection.rejected_class_id = detection.class_id;
      detection.class_id = 0;
      detection.class_name = "background";
      detection.regions.clear();
    }
    out.detections.push_back(std::move(detection));
  }
  std::stable_sort(out.detections.begin(), out.detections.end(), BetterDetection);
  out.timing.total_ms = MillisecondsSince(start);
  return out;
}

}  // namespace meshgrasp
