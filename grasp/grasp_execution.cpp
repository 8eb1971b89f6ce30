#include "grasp/grasp_execution.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "perception/core/error.h"
#include "perception/core/stopwatch.h"

namespace meshgrasp::grasp {
namespace {

int StepsFor(double seconds, double dt) {
  return std::max(1, static_cast<int>(std::ceil(seconds / dt - 1e-9)));
}

// Drives the hand target along the straight line from `from` to `to` at `speed`, then holds it
// there for `pause_s`. Calls `watch` after every step.
template <typename Watch>
void MoveHand(ParallelJawGripper* gripper, sim::PhysicsWorld* world, const Eigen::Isometry3d& from,
              const Eigen::Isometry3d& to, double speed, double pause_s, Watch watch) {
  const double dt = world->options().time_step_s;
  const Eigen::Vector3d delta = to.translation() - from.translation();
  const double distance = delta.norm();
  const int steps = distance > 0.0 ? StepsFor(distance / speed, dt) : 0;
  const Eigen::Vector3d velocity =
      steps > 0 ? Eigen::Vector3d(delta / (steps * dt)) : Eigen::Vector3d::Zero();
  const Eigen::Quaterniond q_from(from.linear()), q_to(to.linear());
  for (int i = 1; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = q_from.slerp(s, q_to).toRotationMatrix();
    target.translation() = from.translation() + s * delta;
    gripper->SetHandTarget(target, velocity);
    gripper->Step();
    watch();
  }
  gripper->SetHandTarget(to);
  for (int i = 0; i < StepsFor(pause_s, dt); ++i) {
    gripper->Step();
    watch();
  }
}

}  // namespace

void GraspMotion::Validate() const {
  const auto positive = [](double value, const char* field) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw InputError("", std::string("GraspMotion.") + field, "must be positive and finite");
    }
  };
  positive(move_speed_mps, "move_speed_mps");
  positive(approach_speed_mps, "approach_speed_mps");
  positive(close_timeout_s, "close_timeout_s");
  positive(lift_height_m, "lift_height_m");
  positive(lift_time_s, "lift_time_s");
  positive(success_height_m, "success_height_m");
  positive(table_force_limit_n, "table_force_limit_n");
  positive(approach_push_limit_m, "approach_push_limit_m");
  positive(approach_tracking_limit_m, "approach_tracking_limit_m");
  if (!(std::isfinite(start_height_m) && start_height_m >= 0.0)) {
    throw InputError("", "GraspMotion.start_height_m", "must be non-negative and finite");
  }
  if (!(std::isfinite(pause_s) && pause_s >= 0.0 && std::isfinite(hold_time_s) &&
        hold_time_s >= 0.0)) {
    throw InputError("", "GraspMotion.pause_s", "pauses must be non-negative and finite");
  }
}

