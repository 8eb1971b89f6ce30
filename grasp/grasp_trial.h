#pragma once
// One grasp trial, the testbed's unit of work: a randomised scene is settled and rendered, the
// perception pipeline finds the target (Algorithm 1 segments, the classifier names the target's
// segment, Algorithm 2 + ICP registers its model, and the ICP baselines register it on the same
// segment for Table 1; the paper's pipeline as written runs beside them from the same frame), a
// grasp is chosen on each pipeline's estimated pose and executed by the simulated gripper; then
// the same grasp choice and execution on the true pose (the oracle), so that perception failures
// and gripper or annotation failures can be told apart.
//
// Scoring (README, "How Table 1 is scored"): Jaccard (Eq. 4) per grasp region between the
// predicted rectangle (Eq. 3 + Fig. 4d) and the rendered ground truth, averaged over the regions
// the truth shows (a hidden one is left out and counted), and 0 for a sample whose decided class
// is wrong (the paper's rule; pose_jaccard keeps the pose's own figure). Every method registers
// the true class's model, so that pose_jaccard and the pose errors compare registration alone;
// the grasp uses the decided class, and a misclassified target is a failed grasp.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grasp/grasp_execution.h"
#include "grasp/grasp_failure.h"
#include "grasp/grasp_planner.h"
#include "grasp/parallel_jaw_gripper.h"
#include "grasp/re_view.h"
#include "perception/evaluation/detection_scoring.h"
#include "perception/pipeline/detection_pipeline.h"
#include "perception/transfer/pose_error.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::grasp {

struct TrialOptions {
  std::string camera = "realsense-f200";  ///< a preset name or a JSON file (camera_presets.h)
  int max_other_objects = 2;              ///< other library objects in the scene: 0..max
  int max_distractors = 2;                ///< distractor primitives: 0..max
  /// How the scenes look (domain randomisation); the trial's classifier should be trained on
  /// scenes that look alike (BenchClassifierOptions::appearance).
  sim::AppearanceRandomization appearance;
  /// Objects rest in their stable poses, as often as they land in each
  /// (sim::SceneRandomization::stable_poses).
  bool stable_poses = false;
  sim::PhysicsOptions physics;
  /// Its segmentation and RANSAC seeds are each trial's own (TrialSeeds); DetectorOptions::seed
  /// draws the models' samples once for all trials.
  DetectorOptions detector;
  GripperOptions gripper;
  GraspPlannerOptions planner;
  GraspMotion motion;
  /// The target's segment: the main segment holding most of its visible pixels, of which the
  /// target must make up at least this fraction.
  double min_target_fraction = 0.5;
  int seen_point_stride = 2;  ///< every n-th pixel in each direction feeds the planner's check
  /// A grasp region with fewer visible pixels in the rendered truth is hidden: left out of the
  /// Jaccard mean (the project's rule: the paper's truth is marked by hand on what it sees).
  int min_truth_pixels = 20;
  /// The columns a trial scores, each at most once; kProposed and kPaper also grasp.
  std::vector<RegistrationMethod> methods;
  /// Looking again when the first view is not good enough for the proposed pipeline's grasp
  /// (TrialResult::re_view; max_views 1: never). Table 1 and the first-view grasps are the first
  /// view's whatever this says.
  ReViewOptions re_view;

  TrialOptions();
  void Validate() const;
};

/// Every method a trial scores by default, Table 1's order.
inline constexpr RegistrationMethod kTrialMethods[] = {
    RegistrationMethod::kProposed, RegistrationMethod::kPaper, RegistrationMethod::kIcpClassic,
    RegistrationMethod::kIcpWithNormals, RegistrationMethod::kIcpNonLinear};

/// A comma-separated list of method names ("proposed,icp-classic"; "all" = kTrialMethods), in
/// Table 1's order whatever the list's. Throws InputError naming `field` for an unknown or
/// repeated name, or an empty list.
std::vector<RegistrationMethod> ParseTrialMethods(const std::string& list,
                                                  const std::string& field);

/// A grasp region's score (perception/evaluation/detection_scoring.h); the truth is hidden below
/// TrialOptions::min_truth_pixels.
using RegionScore = meshgrasp::RegionScore;

