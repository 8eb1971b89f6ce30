#include "grasp/grasp_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/core/stopwatch.h"

namespace meshgrasp::grasp {
namespace {

using Clock = std::chrono::steady_clock;

// The scene's objects: the target, 0..max other library objects (other classes), distractors.
sim::SceneRandomization ComposeScene(const ObjectLibrary& library, const ObjectModel& target,
                                     const TrialOptions& options, Random* composition) {
  sim::SceneRandomization randomization;
  randomization.objects = {target.name};
  std::vector<std::string> others;
  for (const ObjectModel& model : library.objects()) {
    if (model.name != target.name) others.push_back(model.name);
  }
  const int other_count =
      std::min<int>(composition->Index(options.max_other_objects + 1), others.size());
  for (int k = 0; k < other_count; ++k) {
    const int pick = composition->Index(static_cast<int>(others.size()));
    randomization.objects.push_back(others[pick]);
    others.erase(others.begin() + pick);
  }
  randomization.distractors = composition->Index(options.max_distractors + 1);
  randomization.appearance = options.appearance;
  randomization.stable_poses = options.stable_poses;
  return randomization;
}

// The target's segment: the main segment holding most of its visible pixels (instance 1, with
// depth), and whether the target makes up at least `min_target_fraction` of it.
using TargetSegment = ObjectSegment;
TargetSegment FindTargetSegment(const SegmentationResult& segmentation,
                                const sim::SceneFrame& frame, double min_target_fraction) {
  return FindObjectSegment(segmentation, frame.frame, frame.instance, 1, min_target_fraction);
}

// The rendered truth of each of the target's (instance 1) grasp regions: its rectangle, or
// hidden.
std::vector<TruthRegion> TruthRegions(const PreparedModel& prepared, const sim::SceneFrame& frame,
                                      int min_truth_pixels) {
  std::vector<TruthRegion> truth(prepared.regions.size());
  for (size_t r = 0; r < truth.size(); ++r) {
    truth[r].rect =
        GroundTruthRegionRect(frame.region, frame.instance, 1, static_cast<int>(r),
                              frame.frame.intrinsics.width_px, min_truth_pixels, &truth[r].hidden);
  }
  return truth;
}

// One method's registration of the target scored against the truth: pose errors, and Jaccard
// per grasp region, scored 0 when the method's class (outcome->classified) is wrong.
void ScoreMethod(const Detection& detection, double register_ms, const PreparedModel& prepared,
                 const sim::SceneFrame& frame, const std::vector<TruthRegion>& truth,
                 MethodOutcome* outcome) {
  outcome->registration = detection.registration;
  outcome->register_ms = register_ms;
  if (outcome->registration.status != RegistrationStatus::kOk) return;
  DetectionScore score = ScoreDetection(detection, prepared, frame.X_CO.front(), truth);
  outcome->error = score.error;
  outcome->pose_success = score.pose_success;
  outcome->strict_pose_success = score.strict_pose_success;
  outcome->regions = std::move(score.regions);
  outcome->pose_jaccard = score.pose_jaccard;
  outcome->jaccard = outcome->classified ? outcome->pose_jaccard : 0.0;
}

// Depth points above the table, in the world frame, for the planner's swept-volume check.
// The target's own segment is left out: those points are what the pads close on, and the
// annotation's reach check (CheckGraspReach) already keeps the fingers off the object itself.
std::vector<Eigen::Vector3d> SeenPoints(const RgbdFrame& frame, const Eigen::Isometry3d& X_WC,
                                        double table_top_z, int stride,
                                        const std::vector<std::uint8_t>& target_mask) {
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < frame.height(); v += stride) {
    for (int u = 0; u < frame.width(); u += stride) {
      if (target_mask[static_cast<size_t>(v) * frame.width() + u]) continue;
      const float z = frame.Depth(u, v);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p_W = X_WC * frame.intrinsics.BackProject(u, v, z);
      if (p_W.z() > table_top_z + 0.005) points.push_back(p_W);
    }
  }
  return points;
}

// Plans a grasp of `target` posed at X_WO and executes the best one in `world`.
GraspOutcome AttemptGrasp(const ObjectModel& target, const Eigen::Isometry3d& X_WO,
                          const GraspScene& scene, sim::PhysicsWorld* world,
                          const TrialOptions& options) {
  const Clock::time_point start = Clock::now();
  GraspOutcome outcome;
  const GraspPlan plan = PlanGrasp(target, X_WO, scene, options.gripper.geometry, options.planner);
  outcome.plan_ms = MillisecondsSince(start);
  for (const GraspCandidate& c : plan.candidates) outcome.feasible_frames += c.rejected.empty();
  if (plan.best() == nullptr) {
    outcome.failure = GraspFailure::kNoFeasibleGrasp;
    if (!plan.candidates.empty()) outcome.first_rejection = plan.candidates.front().rejected;
  } else {
    outcome.attempted = true;
    outcome.frame = plan.best()->name;
    outcome.attempt = ExecuteGrasp(world, 0, *plan.best(), options.planner.pregrasp_distance_m,
                                   options.gripper, options.motion);
    outcome.success = outcome.attempt.success;
    outcome.failure = outcome.attempt.failure;
  }
  outcome.wall_ms = MillisecondsSince(start);
  return outcome;
}

}  // namespace

