#include "grasp/grasp_trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>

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
  return randomization;
}

// The target's segment: the main segment holding most of its visible pixels (instance 1, with
// depth), and whether the target makes up at least `min_target_fraction` of it.
void FindTargetSegment(const SegmentationResult& segmentation, const sim::SceneFrame& frame,
                       double min_target_fraction, TrialResult* result) {
  int best_count = 0;
  for (size_t s = 0; s < segmentation.segments.size(); ++s) {
    const Segment& segment = segmentation.segments[s];
    int count = 0;
    for (size_t i = 0; i < segment.mask.size(); ++i) {
      count += segment.mask[i] && frame.instance[i] == 1 && frame.frame.depth_m[i] > 0.0f;
    }
    if (count > best_count) {
      best_count = count;
      result->segment = static_cast<int>(s);
    }
  }
  if (result->segment < 0) return;
  const Segment& segment = segmentation.segments[result->segment];
  result->segment_pixels = segment.pixel_count;
  result->segment_purity =
      segment.pixel_count > 0 ? static_cast<double>(best_count) / segment.pixel_count : 0.0;
  result->segmented = result->segment_purity >= min_target_fraction;
}

double MeanJaccard(const std::vector<RegionScore>& regions) {
  if (regions.empty()) return 0.0;
  double sum = 0.0;
  for (const RegionScore& r : regions) sum += r.jaccard;
  return sum / static_cast<double>(regions.size());
}

// Each transferred region against the rendered truth of the target's (instance 1) region.
std::vector<RegionScore> ScoreRegions(const std::vector<TransferredRegion>& transferred,
                                      const PreparedModel& prepared, const sim::SceneFrame& frame,
                                      int min_truth_pixels) {
  const Eigen::Isometry3d& X_CO_true = frame.X_CO.front();
  const CameraIntrinsics& intrinsics = frame.frame.intrinsics;
  std::vector<RegionScore> scores;
  for (size_t r = 0; r < transferred.size(); ++r) {
    RegionScore score;
    score.region = transferred[r].region;
    score.predicted = transferred[r].rect;
    score.predicted_hidden = transferred[r].hidden;
    score.truth = GroundTruthRegionRect(frame.region, frame.instance, 1, static_cast<int>(r),
                                        prepared.regions[r], X_CO_true, intrinsics,
                                        min_truth_pixels, &score.truth_hidden);
    // The hidden-region rule. The truth is judged on its own: its visible pixels, or, when the
    // region is hidden, its samples projected under the true pose (and then the prediction's
    // projected samples too, since a hidden region has no scene points). An estimate that finds
    // no scene support for a region the camera does see is judged by its projection
    // (TransferGraspRegions' rect) against the visible truth: it cannot turn the truth into a
    // projection as well, which would reward a pose that misses the object.
    if (score.truth_hidden) {
      score.predicted = ProjectedBoundingRect(transferred[r].points_C, intrinsics);
    }
    score.jaccard = Jaccard(score.predicted, score.truth);
    scores.push_back(score);
  }
  return scores;
}

// One method's registration of the target scored against the truth: pose error and ADD-S, and
// Jaccard per grasp region.
MethodOutcome ScoreMethod(RegistrationMethod method, const Detection& detection, double register_ms,
                          const ObjectModel& target, const PreparedModel& prepared,
                          const sim::SceneFrame& frame, int min_truth_pixels) {
  MethodOutcome outcome;
  outcome.method = method;
  outcome.registration = detection.registration;
  outcome.register_ms = register_ms;
  if (outcome.registration.status != RegistrationStatus::kOk) return outcome;
  outcome.error = ComputePoseError(target, prepared.error_points_O, outcome.registration.X_CM,
                                   frame.X_CO.front());
  outcome.pose_success = outcome.error.add_s_pass;
  outcome.regions = ScoreRegions(detection.regions, prepared, frame, min_truth_pixels);
  outcome.jaccard = MeanJaccard(outcome.regions);
  return outcome;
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
  const GraspPlan plan = PlanGrasp(target, X_WO, scene, options.gripper.geometry,
                                   options.gripper.palm_depth_m, options.planner);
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
// artifacts, the proposed detection), and the true class's model registered by every method.
struct TrialRunner::TargetDetection {
  FrameDetections detections;
  std::vector<Detection> methods;  ///< kTrialMethods' order
  std::vector<double> register_ms;
  double cloud_ms = 0.0;
};

TrialSeeds TrialSeeds::From(std::uint64_t seed) {
  Random streams(seed);
  TrialSeeds seeds;
  seeds.scene = streams.Fork();
  seeds.composition = streams.Fork();
  seeds.segmentation = streams.Fork();
  seeds.registration = streams.Fork();
  return seeds;
}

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
  physics.Validate();
  detector.Validate();
  gripper.Validate();
  planner.Validate();
  motion.Validate();
}

TrialRunner::TrialRunner(const ObjectLibrary& library, const SegmentClassifier* classifier,
                         const TrialOptions& options)
    : library_(library), classifier_(classifier), options_(options) {
  options_.Validate();
  camera_ = sim::LoadCameraPreset(options_.camera);
  renderer_ = std::make_unique<sim::SceneRenderer>();
  collision_geometry_ = std::make_unique<sim::CollisionGeometryCache>();
  database_ = std::make_unique<ModelDatabase>(options_.detector);
}

