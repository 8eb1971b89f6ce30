#pragma once
// Executes one grasp in a settled world: the hand appears above the pre-grasp pose, moves to it,
// approaches along the grasp frame's z, closes under the finger force limit, lifts and holds.
// Success: the object's centre of mass ends at least success_height_m above where it started and
// the object touches both fingers. Only contacts and friction hold it.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "grasp/grasp_failure.h"
#include "grasp/grasp_planner.h"
#include "grasp/parallel_jaw_gripper.h"
#include "sim/physics/physics_world.h"

namespace meshgrasp::grasp {

struct GraspMotion {
  double start_height_m = 0.15;     ///< the hand appears this far above the pre-grasp pose
  double move_speed_mps = 0.3;      ///< start to pre-grasp
  double approach_speed_mps = 0.1;  ///< pre-grasp to grasp (10 cm in a second)
  double pause_s = 0.2;             ///< at rest after each move
  double close_timeout_s = 1.5;
  double lift_height_m = 0.15;
  double lift_time_s = 1.0;
  double hold_time_s = 2.0;
  double success_height_m = 0.10;
  /// The approach collided when the hand pressed the table harder than this, touched another
  /// object, pushed the target farther than approach_push_limit_m, or ended farther than
  /// approach_tracking_limit_m from the grasp pose (blocked).
  double table_force_limit_n = 2.0;
  double approach_push_limit_m = 0.02;
  double approach_tracking_limit_m = 0.01;

  void Validate() const;
};

struct GraspAttempt {
  bool success = false;
  /// kNone on success, else kCollisionOnApproach, kMissed (closed without holding the object
  /// between both fingers) or kSlipped (held, then lost).
  GraspFailure failure = GraspFailure::kNone;
  bool approach_collision = false;
  std::string approach_detail;       ///< what the approach hit, when it did
  double approach_push_m = 0.0;      ///< target displacement during the approach
  double approach_tracking_m = 0.0;  ///< hand distance from the grasp pose after the approach
  bool held_after_close = false;     ///< both fingers on the object when closing ended
  double opening_after_close_m = 0.0;
  double grip_force_n = 0.0;  ///< smaller finger's normal force on the object after closing
  double rise_m = 0.0;        ///< height its centre of mass gained by the end
  double tilt_rad = 0.0;      ///< how far the object turned from its resting orientation
  bool touches_both_at_end = false;
  double simulated_s = 0.0;
  // Wall time of each phase (the gripper's build is in the approach's).
  double approach_ms = 0.0;  ///< the gripper built, to the pre-grasp pose and along the approach
  double close_ms = 0.0;
  double lift_ms = 0.0;  ///< the lift and the hold
};

/// Runs the grasp `candidate` (from PlanGrasp) on scene object `target` of `world`, which holds
/// the settled scene, approaching from `pregrasp_distance_m` back along the grasp frame's z (the
/// planner's GraspPlannerOptions::pregrasp_distance_m, whose approach it checked). Adds the
/// gripper to the world (one attempt per world).
GraspAttempt ExecuteGrasp(sim::PhysicsWorld* world, int target, const GraspCandidate& candidate,
                          double pregrasp_distance_m, const GripperOptions& gripper,
                          const GraspMotion& motion);

}  // namespace meshgrasp::grasp