// A trial's scene, settled and rendered. The world stays settled: the proposed grasp runs in it.
struct TrialRunner::StagedScene {
  sim::SceneDescription scene;
  std::unique_ptr<sim::PhysicsWorld> world;
  sim::SettledScene settled;
  sim::SceneFrame frame;
};

// What the trial's perception found of the target: the frame's segmentation (and, for the
// artifacts, the proposed detection), and the true class's model registered by every method
// (TrialOptions::methods' order; kPaper's by its own pipeline).
struct TrialRunner::TargetDetection {
  FrameDetections detections;
  std::vector<MethodOutcome> outcomes;  ///< segmented, class and timing filled; scored in Run
  std::vector<Detection> methods;
  std::vector<std::uint8_t> paper_mask;  ///< the paper's pipeline's target segment, when found
  double cloud_ms = 0.0;
};

TrialSeeds TrialSeeds::From(std::uint64_t seed) {
  Random streams(seed);
  TrialSeeds seeds;
  seeds.scene = streams.Fork();
  seeds.composition = streams.Fork();
  seeds.segmentation = streams.Fork();
  seeds.registration = streams.Fork();
  seeds.views = streams.Fork();
  return seeds;
}

std::vector<RegistrationMethod> ParseTrialMethods(const std::string& list,
                                                  const std::string& field) {
  if (list == "all") return {std::begin(kTrialMethods), std::end(kTrialMethods)};
  std::vector<bool> chosen(std::size(kRegistrationMethodNames), false);
  size_t begin = 0;
  while (begin <= list.size()) {
    const size_t end = std::min(list.find(',', begin), list.size());
    const std::string name = list.substr(begin, end - begin);
    if (name.empty()) throw InputError("", field, "an empty name in '" + list + "'");
    const RegistrationMethod method = ParseRegistrationMethod(name, field);
    if (chosen[static_cast<size_t>(method)]) {
      throw InputError("", field, "'" + name + "' is listed twice");
    }
    chosen[static_cast<size_t>(method)] = true;
    begin = end + 1;
  }
  std::vector<RegistrationMethod> methods;
  for (const RegistrationMethod method : kTrialMethods) {
    if (chosen[static_cast<size_t>(method)]) methods.push_back(method);
  }
  for (const RegistrationMethodName& entry : kRegistrationMethodNames) {  // not Table 1's
    const bool in_table = std::find(std::begin(kTrialMethods), std::end(kTrialMethods),
                                    entry.method) != std::end(kTrialMethods);
    if (chosen[static_cast<size_t>(entry.method)] && !in_table) methods.push_back(entry.method);
  }
  return methods;
}

TrialOptions::TrialOptions() : methods(std::begin(kTrialMethods), std::end(kTrialMethods)) {}

void TrialOptions::Validate() const {
  if (max_other_objects < 0 || max_other_objects > 4) {
    throw InputError("", "TrialOptions.max_other_objects", "must be 0..4");
  }
  if (max_distractors < 0 || max_distractors > 10) {
    throw InputError("", "TrialOptions.max_distractors", "must be 0..10");
  }
  if (!(min_target_fraction > 0.0 && min_target_fraction <= 1.0)) {
    throw InputError("", "TrialOptions.min_target_fraction", "must be in (0, 1]");
  }
  if (seen_point_stride < 1) throw InputError("", "TrialOptions.seen_point_stride", "must be >= 1");
  if (min_truth_pixels < 1) throw InputError("", "TrialOptions.min_truth_pixels", "must be >= 1");
  if (methods.empty()) throw InputError("", "TrialOptions.methods", "must name a method");
  for (size_t m = 0; m < methods.size(); ++m) {
    if (std::count(methods.begin(), methods.end(), methods[m]) > 1) {
      throw InputError("", "TrialOptions.methods",
                       std::string("lists '") + ToString(methods[m]) + "' twice");
    }
  }
  re_view.Validate();
  physics.Validate();
  detector.Validate();
  gripper.Validate();
  planner.Validate();
  motion.Validate();
}

TrialRunner::TrialRunner(const ObjectLibrary& library, const SegmentClassifier* classifier,
                         const TrialOptions& options, const SegmentClassifier* paper_classifier,
                         sim::CollisionGeometryCache* geometry)
    : library_(library),
      classifier_(classifier),
      paper_classifier_(paper_classifier != nullptr ? paper_classifier : classifier),
      options_(options) {
  options_.Validate();
  camera_ = sim::LoadCameraPreset(options_.camera);
  renderer_ = std::make_unique<sim::SceneRenderer>();
  if (geometry == nullptr) {
    own_geometry_ = std::make_unique<sim::CollisionGeometryCache>();
    geometry = own_geometry_.get();
  }
  collision_geometry_ = geometry;
  database_ = std::make_unique<ModelDatabase>(options_.detector);
}