struct MethodOutcome {
  RegistrationMethod method = RegistrationMethod::kProposed;
  /// The pipeline found the target's segment: the trial's own segmentation for every method
  /// but kPaper, whose Algorithm 1 as written runs apart (TrialResult::segmented for the rest).
  bool segmented = false;
  double segment_purity = 0.0;  ///< kPaper: its segment's share of target pixels
  /// The class this column is scored with: the trial's decided class (TrialResult::
  /// predicted_class), or for kPaper its grey-HOG SVM's; `classified` when it is the target's.
  int predicted_class = -1;
  bool classified = false;
  RegistrationResult registration;
  PoseError error;                   ///< against the true pose; meaningful when status is ok
  bool pose_success = false;         ///< status ok and ADD-S under 0.1 x diameter
  bool strict_pose_success = false;  ///< status ok, 5 degrees and 1 cm (PoseError::strict_pass)
  std::vector<RegionScore> regions;
  /// Mean Jaccard over the regions the truth shows (0 for a failed registration, and when no
  /// region is shown: TrialResult::visible_regions is then 0 and the sample is counted apart).
  double pose_jaccard = 0.0;
  double jaccard = 0.0;  ///< the scored figure: pose_jaccard when `classified`, else 0
  double register_ms = 0.0;
};

struct GraspOutcome {
  bool attempted = false;  ///< a grasp was executed
  bool success = false;
  /// kNone on success; else kNotSegmented, kMisclassified, the registration's failure
  /// (RegistrationFailure), kNoFeasibleGrasp, or the execution's (GraspAttempt::failure).
  GraspFailure failure = GraspFailure::kNone;
  std::string frame;  ///< the chosen grasp frame
  int feasible_frames = 0;
  std::string first_rejection;  ///< why the best-scored frame was discarded, when none is feasible
  GraspAttempt attempt;
  double wall_ms = 0.0;  ///< planning and simulation
  double plan_ms = 0.0;  ///< planning alone
};

/// One view of a trial's re-view; the first is the trial's own.
struct ViewRecord {
  sim::CameraPlacement placement;
  ViewEvidence evidence;
  std::string reason;      ///< ReViewReason: why it was not good enough; "" when it was
  double ms = 0.0;         ///< choosing, rendering and perceiving it (0 for the first view)
  double choose_ms = 0.0;  ///< of `ms`, the policy's choice of the placement
};

/// The proposed pipeline's grasp with re-view: views are taken until one is good enough
/// (ReViewReason) or ReViewOptions::max_views are used; the grasp is planned on the estimate of
/// the first good view, else of the view meeting most of the rule's conditions (the best view's
/// estimate is kept; the views' clouds are not fused). Where that is the first view the grasps
/// are the first view's (TrialResult::proposed and oracle); else both run again, each in a fresh
/// settled world, with the chosen view's depth points for the planner.
struct ReViewOutcome {
  bool ran = false;  ///< ReViewOptions::max_views > 1 and the proposed method ran
  std::vector<ViewRecord> views;
  int final_view = 0;  ///< index into views: the view grasped from
  GraspOutcome proposed, oracle;
  double extra_ms = 0.0;  ///< every view after the first, and the grasps again where they ran
};

struct TrialTiming {
  double render_ms = 0.0;  ///< settle and render
  double segment_ms = 0.0;
  double classify_ms = 0.0;
  double register_ms = 0.0;  ///< the proposed method: segment cloud, FPFH, Algorithm 2, ICP
  double grasp_ms = 0.0;     ///< the proposed grasp: planning and simulation
  double trial_ms = 0.0;     ///< everything, baselines and oracle included
  // The breakdown (a trial's profile). render_ms = world_ms + settle_ms + draw_ms + sensor_ms.
  double world_ms = 0.0;          ///< the physics world built (table, objects' bodies)
  double settle_ms = 0.0;         ///< the objects dropped and settled
  double draw_ms = 0.0;           ///< the GL render: colour, depth, masks
  double sensor_ms = 0.0;         ///< the colour camera's effects and the depth sensor model
  double other_methods_ms = 0.0;  ///< every registration method but the proposed one
  double score_ms = 0.0;          ///< the truth's regions, Jaccard and pose errors
  double grasp_plan_ms = 0.0;     ///< the proposed grasp's planning (in grasp_ms)
  double grasp_approach_ms = 0.0, grasp_close_ms = 0.0, grasp_lift_ms = 0.0;  ///< its phases
  double paper_grasp_ms = 0.0;  ///< the paper's grasp: a fresh world, its settle and the grasp
  double oracle_ms = 0.0;       ///< the oracle's grasp: a fresh world, its settle and the grasp
};

