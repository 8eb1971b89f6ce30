#pragma once
// Grasp choice: the object's annotated grasp frames (perception/object_model.h) moved by a pose
// of the object, the ones the gripper cannot execute discarded, the best of the rest taken.
//
// Each frame is also tried as the object's symmetry turns it (GraspPlannerOptions::symmetry_steps).
// A frame is discarded when the gripper cannot open for it (its opening exceeds the stroke), when
// the open fingers or the palm, anywhere on the straight approach from the pre-grasp pose, would
// come within table_clearance_m of the table plane, or when they would sweep through points the
// camera saw (another object, or the target itself where the estimate puts it elsewhere). The
// planner knows what a calibrated robot knows: the table height and the camera pose, and the
// depth image; never the true pose of anything.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "grasp/parallel_jaw_gripper.h"
#include "perception/model/object_model.h"

namespace meshgrasp::grasp {

struct GraspPlannerOptions {
  double pregrasp_distance_m = 0.10;    ///< the pre-grasp pose is this far back along the approach
  double table_clearance_m = 0.004;     ///< gripper parts must stay this far above the table
  double obstacle_inflation_m = 0.003;  ///< seen points this close to a gripper part count
  int max_obstacle_points = 4;          ///< more seen points in the swept volume: discarded
  /// Score: approach_down_weight * (approach . -z_W) + camera_side_weight * (approach . view
  /// direction): top-down grasps, and grasps on the side the camera saw (where the estimate is
  /// best), first.
  double approach_down_weight = 1.0;
  double camera_side_weight = 0.5;
  /// Minus torsion_weight per 0.1 m of the lever by which gravity twists the object about the
  /// closing axis (the pads' normal), where only the pads' torsional friction holds it: a lying
  /// bottle held by its neck turns out of the grip and drops, held by its body it does not.
  double torsion_weight = 1.0;
  /// An object's symmetry carries its grasp frames too, and the estimate cannot tell the turns of
  /// a symmetric object apart: each frame is also tried turned by the symmetry, in this many
  /// steps about a continuous axis (or by each listed rotation of a discrete one). A can lying on
  /// the table, estimated at some turn about its axis, then still has a frame approaching from
  /// straight above, not one tilted towards the table by the turn.
  int symmetry_steps = 12;

  void Validate() const;
};

struct GraspCandidate {
  int frame = -1;                  ///< index into ObjectModel::grasp_frames
  double symmetry_turn_deg = 0.0;  ///< the frame turned by the object's symmetry (0 = as annotated)
  std::string name;                ///< the frame's name, "@degrees" when turned
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  double opening_m = 0.0;
  double score = 0.0;
  int obstacle_points = 0;       ///< seen points in the swept gripper volume
  double lowest_z_m = 0.0;       ///< lowest gripper point along the approach, world
  double torsion_lever_m = 0.0;  ///< gravity's lever about the closing axis
  std::string rejected;          ///< empty when feasible
};

struct GraspPlan {
  std::vector<GraspCandidate> candidates;  ///< every frame, best feasible first
  /// The chosen candidate (candidates.front()), or nullptr when none is feasible.
  const GraspCandidate* best() const;
};

struct GraspScene {
  double table_top_z_m = 0.0;
  Eigen::Vector3d camera_position_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> seen_points_W;  ///< depth points above the table, world frame
};

GraspPlan PlanGrasp(const ObjectModel& model, const Eigen::Isometry3d& X_WO,
                    const GraspScene& scene, const GripperGeometry& gripper,
                    const GraspPlannerOptions& options);

}  // namespace meshgrasp::grasp