TrialRunner::~TrialRunner() = default;

void TrialRunner::Prepare(const std::string& object) {
  const ObjectModel& model = library_.Get(object, "--object");
  database_->Get(model);
  sim::PhysicsWorld::PrepareGeometry(model, options_.physics, collision_geometry_);
}

ModelDatabase& TrialRunner::database() { return *database_; }

std::string TrialRunner::RendererDescription() const { return renderer_->Description(); }

TrialRunner::StagedScene TrialRunner::StageScene(const ObjectModel& target, const TrialSeeds& seeds,
                                                 TrialResult* result) {
  Random composition(seeds.composition);
  const sim::SceneRandomization randomization =
      ComposeScene(library_, target, options_, &composition);
  StagedScene staged;
  staged.scene = sim::RandomScene(library_, randomization, camera_, seeds.scene);
  result->other_objects = static_cast<int>(randomization.objects.size()) - 1;
  result->distractors = randomization.distractors;
  result->camera_distance_m = staged.scene.camera_placement.distance_m;
  result->camera_elevation_rad = staged.scene.camera_placement.elevation_rad;

  const Clock::time_point start = Clock::now();
  staged.world = std::make_unique<sim::PhysicsWorld>(staged.scene.table, options_.physics,
                                                     collision_geometry_);
  result->timing.world_ms = MillisecondsSince(start);
  Clock::time_point step = Clock::now();
  staged.settled = sim::SettleSceneInto(staged.scene, library_, staged.world.get());
  result->timing.settle_ms = MillisecondsSince(step);
  sim::SceneRenderTiming render_timing;
  staged.frame = renderer_->Render(staged.scene, staged.settled, library_, &render_timing);
  result->timing.draw_ms = render_timing.draw_ms;
  result->timing.sensor_ms = render_timing.sensor_ms;
  result->timing.render_ms = MillisecondsSince(start);
  const Eigen::Isometry3d& X_WO_true = staged.settled.X_WO.front();
  result->lying = std::abs((X_WO_true.linear() * Eigen::Vector3d::UnitZ()).z()) < 0.7;
  const sim::SceneFrame& frame = staged.frame;
  for (size_t i = 0; i < frame.instance.size(); ++i) {
    result->visible_pixels += frame.instance[i] == 1 && frame.frame.depth_m[i] > 0.0f;
  }
  return staged;
}

TrialRunner::TargetDetection TrialRunner::DetectTarget(
    const ObjectModel& target, const TrialSeeds& seeds, const sim::SceneFrame& frame,
    const std::vector<RegistrationMethod>& methods, TrialResult* result) {
  const RgbdFrame& rgbd = frame.frame;
  TargetDetection found;
  Clock::time_point start = Clock::now();
  SegmentationOptions segmenting = options_.detector.segmentation;
  segmenting.seed = seeds.segmentation;
  found.detections.segmentation = SegmentDepth(rgbd, segmenting);
  result->timing.segment_ms = MillisecondsSince(start);
  const SegmentationResult& segmentation = found.detections.segmentation;
  const TargetSegment target_segment =
      FindTargetSegment(segmentation, frame, options_.min_target_fraction);
  result->segment = target_segment.segment;
  result->segment_pixels = target_segment.pixels;
  result->segment_purity = target_segment.purity;
  result->segmented = target_segment.segmented;

  DetectorOptions detector = options_.detector;
  detector.ransac.seed = seeds.registration;
  const PreparedModel& prepared = database_->Get(target);
  SegmentCloud cloud;
  if (result->segmented) {
    // The target's segment cloud, for verification by model fit and for registration.
    start = Clock::now();
    cloud = MakeSegmentCloud(rgbd, segmentation.segments[result->segment], detector);
    found.cloud_ms = MillisecondsSince(start);
    start = Clock::now();
    ClassifyTarget(target, rgbd, segmentation, cloud, detector, result);
    result->timing.classify_ms = MillisecondsSince(start);
  }

  // The true class's model by every method, so that the methods' scores compare registration
  // alone: the proposed method first, and the others on the segment it registered to (joined
  // with split-off parts when segment completion joined them), so that every method sees the
  // same points.
  SegmentCloud joined;
  const SegmentCloud* shared = &cloud;
  for (const RegistrationMethod method : methods) {
    MethodOutcome outcome;
    outcome.method = method;
    Detection detection;
    if (method == RegistrationMethod::kPaper) {
      outcome = DetectTargetAsPaper(target, seeds, frame, &detection, &found.paper_mask);
    } else if (result->segmented) {
      outcome.segmented = true;
      outcome.segment_purity = result->segment_purity;
      outcome.predicted_class = result->predicted_class;
      outcome.classified = result->classified;
      DetectionTiming timing;
      std::vector<int> merged;
      detection = DetectInSegment(rgbd, segmentation, result->segment, *shared, prepared, method,
                                  detector, &timing, &merged);
      outcome.register_ms = timing.register_ms;
      if (method == RegistrationMethod::kProposed && !merged.empty()) {
        result->merged_segments = static_cast<int>(merged.size());
        joined =
            MakeSegmentCloud(rgbd, JoinSegments(segmentation, result->segment, merged), detector);
        shared = &joined;
      }
    } else {
      continue;  // not segmented: nothing to register
    }
    found.outcomes.push_back(std::move(outcome));
    found.methods.push_back(std::move(detection));
  }
  CheckClassifiedPose(target, rgbd, cloud, &found, result);
  return found;
}