struct TrialResult {
  std::string object;
  int class_id = 0;
  std::uint64_t seed = 0;
  // The scene.
  int other_objects = 0;
  int distractors = 0;
  bool lying = false;  ///< the target rests on its side
  double camera_distance_m = 0.0;
  double camera_elevation_rad = 0.0;
  int visible_pixels = 0;  ///< of the target, with depth
  int regions = 0;         ///< the target's grasp regions
  int visible_regions =
      0;  ///< of them, those the rendered truth shows (TrialOptions::min_truth_pixels)
  // Perception.
  bool segmented = false;
  int segment = -1;
  int segment_pixels = 0;
  double segment_purity = 0.0;  ///< share of the segment's pixels that are the target's
  /// Segments split off the target that the proposed registration joined to it
  /// (DetectorOptions::complete_segments), which every other method then registers to as well;
  /// 0 when its segment alone stood.
  int merged_segments = 0;
  int predicted_class = -1;
  std::string predicted_name;
  double class_score = 0.0;
  /// The classifier's every class, best first (SegmentClassifier::Rank); empty without one.
  std::vector<ClassScore> class_ranking;
  /// The classes whose models were registered to decide (DecideClass), with their fit scores.
  std::vector<std::pair<int, double>> class_fits;
  bool classified = false;      ///< the decided class (predicted_class) is the target's
  bool svm_classified = false;  ///< the classifier's own answer is (before verification)
  /// The pose check of the proposed registration when the classifier decided the target's class
  /// (DetectorOptions::pose_check); a failed one makes the decided class background.
  PoseCheck pose_check;
  /// TrialOptions::methods' order; when not segmented only kPaper's (its segmentation is its own)
  std::vector<MethodOutcome> methods;
  /// The grasps on the proposed and the paper's estimates (when those methods ran), and on the
  /// truth.
  GraspOutcome proposed, paper, oracle;
  ReViewOutcome re_view;
  TrialTiming timing;
};

/// What a trial saw, for `meshgrasp trial --save`.
struct TrialArtifacts {
  sim::SceneDescription scene;
  sim::SettledScene settled;
  sim::SceneFrame frame;
  FrameDetections detections;  ///< the segmentation and the target's proposed detection
  /// The re-view's further views (ReViewOutcome::views[1..]), each with its detections.
  std::vector<sim::SceneFrame> views;
  std::vector<FrameDetections> view_detections;
};

/// Every random stream of one trial, each forked (Random::Fork) from the trial's seed, so that
/// the streams are independent of each other and of how many draws each makes. The models'
/// surface samples are not a trial's: TrialRunner's ModelDatabase draws them once, from
/// DetectorOptions::seed, for all its trials.
struct TrialSeeds {
  std::uint64_t scene = 0;  ///< sim::RandomScene: poses, colours, light, camera (and sensor noise)
  std::uint64_t composition = 0;   ///< how many and which other objects, how many distractors
  std::uint64_t segmentation = 0;  ///< Algorithm 1's plane RANSAC (SegmentationOptions::seed)
  /// Registration (RansacOptions::seed): the segment's thinning, Algorithm 2's draws, class
  /// verification by model fit.
  std::uint64_t registration = 0;
  std::uint64_t views = 0;  ///< the re-view's further views: each view's TrialSeeds forked from it

  /// The streams of trial seed `seed`, forked in the order above (a stream added later goes
  /// last, so that the others stay).
  static TrialSeeds From(std::uint64_t seed);
};

/// Runs trials one after another, keeping the renderer, the objects' collision geometry, the
/// prepared models and the classifier.
class TrialRunner {
 public:
  /// `classifier` may be null: the target's class is then taken as known (no classification).
  /// `paper_classifier` classifies for the paper's pipeline (the paper's grey-HOG SVM); null =
  /// `classifier`.
  /// `geometry` (may be null: the runner makes its own) is a collision geometry cache shared
  /// with other runners (it is thread-safe), so that parallel workers decompose each mesh once.
  TrialRunner(const ObjectLibrary& library, const SegmentClassifier* classifier,
              const TrialOptions& options, const SegmentClassifier* paper_classifier = nullptr,
              sim::CollisionGeometryCache* geometry = nullptr);
  ~TrialRunner();