TrialRunner::~TrialRunner() = default;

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
                                                     collision_geometry_.get());
  staged.settled = sim::SettleSceneInto(staged.scene, library_, staged.world.get());
  staged.frame = renderer_->Render(staged.scene, staged.settled, library_);
  result->timing.render_ms = MillisecondsSince(start);
  const Eigen::Isometry3d& X_WO_true = staged.settled.X_WO.front();
  result->lying = std::abs((X_WO_true.linear() * Eigen::Vector3d::UnitZ()).z()) < 0.7;
  const sim::SceneFrame& frame = staged.frame;
  for (size_t i = 0; i < frame.instance.size(); ++i) {
    result->visible_pixels += frame.instance[i] == 1 && frame.frame.depth_m[i] > 0.0f;
  }
  return staged;
}

TrialRunner::TargetDetection TrialRunner::DetectTarget(const ObjectModel& target,
                                                       const TrialSeeds& seeds,
                                                       const sim::SceneFrame& frame,
                                                       TrialResult* result) {
  const RgbdFrame& rgbd = frame.frame;
  TargetDetection found;
  Clock::time_point start = Clock::now();
  SegmentationOptions segmenting = options_.detector.segmentation;
  segmenting.seed = seeds.segmentation;
  found.detections.segmentation = SegmentDepth(rgbd, segmenting);
  result->timing.segment_ms = MillisecondsSince(start);
  const SegmentationResult& segmentation = found.detections.segmentation;
  FindTargetSegment(segmentation, frame, options_.min_target_fraction, result);
  if (!result->segmented) return found;
  const Segment& segment = segmentation.segments[result->segment];

  // The target's segment cloud, for verification by model fit and for registration.
  DetectorOptions detector = options_.detector;
  detector.ransac.seed = seeds.registration;
  start = Clock::now();
  const SegmentCloud cloud = MakeSegmentCloud(rgbd, segment, detector);
  found.cloud_ms = MillisecondsSince(start);

  start = Clock::now();
  ClassifyTarget(target, rgbd, segmentation, cloud, detector, result);
  result->timing.classify_ms = MillisecondsSince(start);

  // The true class's model by every method on the same segment cloud, so that the methods'
  // scores compare registration alone.
  const PreparedModel& prepared = database_->Get(target);
  for (const RegistrationMethod method : kTrialMethods) {
    DetectionTiming timing;
    found.methods.push_back(DetectInSegment(
        rgbd, segmentation, result->segment, cloud, prepared, method, detector, &timing,
        method == RegistrationMethod::kProposed ? &result->merged_segments : nullptr));
    found.register_ms.push_back(timing.register_ms);
  }
  return found;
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

void TrialRunner::GraspTarget(const ObjectModel& target, StagedScene* staged,
                              const Segment& segment, TrialResult* result) {
  GraspScene grasp_scene;
  grasp_scene.table_top_z_m = staged->scene.table.top_z_m;
  grasp_scene.camera_position_W = staged->frame.X_WC.translation();
  grasp_scene.seen_points_W =
      SeenPoints(staged->frame.frame, staged->frame.X_WC, staged->scene.table.top_z_m,
                 options_.seen_point_stride, segment.mask);

  // The proposed grasp: the decided class and Algorithm 2's pose, in the settled world.
  const MethodOutcome& proposed = result->methods.front();
  if (!result->classified) {
    result->proposed.failure = GraspFailure::kMisclassified;
  } else if (proposed.registration.status != RegistrationStatus::kOk) {
    result->proposed.failure = RegistrationFailure(proposed.registration.status);
  } else {
    result->proposed = AttemptGrasp(target, staged->frame.X_WC * proposed.registration.X_CM,
                                    grasp_scene, staged->world.get(), options_);
  }
  result->timing.grasp_ms = result->proposed.wall_ms;

  // The oracle: the same choice and execution on the true pose, in a fresh settled world.
  sim::PhysicsWorld oracle_world(staged->scene.table, options_.physics, collision_geometry_.get());
  sim::SettleSceneInto(staged->scene, library_, &oracle_world);
  result->oracle =
      AttemptGrasp(target, staged->settled.X_WO.front(), grasp_scene, &oracle_world, options_);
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
  TargetDetection found = DetectTarget(target, seeds, staged.frame, &result);
  if (result.segmented) {
    const PreparedModel& prepared = database_->Get(target);
    for (size_t m = 0; m < found.methods.size(); ++m) {
      result.methods.push_back(ScoreMethod(kTrialMethods[m], found.methods[m], found.register_ms[m],
                                           target, prepared, staged.frame,
                                           options_.min_truth_pixels));
    }
    result.timing.register_ms = found.cloud_ms + result.methods.front().register_ms;
    Detection& proposed = found.methods.front();
    if (artifacts != nullptr && proposed.registration.status == RegistrationStatus::kOk) {
      proposed.score = result.class_score;
      found.detections.detections.push_back(std::move(proposed));
    }
    GraspTarget(target, &staged, found.detections.segmentation.segments[result.segment], &result);
  } else {
    result.proposed.failure = result.oracle.failure = GraspFailure::kNotSegmented;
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