void TrialRunner::CheckClassifiedPose(const ObjectModel& target, const RgbdFrame& frame,
                                      const SegmentCloud& cloud, TargetDetection* found,
                                      TrialResult* result) {
  // The pose check the pipeline applies before a classified class stands (DetectWithClassifier),
  // on the proposed registration of the decided class to its segment: when it fails, the segment
  // is background for every column that takes the trial's class.
  if (classifier_ == nullptr || !result->classified) return;
  for (size_t m = 0; m < found->outcomes.size(); ++m) {
    if (found->outcomes[m].method != RegistrationMethod::kProposed) continue;
    result->pose_check = CheckRegisteredPose(frame, database_->Get(target), cloud,
                                             found->methods[m].registration, options_.detector);
    if (result->pose_check.passed) return;
    result->predicted_class = 0;
    result->predicted_name = "background";
    result->classified = false;
    for (MethodOutcome& outcome : found->outcomes) {
      if (outcome.method == RegistrationMethod::kPaper) continue;
      outcome.predicted_class = 0;
      outcome.classified = false;
    }
    return;
  }
}

MethodOutcome TrialRunner::DetectTargetAsPaper(const ObjectModel& target, const TrialSeeds& seeds,
                                               const sim::SceneFrame& frame, Detection* detection,
                                               std::vector<std::uint8_t>* segment_mask) {
  const RgbdFrame& rgbd = frame.frame;
  DetectorOptions paper = PaperPipelineOptions(options_.detector);
  paper.segmentation.seed = seeds.segmentation;
  paper.ransac.seed = seeds.registration;
  MethodOutcome outcome;
  outcome.method = RegistrationMethod::kPaper;
  const Clock::time_point start = Clock::now();
  const SegmentationResult segmentation = SegmentDepth(rgbd, paper.segmentation);
  const TargetSegment found = FindTargetSegment(segmentation, frame, options_.min_target_fraction);
  outcome.segmented = found.segmented;
  outcome.segment_purity = found.purity;
  if (!found.segmented) return outcome;
  const Segment& segment = segmentation.segments[found.segment];
  if (paper_classifier_ != nullptr) {
    const std::vector<ClassScore> ranking = paper_classifier_->Rank(rgbd, segment);
    MESHGRASP_DEMAND(!ranking.empty());
    outcome.predicted_class = ranking.front().class_id;
  } else {
    outcome.predicted_class = target.class_id;
  }
  outcome.classified = outcome.predicted_class == target.class_id;
  const SegmentCloud cloud = MakeSegmentCloud(rgbd, segment, paper);
  *detection = DetectInSegment(rgbd, segmentation, found.segment, cloud, database_->Get(target),
                               RegistrationMethod::kPaper, paper);
  detection->segment = found.segment;
  *segment_mask = segment.mask;
  outcome.register_ms = MillisecondsSince(start);
  return outcome;
}

void TrialRunner::ClassifyTarget(const ObjectModel& target, const RgbdFrame& frame,
                                 const SegmentationResult& segmentation, const SegmentCloud& cloud,
                                 const DetectorOptions& detector, TrialResult* result) {
  // The classifier, then model fit where it hesitates (DecideClass); without a classifier the
  // class is given.
  if (classifier_ != nullptr) {
    result->class_ranking = classifier_->Rank(frame, segmentation.segments[result->segment]);
    MESHGRASP_DEMAND(!result->class_ranking.empty());
    result->svm_classified = result->class_ranking.front().class_id == target.class_id;
    const ClassDecision decision = DecideClass(result->class_ranking, frame, segmentation, cloud,
                                               library_, database_.get(), detector);
    result->predicted_class = decision.class_id;
    result->class_fits = decision.fits;
    result->class_score = decision.score;
  } else {
    result->predicted_class = target.class_id;
    result->svm_classified = true;
  }
  result->classified = result->predicted_class == target.class_id;
  const ObjectModel* predicted = library_.FindClass(result->predicted_class);
  result->predicted_name = predicted != nullptr ? predicted->name : "background";
}

