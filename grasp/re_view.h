#pragma once
// Looking again (Algorithm 2's "the camera needs a new viewpoint", taken literally): when a view
// of the target is not good enough to grasp from by a stated rule (ReViewReason), the camera moves
// (NextView) and the scene is seen again, up to ReViewOptions::max_views views. Two policies: a
// simple one that orbits the target's estimated position by a fixed angle, or steps closer when
// the target was seen too small; and a next-best-view one that scores candidate viewpoints of the
// reachable set by what the current estimate predicts they would show (ScoreViewpoint).
//
// The trial (grasp_trial.h) drives these; a program with its own camera can call them the same
// way: assess a view, ask for the next placement, render and perceive there, repeat. The views'
// evidence is not fused into one cloud: the best view's estimate is kept (ReViewOptions doc).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/model/object_model.h"
#include "perception/registration/point_cloud.h"
#include "sim/scene/scene.h"

namespace meshgrasp::grasp {

enum class ReViewPolicy {
  /// Orbit the target's estimated position by ReViewOptions::orbit_deg (alternating sides), or
  /// step closer by ReViewOptions::closer_factor when the target was seen too small or not found.
  kSimple,
  /// The candidate viewpoint with the best ScoreViewpoint: where the pose hypotheses that the
  /// views so far leave open would look most different, the chosen grasp region shows, and the
  /// target fills enough pixels.
  kNextBestView,
};
/// "simple", "nbv".
const char* ToString(ReViewPolicy policy);
/// Throws InputError naming `field` for anything but "simple" and "nbv".
ReViewPolicy ParseReViewPolicy(const std::string& text, const std::string& field);

struct ReViewOptions {
  /// Views at most, the first included; 1 = the first view only (no re-view).
  int max_views = 3;
  ReViewPolicy policy = ReViewPolicy::kNextBestView;
  // The rule (ReViewReason): a view is good enough when the target's segment is found, its class
  // decided as the target's, its registration ok, and
  double min_fitness = 0.9;       ///< the registration's fitness is at least this,
  int min_segment_pixels = 1500;  ///< the segment holds at least this many pixels,
  /// the planner finds a feasible grasp on the estimate, and at least this many of its region's
  /// samples, posed by the estimate and facing the camera, are confirmed by the depth image
  /// (within confirm_distance_m of their reading).
  int min_region_points = 8;
  double confirm_distance_m = 0.01;
  // The reachable set: the camera stays on a shell about the look-at point, above the table
  // (the trial narrows the distances to the camera preset's depth range less 0.1 m each way).
  // The first views' ranges (sim::SceneRandomization's) by default.
  double distance_min_m = sim::SceneRandomization{}.camera_distance_min_m;
  double distance_max_m = sim::SceneRandomization{}.camera_distance_max_m;
  double elevation_min_rad = sim::SceneRandomization{}.camera_elevation_min_rad;
  double elevation_max_rad = sim::SceneRandomization{}.camera_elevation_max_rad;
  // kSimple.
  double orbit_deg = 60.0;
  double closer_factor = 0.6;
  // kNextBestView: candidate viewpoints, every azimuth step about the look-at point (relative to
  // the current azimuth) at each elevation and distance, each clamped to the reachable set.
  int azimuth_steps = 8;
  std::vector<double> elevations_deg = {25.0, 40.0, 55.0, 70.0};
  std::vector<double> distances_m = {0.4, 0.55, 0.7};
  /// The spacing of the model cloud's points (CloudOptions::voxel_size_m) and of the seen
  /// obstacle points the policy splats (ViewChoice::obstacles_W), each drawn as a disc this wide.
  double model_spacing_m = 0.005;
  double obstacle_spacing_m = 0.006;
  /// A seen point stands for a solid this deep behind it, along the ray from the camera that saw
  /// it, in steps (AddSeenObstacles): a view sees only the faces of what is in front of the
  /// target.
  double obstacle_depth_m = 0.06;
  double obstacle_depth_step_m = 0.02;