GraspAttempt ExecuteGrasp(sim::PhysicsWorld* world, int target, const GraspCandidate& candidate,
                          double pregrasp_distance_m, const GripperOptions& gripper_options,
                          const GraspMotion& motion) {
  MESHGRASP_DEMAND(world != nullptr && target >= 0 && target < world->object_count());
  if (!(std::isfinite(pregrasp_distance_m) && pregrasp_distance_m >= 0.0)) {
    throw InputError("", "ExecuteGrasp.pregrasp_distance_m", "must be non-negative and finite");
  }
  motion.Validate();
  const double dt = world->options().time_step_s;
  const double start_time = world->time_s();
  auto phase = std::chrono::steady_clock::now();

  const Eigen::Isometry3d X_WG_grasp = candidate.X_WG;
  Eigen::Isometry3d X_WG_pre = X_WG_grasp;
  X_WG_pre.translation() -= pregrasp_distance_m * X_WG_grasp.linear().col(2);
  Eigen::Isometry3d X_WG_start = X_WG_pre;
  X_WG_start.translation().z() += motion.start_height_m;

  ParallelJawGripper gripper(world, X_WG_start, candidate.opening_m, gripper_options);
  gripper.Track(target);
  GraspAttempt attempt;
  const Eigen::Vector3d p_start = world->CenterOfMass(target);
  const Eigen::Isometry3d X_WO_start = world->Pose(target);

  // To the pre-grasp pose, then along the approach. Contacts on the way are collisions.
  double table_force = 0.0;
  bool touched_other = false;
  const auto watch_approach = [&]() {
    table_force = std::max(table_force, gripper.contacts().table_force_n);
    touched_other = touched_other || gripper.contacts().gripper_touches_other_object;
  };
  MoveHand(&gripper, world, X_WG_start, X_WG_pre, motion.move_speed_mps, motion.pause_s,
           watch_approach);
  const Eigen::Vector3d p_before_approach = world->Pose(target).translation();
  MoveHand(&gripper, world, X_WG_pre, X_WG_grasp, motion.approach_speed_mps, motion.pause_s,
           watch_approach);
  attempt.approach_push_m = (world->Pose(target).translation() - p_before_approach).norm();
  attempt.approach_tracking_m =
      (gripper.HandPose().translation() - X_WG_grasp.translation()).norm();
  if (table_force > motion.table_force_limit_n) {
    attempt.approach_collision = true;
    attempt.approach_detail = "pressed the table with " + std::to_string(table_force) + " N";
  } else if (touched_other) {
    attempt.approach_collision = true;
    attempt.approach_detail = "touched another object";
  } else if (attempt.approach_push_m > motion.approach_push_limit_m) {
    attempt.approach_collision = true;
    attempt.approach_detail = "pushed the object " + std::to_string(attempt.approach_push_m) + " m";
  } else if (attempt.approach_tracking_m > motion.approach_tracking_limit_m) {
    attempt.approach_collision = true;
    attempt.approach_detail = "blocked " + std::to_string(attempt.approach_tracking_m) + " m short";
  }

  attempt.approach_ms = MillisecondsSince(phase);
  phase = std::chrono::steady_clock::now();

  // Close until both pads press on the object and the fingers stop, or they close on nothing.
  gripper.SetFingerCommand(-1.0);
  const int close_steps = StepsFor(motion.close_timeout_s, dt);
  const int still_steps_needed = StepsFor(0.1, dt);
  int still_steps = 0;
  for (int i = 0; i < close_steps; ++i) {
    gripper.Step();
    const GripperContacts& c = gripper.contacts();
    const bool both = c.finger_touches_object[0] && c.finger_touches_object[1];
    still_steps = (both && gripper.FingerSpeed() < 0.002) ? still_steps + 1 : 0;
    if (still_steps >= still_steps_needed) break;
    if (gripper.Opening() < 0.001) break;
  }
  {
    const GripperContacts& c = gripper.contacts();
    attempt.held_after_close = c.finger_touches_object[0] && c.finger_touches_object[1];
    attempt.opening_after_close_m = gripper.Opening();
    attempt.grip_force_n = std::min(c.object_force_n[0], c.object_force_n[1]);
  }

  attempt.close_ms = MillisecondsSince(phase);
  phase = std::chrono::steady_clock::now();

  // Lift straight up, then hold.
  const Eigen::Isometry3d X_WG_closed = gripper.HandPose();
  Eigen::Isometry3d X_WG_lifted = X_WG_grasp;
  X_WG_lifted.translation() = X_WG_closed.translation();
  X_WG_lifted.translation().z() += motion.lift_height_m;
  Eigen::Isometry3d X_WG_from = X_WG_grasp;
  X_WG_from.translation() = X_WG_closed.translation();
  MoveHand(&gripper, world, X_WG_from, X_WG_lifted, motion.lift_height_m / motion.lift_time_s,
           motion.hold_time_s, [] {});

  attempt.lift_ms = MillisecondsSince(phase);
  attempt.rise_m = world->CenterOfMass(target).z() - p_start.z();
  attempt.tilt_rad =
      Eigen::AngleAxisd(world->Pose(target).linear() * X_WO_start.linear().transpose()).angle();
  attempt.touches_both_at_end =
      gripper.contacts().finger_touches_object[0] && gripper.contacts().finger_touches_object[1];
  attempt.success = attempt.rise_m >= motion.success_height_m && attempt.touches_both_at_end;
  if (!attempt.success) {
    attempt.failure = attempt.approach_collision  ? GraspFailure::kCollisionOnApproach
                      : !attempt.held_after_close ? GraspFailure::kMissed
                                                  : GraspFailure::kSlipped;
  }
  attempt.simulated_s = world->time_s() - start_time;
  return attempt;
}

}  // namespace meshgrasp::grasp