namespace {

// The planner's view of the scene: the table, the camera, and the depth points off the target's
// segment (`target_mask`).
GraspScene MakeGraspScene(const sim::SceneDescription& scene, const sim::SceneFrame& frame,
                          const std::vector<std::uint8_t>& target_mask, int stride) {
  GraspScene grasp_scene;
  grasp_scene.table_top_z_m = scene.table.top_z_m;
  grasp_scene.camera_position_W = frame.X_WC.translation();
  grasp_scene.seen_points_W =
      SeenPoints(frame.frame, frame.X_WC, scene.table.top_z_m, stride, target_mask);
  return grasp_scene;
}

// Why a pipeline's estimate is not grasped, or kNone when it is to be.
GraspFailure PerceptionFailure(const MethodOutcome& outcome) {
  if (!outcome.segmented) return GraspFailure::kNotSegmented;
  if (!outcome.classified) return GraspFailure::kMisclassified;
  if (outcome.registration.status != RegistrationStatus::kOk) {
    return RegistrationFailure(outcome.registration.status);
  }
  return GraspFailure::kNone;
}

const MethodOutcome* FindMethod(const std::vector<MethodOutcome>& methods,
                                RegistrationMethod method) {
  for (const MethodOutcome& m : methods) {
    if (m.method == method) return &m;
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<sim::PhysicsWorld> TrialRunner::FreshWorld(const StagedScene& staged) const {
  auto world = std::make_unique<sim::PhysicsWorld>(staged.scene.table, options_.physics,
                                                   collision_geometry_);
  sim::SettleSceneInto(staged.scene, library_, world.get());
  return world;
}

void TrialRunner::GraspTarget(const ObjectModel& target, StagedScene* staged,
                              const std::vector<std::uint8_t>* target_mask,
                              const std::vector<std::uint8_t>& paper_mask, TrialResult* result) {
  const auto fresh_world = [&]() { return FreshWorld(*staged); };
  // The proposed grasp: the decided class and the proposed pose, in the settled world. Without
  // the trial's segment there is neither it nor the oracle's (which shares its planner's view).
  const bool runs_proposed = std::count(options_.methods.begin(), options_.methods.end(),
                                        RegistrationMethod::kProposed) > 0;
  if (target_mask == nullptr) {
    if (runs_proposed) result->proposed.failure = GraspFailure::kNotSegmented;
    result->oracle.failure = GraspFailure::kNotSegmented;
  }
  const GraspScene grasp_scene =
      target_mask != nullptr
          ? MakeGraspScene(staged->scene, staged->frame, *target_mask, options_.seen_point_stride)
          : GraspScene{};
  if (const MethodOutcome* proposed = FindMethod(result->methods, RegistrationMethod::kProposed)) {
    result->proposed.failure = PerceptionFailure(*proposed);
    if (result->proposed.failure == GraspFailure::kNone) {
      result->proposed = AttemptGrasp(target, staged->frame.X_WC * proposed->registration.X_CM,
                                      grasp_scene, staged->world.get(), options_);
    }
  }
  result->timing.grasp_ms = result->proposed.wall_ms;
  result->timing.grasp_plan_ms = result->proposed.plan_ms;
  result->timing.grasp_approach_ms = result->proposed.attempt.approach_ms;
  result->timing.grasp_close_ms = result->proposed.attempt.close_ms;
  result->timing.grasp_lift_ms = result->proposed.attempt.lift_ms;

  // The paper's grasp: its class and pose, with its own segment off the planner's points, in a
  // fresh settled world (kNotSegmented when its Algorithm 1 found none).
  if (const MethodOutcome* paper = FindMethod(result->methods, RegistrationMethod::kPaper)) {
    result->paper.failure = PerceptionFailure(*paper);
    if (result->paper.failure == GraspFailure::kNone) {
      const Clock::time_point start = Clock::now();
      const auto world = fresh_world();
      result->paper = AttemptGrasp(
          target, staged->frame.X_WC * paper->registration.X_CM,
          MakeGraspScene(staged->scene, staged->frame, paper_mask, options_.seen_point_stride),
          world.get(), options_);
      result->timing.paper_grasp_ms = MillisecondsSince(start);
    }
  }

  // The oracle: the same choice and execution on the true pose, in a fresh settled world.
  if (target_mask == nullptr) return;
  const Clock::time_point start = Clock::now();
  const auto oracle_world = fresh_world();
  result->oracle =
      AttemptGrasp(target, staged->settled.X_WO.front(), grasp_scene, oracle_world.get(), options_);
  result->timing.oracle_ms = MillisecondsSince(start);
}

namespace {

// The proposed registration among a detection's methods, or null.
const Detection* ProposedDetection(const std::vector<MethodOutcome>& outcomes,
                                   const std::vector<Detection>& methods) {
  for (size_t m = 0; m < outcomes.size(); ++m) {
    if (outcomes[m].method == RegistrationMethod::kProposed) return &methods[m];
  }
  return nullptr;
}

PointCloud RegionCloud(const RegionSamples& region) {
  PointCloud cloud;
  cloud.points = region.points_O;
  if (region.normals_O.size() == region.points_O.size()) cloud.normals = region.normals_O;
  return cloud;
}

// The centroid (world frame) of a segment's depth points; `found` false when it has none.
Eigen::Vector3d SegmentCentroid(const RgbdFrame& frame, const Eigen::Isometry3d& X_WC,
                                const std::vector<std::uint8_t>& mask, bool* found) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      const float z = frame.Depth(u, v);
      if (!mask[static_cast<size_t>(v) * frame.width() + u] || !IsValidDepth(z)) continue;
      sum += X_WC * frame.intrinsics.BackProject(u, v, z);
      ++count;
    }
  }
  *found = count > 0;
  return count > 0 ? Eigen::Vector3d(sum / count) : sum;
}

}  // namespace