  /// One trial of `object` (a library name) from `seed` (every stream: TrialSeeds::From). Same
  /// seed, same result.
  TrialResult Run(const std::string& object, std::uint64_t seed,
                  TrialArtifacts* artifacts = nullptr);

  /// Prepares what the trials of `object` use and the runner keeps: its registration model
  /// (ModelDatabase) and its collision geometry, so that a run's memory and trial times do not
  /// step up when its trials reach a new object. Run does this itself when needed.
  void Prepare(const std::string& object);

  ModelDatabase& database();
  std::string RendererDescription() const;

 private:
  struct StagedScene;
  struct TargetDetection;
  // The trial's steps, in order: the scene (composed, settled, rendered); the target detected
  // (segmented, classified, registered by every method); then, in Run, each method scored; and
  // the grasp planned and executed on the estimate and on the truth.
  StagedScene StageScene(const ObjectModel& target, const TrialSeeds& seeds, TrialResult* result);
  /// `methods`: the registrations to run (TrialOptions::methods, or the proposed alone for a
  /// re-view's further view).
  TargetDetection DetectTarget(const ObjectModel& target, const TrialSeeds& seeds,
                               const sim::SceneFrame& frame,
                               const std::vector<RegistrationMethod>& methods, TrialResult* result);
  void ClassifyTarget(const ObjectModel& target, const RgbdFrame& frame,
                      const SegmentationResult& segmentation, const SegmentCloud& cloud,
                      const DetectorOptions& detector, TrialResult* result);
  /// The pipeline's pose check on the proposed registration of a classified target; a failure
  /// makes the trial's class background (`result` and the outcomes that take its class).
  void CheckClassifiedPose(const ObjectModel& target, const RgbdFrame& frame,
                           const SegmentCloud& cloud, TargetDetection* found, TrialResult* result);
  /// The paper's pipeline on the frame, apart from the trial's own: its segmentation, its
  /// classifier's class, its registration of the true class's model (into `detection`), and its
  /// target segment's mask (into `segment_mask`, when found).
  MethodOutcome DetectTargetAsPaper(const ObjectModel& target, const TrialSeeds& seeds,
                                    const sim::SceneFrame& frame, Detection* detection,
                                    std::vector<std::uint8_t>* segment_mask);
  /// `target_mask`: the trial's target segment (null when not segmented); `paper_mask`: the
  /// paper pipeline's (empty when it found none).
  void GraspTarget(const ObjectModel& target, StagedScene* staged,
                   const std::vector<std::uint8_t>* target_mask,
                   const std::vector<std::uint8_t>& paper_mask, TrialResult* result);

  /// The rule's evidence of one view: `view` holds its segmentation and classification,
  /// `proposed` the proposed registration (null when not segmented); `grasp_scene` receives the
  /// planner's view of it.
  ViewEvidence AssessView(const ObjectModel& target, const sim::SceneDescription& scene,
                          const sim::SceneFrame& frame, const TargetDetection& found,
                          const TrialResult& view, const Detection* proposed,
                          GraspScene* grasp_scene) const;
  /// A fresh physics world of the staged scene, settled as the trial's was (the same bits), for
  /// a grasp after the first.
  std::unique_ptr<sim::PhysicsWorld> FreshWorld(const StagedScene& staged) const;
  /// Views after the first until one is good enough (ReViewOutcome), then the grasps on it.
  void ReView(const ObjectModel& target, const TrialSeeds& seeds, StagedScene* staged,
              const TargetDetection& first, TrialResult* result, TrialArtifacts* artifacts);

  const ObjectLibrary& library_;
  const SegmentClassifier* classifier_;
  const SegmentClassifier* paper_classifier_;
  TrialOptions options_;
  sim::CameraPreset camera_;
  std::unique_ptr<sim::SceneRenderer> renderer_;
  std::unique_ptr<sim::CollisionGeometryCache> own_geometry_;  // when none is shared
  sim::CollisionGeometryCache* collision_geometry_ = nullptr;  // every trial's worlds'
  std::unique_ptr<ModelDatabase> database_;
};

}  // namespace meshgrasp::grasp
