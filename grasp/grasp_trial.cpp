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

// Trial seeds feed independent streams: the scene, the choice of other objects, RANSAC.
constexpr std::uint64_t kCompositionStream = 0x9e3779b97f4a7c15ULL;

double MeanJaccard(const std::vector<RegionScore>& regions) {
  if (regions.empty()) return 0.0;
  double sum = 0.0;
  for (const RegionScore& r : regions) sum += r.jaccard;
  return sum / static_cast<double>(regions.size());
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

}  // namespace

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
  database_ = std::make_unique<ModelDatabase>(options_.detector);
}

TrialRunner::~TrialRunner() = default;

ModelDatabase& TrialRunner::database() { return *database_; }

std::string TrialRunner::RendererDescription() const { return renderer_->Description(); }

TrialResult TrialRunner::Run(const std::string& object, std::uint64_t seed,
                             TrialArtifacts* artifacts) {
  const Clock::time_point trial_start = Clock::now();
  const ObjectModel& target = library_.Get(object, "--object");
  TrialResult result;
  result.object = target.name;
  result.class_id = target.class_id;
  result.seed = seed;

  // The scene: the target, 0..max other library objects (other classes), distractors.
  Random composition(seed ^ kCompositionStream);
  sim::SceneRandomization randomization;
  randomization.objects = {target.name};
  std::vector<std::string> others;
  for (const ObjectModel& model : library_.objects()) {
    if (model.name != target.name) others.push_back(model.name);
  }
  const int other_count =
      std::min<int>(composition.Index(options_.max_other_objects + 1), others.size());
  for (int k = 0; k < other_count; ++k) {
    const int pick = composition.Index(static_cast<int>(others.size()));
    randomization.objects.push_back(others[pick]);
    others.erase(others.begin() + pick);
  }
  randomization.distractors = composition.Index(options_.max_distractors + 1);
  const sim::SceneDescription scene = sim::RandomScene(library_, randomization, camera_, seed);
  result.other_objects = other_count;
  result.distractors = randomization.distractors;
  result.camera_distance_m = scene.camera_placement.distance_m;
  result.camera_elevation_rad = scene.camera_placement.elevation_rad;

  // Settle and render. The world of the proposed grasp is this one, kept settled.
  Clock::time_point start = Clock::now();
  sim::PhysicsWorld world(scene.table, options_.physics);
  const sim::SettledScene settled = sim::SettleSceneInto(scene, library_, &world);
  sim::SceneFrame frame = renderer_->Render(scene, settled, library_);
  result.timing.render_ms = MillisecondsSince(start);
  const Eigen::Isometry3d X_WO_true = settled.X_WO.front();
  const Eigen::Isometry3d& X_CO_true = frame.X_CO.front();
  result.lying = std::abs((X_WO_true.linear() * Eigen::Vector3d::UnitZ()).z()) < 0.7;
  const RgbdFrame& rgbd = frame.frame;
  for (size_t i = 0; i < frame.instance.size(); ++i) {
    result.visible_pixels += frame.instance[i] == 1 && rgbd.depth_m[i] > 0.0f;
  }

  // Segment; the target's segment holds most of its visible pixels.
  start = Clock::now();
  FrameDetections detections;
  detections.segmentation = SegmentDepth(rgbd, options_.detector.segmentation);
  result.timing.segment_ms = MillisecondsSince(start);
  int best_count = 0;
  for (size_t s = 0; s < detections.segmentation.segments.size(); ++s) {
    const Segment& segment = detections.segmentation.segments[s];
    int count = 0;
    for (size_t i = 0; i < segment.mask.size(); ++i) {
      count += segment.mask[i] && frame.instance[i] == 1 && rgbd.depth_m[i] > 0.0f;
    }
    if (count > best_count) {
      best_count = count;
      result.segment = static_cast<int>(s);
    }
  }
  if (result.segment >= 0) {
    const Segment& segment = detections.segmentation.segments[result.segment];
    result.segment_pixels = segment.pixel_count;
    result.segment_purity =
        segment.pixel_count > 0 ? static_cast<double>(best_count) / segment.pixel_count : 0.0;
    result.segmented = result.segment_purity >= options_.min_target_fraction;
  }
  const auto finish = [&](TrialResult* r) {
    r->timing.trial_ms = MillisecondsSince(trial_start);
    if (artifacts != nullptr) {
      artifacts->scene = scene;
      artifacts->settled = settled;
      artifacts->frame = std::move(frame);
      artifacts->detections = std::move(detections);
    }
  };
  if (!result.segmented) {
    result.proposed.failure = result.oracle.failure = GraspFailure::kNotSegmented;
    finish(&result);
    return result;
  }
  const Segment& segment = detections.segmentation.segments[result.segment];

  // The target's segment cloud, for verification by model fit and for registration.
  DetectorOptions detector = WithUprightPrior(options_.detector, target, detections.segmentation);
  detector.ransac.seed = seed;
  start = Clock::now();
  const SegmentCloud cloud = MakeSegmentCloud(rgbd, segment, detector);
  const double cloud_ms = MillisecondsSince(start);

  // Classify the target's segment: the classifier, then model fit where it hesitates.
  start = Clock::now();
  if (classifier_ != nullptr) {
    result.class_ranking = classifier_->Rank(rgbd, segment);
    MESHGRASP_DEMAND(!result.class_ranking.empty());
    result.svm_classified = result.class_ranking.front().class_id == target.class_id;
    DetectorOptions verify = options_.detector;
    verify.ransac.seed = seed;
    const ClassDecision decision = DecideClass(result.class_ranking, rgbd, detections.segmentation,
                                               cloud, library_, database_.get(), verify);
    result.predicted_class = decision.class_id;
    result.class_fits = decision.fits;
    result.class_score = decision.score;
  } else {
    result.predicted_class = target.class_id;
    result.svm_classified = true;
  }
  result.timing.classify_ms = MillisecondsSince(start);
  result.classified = result.predicted_class == target.class_id;
  const ObjectModel* predicted = nullptr;
  for (const ObjectModel& model : library_.objects()) {
    if (model.class_id == result.predicted_class) predicted = &model;
  }
  result.predicted_name = predicted != nullptr ? predicted->name : "background";

  // Register the true class's model with every method on the same segment cloud.
  const PreparedModel& prepared = database_->Get(target);
  DetectorOptions seeded = options_.detector;
  seeded.ransac.seed = seed;
  for (const RegistrationMethod method : kTrialMethods) {
    MethodOutcome outcome;
    outcome.method = method;
    DetectionTiming timing;
    Detection detection = DetectInSegment(
        rgbd, detections.segmentation, result.segment, cloud, prepared, method, seeded, &timing,
        method == RegistrationMethod::kProposed ? &result.merged_segments : nullptr);
    outcome.registration = detection.registration;
    outcome.register_ms = timing.register_ms;
    if (outcome.registration.status == RegistrationStatus::kOk) {
      const Eigen::Isometry3d& X_CO = outcome.registration.X_CM;
      outcome.error = ComputePoseError(target, prepared.error_points_O, X_CO, X_CO_true);
      outcome.pose_success = outcome.error.add_s_pass;
      const std::vector<TransferredRegion>& transferred = detection.regions;
      for (size_t r = 0; r < transferred.size(); ++r) {
        RegionScore score;
        score.region = transferred[r].region;
        score.predicted = transferred[r].rect;
        score.predicted_hidden = transferred[r].hidden;
        score.truth = GroundTruthRegionRect(frame.region, frame.instance, 1, static_cast<int>(r),
                                            prepared.regions[r], X_CO_true, rgbd.intrinsics,
                                            options_.min_truth_pixels, &score.truth_hidden);
        // The hidden-region rule. The truth is judged on its own: its visible pixels, or, when
        // the region is hidden, its samples projected under the true pose (and then the
        // prediction's projected samples too, since a hidden region has no scene points). An
        // estimate that finds no scene support for a region the camera does see is judged by
        // its projection (TransferGraspRegions' rect) against the visible truth: it cannot turn
        // the truth into a projection as well, which would reward a pose that misses the object.
        if (score.truth_hidden) {
          score.predicted = ProjectedBoundingRect(transferred[r].points_C, rgbd.intrinsics);
        }
        score.jaccard = Jaccard(score.predicted, score.truth);
        outcome.regions.push_back(score);
      }
      outcome.jaccard = MeanJaccard(outcome.regions);
      if (method == RegistrationMethod::kProposed && artifacts != nullptr) {
        detection.score = result.class_score;
        detections.detections.push_back(std::move(detection));
      }
    }
    result.methods.push_back(std::move(outcome));
  }
  const MethodOutcome& proposed = result.methods.front();
  result.timing.register_ms = cloud_ms + proposed.register_ms;

  GraspScene grasp_scene;
  grasp_scene.table_top_z_m = scene.table.top_z_m;
  grasp_scene.camera_position_W = frame.X_WC.translation();
  grasp_scene.seen_points_W =
      SeenPoints(rgbd, frame.X_WC, scene.table.top_z_m, options_.seen_point_stride, segment.mask);

  const auto attempt = [&](const Eigen::Isometry3d& X_WO, sim::PhysicsWorld* in_world,
                           GraspOutcome* outcome) {
    const Clock::time_point grasp_start = Clock::now();
    const GraspPlan plan = PlanGrasp(target, X_WO, grasp_scene, options_.gripper.geometry,
                                     options_.gripper.palm_depth_m, options_.planner);
    for (const GraspCandidate& c : plan.candidates) outcome->feasible_frames += c.rejected.empty();
    if (plan.best() == nullptr) {
      outcome->failure = GraspFailure::kNoFeasibleGrasp;
      if (!plan.candidates.empty()) outcome->first_rejection = plan.candidates.front().rejected;
    } else {
      outcome->attempted = true;
      outcome->frame = plan.best()->name;
      outcome->attempt =
          ExecuteGrasp(in_world, 0, *plan.best(), options_.planner.pregrasp_distance_m,
                       options_.gripper, options_.motion);
      outcome->success = outcome->attempt.success;
      outcome->failure = outcome->attempt.failure;
    }
    outcome->wall_ms = MillisecondsSince(grasp_start);
  };

  // The proposed grasp: the classifier's class and Algorithm 2's pose.
  if (!result.classified) {
    result.proposed.failure = GraspFailure::kMisclassified;
  } else if (proposed.registration.status != RegistrationStatus::kOk) {
    result.proposed.failure = RegistrationFailure(proposed.registration.status);
  } else {
    attempt(frame.X_WC * proposed.registration.X_CM, &world, &result.proposed);
  }
  result.timing.grasp_ms = result.proposed.wall_ms;

  // The oracle: the same choice and execution on the true pose, in a fresh settled world.
  sim::PhysicsWorld oracle_world(scene.table, options_.physics);
  sim::SettleSceneInto(scene, library_, &oracle_world);
  attempt(X_WO_true, &oracle_world, &result.oracle);

  finish(&result);
  return result;
}

}  // namespace meshgrasp::grasp