ViewEvidence TrialRunner::AssessView(const ObjectModel& target, const sim::SceneDescription& scene,
                                     const sim::SceneFrame& frame, const TargetDetection& found,
                                     const TrialResult& view, const Detection* proposed,
                                     GraspScene* grasp_scene) const {
  ViewEvidence evidence;
  evidence.segmented = view.segmented;
  evidence.classified = view.classified;
  evidence.segment_pixels = view.segment_pixels;
  if (!view.segmented || proposed == nullptr) return evidence;
  *grasp_scene =
      MakeGraspScene(scene, frame, found.detections.segmentation.segments[view.segment].mask,
                     options_.seen_point_stride);
  const RegistrationResult& registration = proposed->registration;
  if (registration.status != RegistrationStatus::kOk) {
    evidence.registration_failure = ToString(RegistrationFailure(registration.status));
    return evidence;
  }
  evidence.fitness = registration.fitness;
  const GraspPlan plan = PlanGrasp(target, frame.X_WC * registration.X_CM, *grasp_scene,
                                   options_.gripper.geometry, options_.planner);
  const GraspCandidate* best = plan.best();
  evidence.feasible_grasp = best != nullptr;
  if (best == nullptr) return evidence;
  const int region = target.grasp_frames[best->frame].region;
  const PreparedModel& prepared = database_->Get(target);
  if (region < 0 || region >= static_cast<int>(prepared.regions.size())) {
    evidence.region_points_confirmed = options_.re_view.min_region_points;  // nothing to check
    return evidence;
  }
  const PointCloud samples = RegionCloud(prepared.regions[region]);
  evidence.region_points_confirmed =
      CountFreeSpace(frame.frame, samples, EveryPoint(static_cast<int>(samples.size())),
                     registration.X_CM, options_.re_view.confirm_distance_m)
          .supported;
  return evidence;
}