  /// Throws InputError naming the field.
  void Validate() const;
};

/// What one view's perception found of the target, for the rule.
struct ViewEvidence {
  bool segmented = false;
  bool classified = false;           ///< the decided class is the target's
  std::string registration_failure;  ///< "" when the registration is ok, else the status's name
  double fitness = 0.0;
  int segment_pixels = 0;
  bool feasible_grasp = false;
  int region_points_confirmed = 0;  ///< of the chosen grasp's region (ReViewOptions rule)
};

/// Why `view` is not good enough to grasp from, or "" when it is: "not_segmented",
/// "misclassified", the registration's failure, "low_fitness", "small_segment",
/// "no_feasible_grasp", "grasp_region_unseen" (the first that applies, in this order).
std::string ReViewReason(const ViewEvidence& view, const ReViewOptions& options);

/// How many of the rule's conditions a view meets (0..7), for keeping the best view when none is
/// good enough; ties go to the higher fitness.
int ReViewConditionsMet(const ViewEvidence& view, const ReViewOptions& options);

/// A pose the target may be in, for the next-best-view policy.
struct PoseHypothesis {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
};

/// What the policy knows when it chooses the next view: the camera so far, the look-at point
/// (the estimate's centre, else the segment's, else the last look-at), the views' estimate and
/// the pose hypotheses still open (the estimate first), the model's cloud (model frame, with
/// normals) and the chosen grasp region's samples, and what the views saw around the target.
struct ViewChoice {
  std::vector<sim::CameraPlacement> used;  ///< every view so far, the last is the current one
  Eigen::Vector3d look_at_W = Eigen::Vector3d::Zero();
  std::string reason;  ///< ReViewReason of the last view
  CameraIntrinsics intrinsics;
  std::vector<PoseHypothesis> hypotheses;  ///< empty: nothing known of the pose
  const PointCloud* model_M = nullptr;     ///< for kNextBestView
  std::vector<Eigen::Vector3d> region_points_O, region_normals_O;
  std::vector<Eigen::Vector3d> obstacles_W;  ///< seen points off the target, world frame
};

/// Adds the points a view saw off the target (world frame, seen from camera_W) to
/// choice->obstacles_W, each extended away from that camera by ReViewOptions::obstacle_depth_m in
/// steps of obstacle_depth_step_m.
void AddSeenObstacles(const std::vector<Eigen::Vector3d>& seen_W, const Eigen::Vector3d& camera_W,
                      const ReViewOptions& options, ViewChoice* choice);

/// The camera placement of the next view (about choice.look_at_W). Deterministic.
sim::CameraPlacement NextView(const ViewChoice& choice, const ReViewOptions& options);

/// The next-best-view policy's score of a placement (higher is better) and its parts, each in
/// [0, 1]: `disagreement`, the mean share of the pixels where a hypothesis's model would look
/// different from the estimate's (more than 1.5 cm in depth, or surface against none); `region`,
/// the share of the chosen region's camera-facing samples the estimate shows unoccluded; `size`,
/// the estimate's predicted pixels over twice ReViewOptions::min_segment_pixels, at most 1.
/// score = disagreement + 0.5 region + 0.5 size.
struct ViewpointScore {
  double score = 0.0, disagreement = 0.0, region = 0.0, size = 0.0;
};
ViewpointScore ScoreViewpoint(const sim::CameraPlacement& placement, const ViewChoice& choice,
                              const ReViewOptions& options);

/// The point of the model (model frame) its turns about the vertical go through: the median of
/// the model cloud's points (surface-uniform samples) in x and y, which a body of much surface
/// holds and a handle or spout of little does not move (a cup turned about its bounding box's
/// centre would shift its body sideways); the box's centre in z. The box's centre without points.
Eigen::Vector3d TurnCentre(const ObjectModel& model, const PointCloud& model_M);

/// The hypotheses the next-best-view policy weighs for a model whose estimate (if any) is
/// X_WO_estimate, resting on a table whose top is at table_top_z: the estimate, the estimate
/// turned about the vertical through its TurnCentre in `turns` steps, and the model standing
/// upright there in `turns` turns (objects mostly stand; a far view may fit one upside down).
/// Without an estimate, the upright turns with the TurnCentre at `centre_W`'s x, y.
std::vector<PoseHypothesis> PoseHypotheses(const ObjectModel& model, const PointCloud& model_M,
                                           const Eigen::Isometry3d* X_WO_estimate,
                                           const Eigen::Vector3d& centre_W, double table_top_z,
                                           int turns = 8);

/// A view the policy may weigh hypotheses against: its frame and camera pose.
struct SeenView {
  const RgbdFrame* frame = nullptr;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};
/// The hypotheses (the estimate first) that no view contradicts much more than it does the
/// estimate: in every view, the share of a hypothesis's camera-facing model points the camera
/// sees through (CountFreeSpace at 1 cm) is at most the estimate's + 0.1. The estimate stays.
std::vector<PoseHypothesis> OpenHypotheses(const std::vector<PoseHypothesis>& hypotheses,
                                           const std::vector<SeenView>& views,
                                           const PointCloud& model_M);

}  // namespace meshgrasp::grasp
