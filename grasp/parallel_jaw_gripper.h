#pragma once
// A simulated parallel-jaw gripper (modelled on an 85 mm adaptive gripper such as the Robotiq
// 2F-85) added to a PhysicsWorld: a floating hand and two fingers, all dynamic bodies.
//
//  * The hand is driven towards a target pose by a force- and torque-limited servo: each step it
//    gets the wrench that would bring its velocity to the target's velocity plus a pose-error
//    correction within `servo_time_constant_s`, clamped to max_hand_force_n / max_hand_torque_nm.
//    It is never teleported; the arm that would carry it is assumed to hold its weight (gripper
//    bodies feel no gravity).
//  * Each finger slides on a prismatic joint (btSliderConstraint) of the hand, travel 0 ..
//    max_opening/2, driven by a velocity motor limited to grip_force_n. The two motors are
//    coupled: each gets the common command plus a correction towards the pair's mean opening, so
//    the fingers stay centred on the hand like a linkage-coupled gripper's.
//  * An object is held by contact and friction only: nothing attaches it to the fingers.
//
// Frames: G as in perception/object_model.h, the origin midway between the pads, z along the
// approach, y along the closing direction. Geometry as GripperGeometry: pads pad_length along z
// centred on G's origin, fingers finger_thickness thick outside the pads and reaching back
// palm_clearance behind them to the palm, a box palm_depth_m deep behind that (all
// GripperGeometry).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "perception/model/object_model.h"
#include "sim/physics/physics_world.h"

namespace meshgrasp::grasp {

struct GripperOptions {
  GripperGeometry geometry;
  double hand_mass_kg = 0.9;
  /// Rotational inertia the hand adds about each axis (kg m^2): the wrist and arm behind it. A
  /// bare 0.9 kg hand (~2e-3 kg m^2) under the servo below yields to the torque that a teapot
  /// held by its handle exerts; an arm's reflected inertia keeps it steady (DEVELOPERS.md).
  double arm_inertia_kgm2 = 0.05;
  double finger_mass_kg = 0.1;
  /// Coulomb coefficient of the finger pads (rubber); Bullet multiplies it with the object's.
  double pad_friction = 1.0;
  /// Torsional friction of the soft pads (m: torque per newton of normal force, times the
  /// object's friction; Bullet's spinning friction). A rigid box pad touches a handle at one or
  /// two points and resists no twist; a real pad squeezed onto it forms a patch that does, and
  /// a handle-held teapot turns in the pads without it, whatever the grip force. 10 mm is the
  /// order of a compressed 2F-85 pad's patch radius.
  double pad_spinning_friction_m = 0.01;
  /// Force limit of each finger motor: the grip force once both pads press on the object. The
  /// 2F-85 grips with 20-235 N; 40 N holds our heaviest object (0.45 kg) with a safety factor of
  /// 5 at a combined friction of 0.6.
  double grip_force_n = 40.0;
  double finger_speed_mps = 0.05;   ///< closing/opening speed of each finger (2F-85: 20-150 mm/s)
  double coupling_gain_per_s = 40;  ///< finger centring: velocity per metre of imbalance
  double max_hand_force_n = 120.0;
  double max_hand_torque_nm = 12.0;
  double position_gain_per_s = 20.0;    ///< pose error to corrective velocity
  double servo_time_constant_s = 0.02;  ///< velocity error to force
  /// Contact margin of the gripper's shapes (m); polyhedral contacts keep the faces exact.
  double collision_margin_m = 0.001;

  /// Throws InputError naming the field.
  void Validate() const;
};

/// What touches the gripper after the last step.
struct GripperContacts {
  bool finger_touches_object[2] = {false, false};  ///< the tracked object (see Track)
  bool gripper_touches_table = false;
  bool gripper_touches_other_object = false;  ///< any scene object but the tracked one
  double table_force_n = 0.0;                 ///< normal force between gripper and table
  double object_force_n[2] = {0.0, 0.0};      ///< normal force of each finger on the tracked object
};

class ParallelJawGripper {
 public:
  /// Adds the hand at X_WG with the fingers at `opening_m` (gap between the pads) to `world`,
  /// which owns the Bullet parts from then on; the gripper must not outlive it.
  ParallelJawGripper(sim::PhysicsWorld* world, const Eigen::Isometry3d& X_WG, double opening_m,
                     const GripperOptions& options);
  ~ParallelJawGripper();
  ParallelJawGripper(const ParallelJawGripper&) = delete;
  ParallelJawGripper& operator=(const ParallelJawGripper&) = delete;

  /// The pose the hand servo drives to, and the target's own velocity (feed-forward, world frame).
  void SetHandTarget(const Eigen::Isometry3d& X_WG_target,
                     const Eigen::Vector3d& v_W_target = Eigen::Vector3d::Zero());
  /// Finger command: +1 opens, -1 closes (at finger_speed_mps, force-limited), 0 holds.
  void SetFingerCommand(double direction);
  /// The scene object whose finger contacts GripperContacts reports (-1: none).
  void Track(int object);

  /// Applies the servo wrench and finger motors, steps the world once, then reads contacts.
  void Step();

  Eigen::Isometry3d HandPose() const;  ///< X_WG
  Eigen::Vector3d HandVelocity() const;
  double Opening() const;      ///< gap between the pads, m
  double FingerSpeed() const;  ///< the larger finger speed along its joint, m/s
  const GripperContacts& contacts() const;
  const GripperOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace meshgrasp::grasp