void TrialRunner::ReView(const ObjectModel& target, const TrialSeeds& seeds, StagedScene* staged,
                         const TargetDetection& first, TrialResult* result,
                         TrialArtifacts* artifacts) {
  const Clock::time_point start = Clock::now();
  // The shell, within the sensor's range: a target 0.1 m (about an object's radius) nearer or
  // farther than the look-at point still reads depth.
  ReViewOptions options = options_.re_view;
  const sim::DepthSensorSpec& sensor = staged->scene.camera.sensor;
  const double nearest = std::max(options.distance_min_m, sensor.min_range_m + 0.1);
  const double farthest = std::min(options.distance_max_m, sensor.max_range_m - 0.1);
  if (nearest <= farthest) {
    options.distance_min_m = nearest;
    options.distance_max_m = farthest;
  }
  ReViewOutcome& out = result->re_view;
  out.ran = true;
  const PreparedModel& prepared = database_->Get(target);
  const double table_top_z = staged->scene.table.top_z_m;

  // What each view saw; the first view's is the trial's own.
  struct View {
    const sim::SceneFrame* frame = nullptr;
    const TargetDetection* found = nullptr;
    const TrialResult* perceived = nullptr;
    const Detection* proposed = nullptr;
    GraspScene grasp_scene;
    ViewEvidence evidence;
  };
  struct OwnView {
    sim::SceneFrame frame;
    TargetDetection found;
    TrialResult perceived;
  };
  std::deque<OwnView> own;  // stable addresses for `views`
  std::vector<View> views(1);
  views[0].frame = &staged->frame;
  views[0].found = &first;
  views[0].perceived = result;
  views[0].proposed = ProposedDetection(result->methods, first.methods);
  const auto assess = [&](View* view, const sim::CameraPlacement& placement, double ms) {
    view->evidence = AssessView(target, staged->scene, *view->frame, *view->found, *view->perceived,
                                view->proposed, &view->grasp_scene);
    out.views.push_back({placement, view->evidence, ReViewReason(view->evidence, options), ms});
  };
  assess(&views[0], staged->scene.camera_placement, 0.0);

  // The first camera's look-at point: the camera knows where its optical axis points.
  const sim::CameraPlacement& placed = staged->scene.camera_placement;
  Eigen::Vector3d look_at =
      staged->frame.X_WC.translation() + placed.distance_m * staged->frame.X_WC.linear().col(2);
  std::vector<sim::CameraPlacement> used = {placed};
  // What the policy weighs of the model, the same for every view: every grasp region's samples
  // (with their normals when all have them) and the model's centre, the look-at point of a pose.
  std::vector<Eigen::Vector3d> region_points_O, region_normals_O;
  for (const RegionSamples& region : prepared.regions) {
    region_points_O.insert(region_points_O.end(), region.points_O.begin(), region.points_O.end());
    if (region.normals_O.size() == region.points_O.size()) {
      region_normals_O.insert(region_normals_O.end(), region.normals_O.begin(),
                              region.normals_O.end());
    }
  }
  if (region_normals_O.size() != region_points_O.size()) region_normals_O.clear();
  const Eigen::Vector3d centre_O = ComputeBoundingBox(target.mesh).Center();
  Random view_streams(seeds.views);
  while (!out.views.back().reason.empty() && static_cast<int>(views.size()) < options.max_views) {
    const Clock::time_point view_start = Clock::now();
    // The estimate of the best view so far (most of the rule met) that has one.
    int best = -1;
    for (size_t v = 0; v < views.size(); ++v) {
      if (!views[v].evidence.registration_failure.empty() || views[v].proposed == nullptr ||
          !views[v].evidence.segmented) {
        continue;
      }
      if (best < 0 || ReViewConditionsMet(views[v].evidence, options) >
                          ReViewConditionsMet(views[best].evidence, options)) {
        best = static_cast<int>(v);
      }
    }
    ViewChoice choice;
    choice.used = used;
    choice.reason = out.views.back().reason;
    choice.intrinsics = staged->scene.camera.intrinsics;
    choice.model_M = &prepared.features.cloud;
    Eigen::Isometry3d X_WO_estimate = Eigen::Isometry3d::Identity();
    if (best >= 0) {
      X_WO_estimate = views[best].frame->X_WC * views[best].proposed->registration.X_CM;
      look_at = X_WO_estimate * centre_O;
    } else {
      const View& last = views.back();
      bool found = false;
      if (last.perceived->segmented) {
        const Eigen::Vector3d centroid = SegmentCentroid(
            last.frame->frame, last.frame->X_WC,
            last.found->detections.segmentation.segments[last.perceived->segment].mask, &found);
        if (found) look_at = centroid;
      }
    }
    std::vector<SeenView> seen;
    for (const View& view : views) {
      seen.push_back({&view.frame->frame, view.frame->X_WC});
      std::vector<Eigen::Vector3d> points;
      for (size_t p = 0; p < view.grasp_scene.seen_points_W.size(); p += 2) {
        points.push_back(view.grasp_scene.seen_points_W[p]);
      }
      AddSeenObstacles(points, view.frame->X_WC.translation(), options, &choice);
    }
    const std::vector<PoseHypothesis> hypotheses =
        PoseHypotheses(target, prepared.features.cloud, best >= 0 ? &X_WO_estimate : nullptr,
                       look_at, table_top_z);
    choice.hypotheses =
        best >= 0 ? OpenHypotheses(hypotheses, seen, prepared.features.cloud) : hypotheses;
    choice.region_points_O = region_points_O;
    choice.region_normals_O = region_normals_O;
    choice.look_at_W = look_at;
    const Clock::time_point choose_start = Clock::now();
    const sim::CameraPlacement placement = NextView(choice, options);
    const double choose_ms = MillisecondsSince(choose_start);
    used.push_back(placement);

    // Render the scene from there (its own sensor noise) and perceive it (the proposed alone).
    const TrialSeeds view_seeds = TrialSeeds::From(view_streams.Fork());
    sim::SceneDescription scene = staged->scene;
    scene.seed = view_seeds.scene;
    scene.camera_placement = placement;
    sim::SettledScene settled = staged->settled;
    settled.X_WC = sim::CameraPoseLookingAt(placement, look_at);
    OwnView& view = own.emplace_back();
    view.frame = renderer_->Render(scene, settled, library_);
    view.perceived.object = target.name;
    view.perceived.class_id = target.class_id;
    view.found = DetectTarget(target, view_seeds, view.frame, {RegistrationMethod::kProposed},
                              &view.perceived);
    View& seen_view = views.emplace_back();
    seen_view.frame = &view.frame;
    seen_view.found = &view.found;
    seen_view.perceived = &view.perceived;
    seen_view.proposed = view.perceived.segmented
                             ? ProposedDetection(view.found.outcomes, view.found.methods)
                             : nullptr;
    assess(&seen_view, placement, MillisecondsSince(view_start));
    out.views.back().choose_ms = choose_ms;
  }

  // The view grasped from: the first good one, else the one meeting most of the rule.
  out.final_view = static_cast<int>(views.size()) - 1;
  if (!out.views.back().reason.empty()) {
    out.final_view = 0;
    for (size_t v = 1; v < views.size(); ++v) {
      const int met = ReViewConditionsMet(views[v].evidence, options);
      const int best_met = ReViewConditionsMet(views[out.final_view].evidence, options);
      if (met > best_met ||
          (met == best_met && views[v].evidence.fitness > views[out.final_view].evidence.fitness)) {
        out.final_view = static_cast<int>(v);
      }
    }
  }
  if (out.final_view == 0) {
    out.proposed = result->proposed;
    out.oracle = result->oracle;
  } else {
    const View& chosen = views[out.final_view];
    const auto fresh_world = [&]() { return FreshWorld(*staged); };
    if (!chosen.evidence.segmented) {
      out.proposed.failure = GraspFailure::kNotSegmented;
    } else if (!chosen.evidence.classified) {
      out.proposed.failure = GraspFailure::kMisclassified;
    } else if (chosen.proposed->registration.status != RegistrationStatus::kOk) {
      out.proposed.failure = RegistrationFailure(chosen.proposed->registration.status);
    } else {
      const auto world = fresh_world();
      out.proposed = AttemptGrasp(target, chosen.frame->X_WC * chosen.proposed->registration.X_CM,
                                  chosen.grasp_scene, world.get(), options_);
    }
    if (chosen.evidence.segmented) {
      const auto world = fresh_world();
      out.oracle = AttemptGrasp(target, staged->settled.X_WO.front(), chosen.grasp_scene,
                                world.get(), options_);
    } else {
      out.oracle.failure = GraspFailure::kNotSegmented;
    }
  }
  if (artifacts != nullptr) {
    for (OwnView& view : own) {
      FrameDetections detections = std::move(view.found.detections);
      if (const Detection* proposed = ProposedDetection(view.found.outcomes, view.found.methods)) {
        if (proposed->registration.status == RegistrationStatus::kOk) {
          Detection shown = *proposed;
          shown.score = view.perceived.class_score;
          detections.detections.push_back(std::move(shown));
        }
      }
      artifacts->views.push_back(std::move(view.frame));
      artifacts->view_detections.push_back(std::move(detections));
    }
  }
  out.extra_ms = MillisecondsSince(start);
}

TrialResult TrialRunner::Run(const std::string& object, std::uint64_t seed,
                             TrialArtifacts* artifacts) {
  const Clock::time_point trial_start = Clock::now();
  const ObjectModel& target = library_.Get(object, "--object");
  TrialResult result;
  result.object = target.name;
  result.class_id = target.class_id;
  result.seed = seed;

  const TrialSeeds seeds = TrialSeeds::From(seed);
  StagedScene staged = StageScene(target, seeds, &result);
  const PreparedModel& prepared = database_->Get(target);
  Clock::time_point score_start = Clock::now();
  const std::vector<TruthRegion> truth =
      TruthRegions(prepared, staged.frame, options_.min_truth_pixels);
  result.regions = static_cast<int>(truth.size());
  for (const TruthRegion& r : truth) result.visible_regions += !r.hidden;
  result.timing.score_ms = MillisecondsSince(score_start);

  TargetDetection found = DetectTarget(target, seeds, staged.frame, options_.methods, &result);
  score_start = Clock::now();
  for (size_t m = 0; m < found.outcomes.size(); ++m) {
    MethodOutcome& outcome = found.outcomes[m];
    ScoreMethod(found.methods[m], outcome.register_ms, prepared, staged.frame, truth, &outcome);
    if (outcome.method != RegistrationMethod::kProposed) {
      result.timing.other_methods_ms += outcome.register_ms;
    }
    result.methods.push_back(std::move(outcome));
  }
  result.timing.score_ms += MillisecondsSince(score_start);
  if (const MethodOutcome* proposed = FindMethod(result.methods, RegistrationMethod::kProposed)) {
    result.timing.register_ms = found.cloud_ms + proposed->register_ms;
  }
  const std::vector<std::uint8_t>* target_mask =
      result.segmented ? &found.detections.segmentation.segments[result.segment].mask : nullptr;
  GraspTarget(target, &staged, target_mask, found.paper_mask, &result);
  if (options_.re_view.max_views > 1 &&
      std::count(options_.methods.begin(), options_.methods.end(), RegistrationMethod::kProposed)) {
    ReView(target, seeds, &staged, found, &result, artifacts);
  }
  if (artifacts != nullptr) {
    for (size_t m = 0; m < found.methods.size(); ++m) {
      Detection& detection = found.methods[m];
      if (result.methods[m].method == RegistrationMethod::kProposed &&
          detection.registration.status == RegistrationStatus::kOk) {
        detection.score = result.class_score;
        found.detections.detections.push_back(std::move(detection));
      }
    }
  }

  result.timing.trial_ms = MillisecondsSince(trial_start);
  if (artifacts != nullptr) {
    artifacts->scene = std::move(staged.scene);
    artifacts->settled = std::move(staged.settled);
    artifacts->frame = std::move(staged.frame);
    artifacts->detections = std::move(found.detections);
  }
  return result;
}

}  // namespace meshgrasp::grasp
