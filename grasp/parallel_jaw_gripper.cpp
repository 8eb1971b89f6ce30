#include "grasp/parallel_jaw_gripper.h"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/ConstraintSolver/btSliderConstraint.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "perception/core/error.h"
#include "sim/physics/bullet_world_internal.h"

namespace meshgrasp::grasp {
namespace {

using sim::FromBullet;
using sim::ToBullet;

void RequirePositive(double value, const std::string& field) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError("", "GripperOptions." + field,
                     "must be positive and finite, got " + std::to_string(value));
  }
}

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

// Principal moments of a solid box of `mass` with full extents `size`.
Eigen::Vector3d BoxInertia(double mass, const Eigen::Vector3d& size) {
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  return mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
}

}  // namespace

void GripperOptions::Validate() const {
  geometry.Validate();
  RequirePositive(hand_mass_kg, "hand_mass_kg");
  RequirePositive(finger_mass_kg, "finger_mass_kg");
  RequirePositive(arm_inertia_kgm2, "arm_inertia_kgm2");
  RequirePositive(pad_friction, "pad_friction");
  if (!(std::isfinite(pad_spinning_friction_m) && pad_spinning_friction_m >= 0.0 &&
        pad_spinning_friction_m <= 0.05)) {
    throw InputError("", "GripperOptions.pad_spinning_friction_m", "must be in [0, 0.05] m");
  }
  RequirePositive(grip_force_n, "grip_force_n");
  RequirePositive(finger_speed_mps, "finger_speed_mps");
  RequirePositive(coupling_gain_per_s, "coupling_gain_per_s");
  RequirePositive(max_hand_force_n, "max_hand_force_n");
  RequirePositive(max_hand_torque_nm, "max_hand_torque_nm");
  RequirePositive(position_gain_per_s, "position_gain_per_s");
  RequirePositive(servo_time_constant_s, "servo_time_constant_s");
  RequirePositive(collision_margin_m, "collision_margin_m");
  if (collision_margin_m > 0.25 * geometry.finger_thickness_m) {
    throw InputError("", "GripperOptions.collision_margin_m",
                     "must be under a quarter of the finger thickness");
  }
}

struct ParallelJawGripper::Impl {
  sim::PhysicsWorld* world = nullptr;
  sim::PhysicsWorld::Impl* bullet = nullptr;
  GripperOptions options;
  btRigidBody* hand = nullptr;
  btRigidBody* fingers[2] = {nullptr, nullptr};
  btSliderConstraint* joints[2] = {nullptr, nullptr};
  Eigen::Vector3d hand_inertia_G = Eigen::Vector3d::Zero();  // hand and fingers, about G
  double carried_mass_kg = 0.0;

  Eigen::Isometry3d X_WG_target = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W_target = Eigen::Vector3d::Zero();
  double finger_direction = 0.0;
  int tracked = -1;
  GripperContacts contacts;

  btRigidBody* AddBody(double mass, const Eigen::Vector3d& inertia,
                       std::unique_ptr<btCollisionShape> shape, const Eigen::Isometry3d& X_W) {
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape.get(), ToBullet(inertia));
    info.m_startWorldTransform = ToBullet(X_W);
    info.m_friction = options.pad_friction;
    info.m_restitution = 0.0;
    auto body = std::make_unique<btRigidBody>(info);
    body->setSpinningFriction(options.pad_spinning_friction_m);
    body->setActivationState(DISABLE_DEACTIVATION);
    // The arm carries the hand: no gravity on the gripper's bodies.
    body->setFlags(body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
    body->setGravity(btVector3(0.0, 0.0, 0.0));
    // Gripper parts touch the table and objects, never each other.
    bullet->world->addRigidBody(body.get(), sim::kGripperGroup,
                                sim::kTableGroup | sim::kObjectGroup);
    btRigidBody* raw = body.get();
    bullet->owned_shapes.push_back(std::move(shape));
    bullet->owned_bodies.push_back(std::move(body));
    return raw;
  }

  double JointPosition(int i) const {
    joints[i]->calculateTransforms(hand->getCenterOfMassTransform(),
                                   fingers[i]->getCenterOfMassTransform());
    return joints[i]->getLinearPos();
  }

  void ReadContacts() {
    contacts = GripperContacts{};
    const double dt = bullet->options.time_step_s;
    btDispatcher* dispatcher = bullet->world->getDispatcher();
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      const btCollisionObject* a = manifold->getBody0();
      const btCollisionObject* b = manifold->getBody1();
      int finger = -1;
      bool gripper = false;
      const btCollisionObject* other = nullptr;
      for (int side = 0; side < 2 && !gripper; ++side) {
        const btCollisionObject* mine = side == 0 ? a : b;
        if (mine == hand || mine == fingers[0] || mine == fingers[1]) {
          gripper = true;
          finger = mine == fingers[0] ? 0 : mine == fingers[1] ? 1 : -1;
          other = side == 0 ? b : a;
        }
      }
      if (!gripper) continue;
      double force = 0.0;
      bool touching = false;
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& point = manifold->getContactPoint(c);
        if (point.getDistance() > 0.0005) continue;
        touching = true;
        force += point.getAppliedImpulse() / dt;
      }
      if (!touching) continue;
      const int index = bullet->BodyIndex(other);
      if (index == -1) {
        contacts.gripper_touches_table = true;
        contacts.table_force_n += force;
      } else if (index >= 0 && index == tracked && finger >= 0) {
        contacts.finger_touches_object[finger] = true;
        contacts.object_force_n[finger] += force;
      } else if (index >= 0 && index != tracked) {
        contacts.gripper_touches_other_object = true;
      }
    }
  }
};

ParallelJawGripper::ParallelJawGripper(sim::PhysicsWorld* world, const Eigen::Isometry3d& X_WG,
                                       double opening_m, const GripperOptions& options)
    : impl_(std::make_unique<Impl>()) {
  MESHGRASP_DEMAND(world != nullptr);
  options.Validate();
  const GripperGeometry& g = options.geometry;
  if (!(std::isfinite(opening_m) && opening_m >= 0.0 && opening_m <= g.max_opening_m)) {
    throw InputError("", "opening_m",
                     "must be within the gripper's 0.." + std::to_string(g.max_opening_m) +
                         " m stroke, got " + std::to_string(opening_m));
  }
  if (!X_WG.matrix().allFinite()) throw InputError("", "X_WG", "the hand pose is not finite");
  Impl& impl = *impl_;
  impl.world = world;
  impl.bullet = &world->impl();
  impl.options = options;
  impl.X_WG_target = X_WG;

  const double half_pad = 0.5 * g.pad_length_m;
  const double margin = options.collision_margin_m;

  // The hand: a palm box behind the fingers' root; the body frame is G.
  const Eigen::Vector3d palm_size(g.pad_width_m, g.max_opening_m + 2.0 * g.finger_thickness_m,
                                  g.palm_depth_m);
  const double palm_z = -half_pad - g.palm_clearance_m - 0.5 * g.palm_depth_m;
  auto palm = std::make_unique<btBoxShape>(ToBullet(0.5 * palm_size));
  palm->setMargin(margin);
  palm->initializePolyhedralFeatures();
  auto hand_shape = std::make_unique<btCompoundShape>();
  btTransform palm_offset;
  palm_offset.setIdentity();
  palm_offset.setOrigin(btVector3(0.0, 0.0, palm_z));
  hand_shape->addChildShape(palm_offset, palm.get());
  // Inertia about G (the body origin): the palm's own plus the parallel-axis term.
  Eigen::Vector3d hand_inertia = BoxInertia(options.hand_mass_kg, palm_size);
  hand_inertia.x() += options.hand_mass_kg * palm_z * palm_z;
  hand_inertia.y() += options.hand_mass_kg * palm_z * palm_z;
  hand_inertia += Eigen::Vector3d::Constant(options.arm_inertia_kgm2);
  impl.bullet->owned_shapes.push_back(std::move(palm));
  impl.hand = impl.AddBody(options.hand_mass_kg, hand_inertia, std::move(hand_shape), X_WG);

  // The fingers: boxes from the fingertips back to the palm, outside the pads.
  const Eigen::Vector3d finger_size(g.pad_width_m, g.finger_thickness_m,
                                    g.pad_length_m + g.palm_clearance_m);
  const double finger_z = -0.5 * g.palm_clearance_m;
  const Eigen::Vector3d finger_inertia = BoxInertia(options.finger_mass_kg, finger_size);
  impl.hand_inertia_G = hand_inertia;
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;  // finger 0 on +y, finger 1 on -y
    const double y = side * (0.5 * opening_m + 0.5 * g.finger_thickness_m);
    auto shape = std::make_unique<btBoxShape>(ToBullet(0.5 * finger_size));
    shape->setMargin(margin);
    shape->initializePolyhedralFeatures();
    Eigen::Isometry3d X_GF = Eigen::Isometry3d::Identity();
    X_GF.translation() = Eigen::Vector3d(0.0, y, finger_z);
    impl.fingers[i] =
        impl.AddBody(options.finger_mass_kg, finger_inertia, std::move(shape), X_WG * X_GF);
    impl.hand_inertia_G.x() += options.finger_mass_kg * (y * y + finger_z * finger_z);
    impl.hand_inertia_G.y() += options.finger_mass_kg * finger_z * finger_z;
    impl.hand_inertia_G.z() += options.finger_mass_kg * y * y;
    impl.hand_inertia_G += finger_inertia;

    // The prismatic joint: Bullet's slider runs along the x axis of its frames, here turned onto
    // the finger's outward direction (+y or -y of G). Position = half the pad gap.
    btTransform in_hand, in_finger;
    const btQuaternion turn(btVector3(0.0, 0.0, 1.0), side * M_PI / 2.0);
    in_hand.setIdentity();
    in_hand.setRotation(turn);
    in_hand.setOrigin(btVector3(0.0, side * 0.5 * g.finger_thickness_m, finger_z));
    in_finger.setIdentity();
    in_finger.setRotation(turn);
    auto joint = std::make_unique<btSliderConstraint>(*impl.hand, *impl.fingers[i], in_hand,
                                                      in_finger, true);
    joint->setLowerLinLimit(0.0);
    joint->setUpperLinLimit(0.5 * g.max_opening_m);
    joint->setLowerAngLimit(0.0);
    joint->setUpperAngLimit(0.0);
    joint->setPoweredLinMotor(true);
    joint->setMaxLinMotorForce(options.grip_force_n);
    joint->setTargetLinMotorVelocity(0.0);
    impl.joints[i] = joint.get();
    impl.bullet->world->addConstraint(joint.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
    impl.bullet->owned_constraints.push_back(std::move(joint));
  }
  impl.carried_mass_kg = options.hand_mass_kg + 2.0 * options.finger_mass_kg;
  impl.ReadContacts();
}

ParallelJawGripper::~ParallelJawGripper() = default;

void ParallelJawGripper::SetHandTarget(const Eigen::Isometry3d& X_WG_target,
                                       const Eigen::Vector3d& v_W_target) {
  MESHGRASP_DEMAND(X_WG_target.matrix().allFinite() && v_W_target.allFinite());
  impl_->X_WG_target = X_WG_target;
  impl_->v_W_target = v_W_target;
}

void ParallelJawGripper::SetFingerCommand(double direction) {
  impl_->finger_direction = std::clamp(direction, -1.0, 1.0);
}

void ParallelJawGripper::Track(int object) { impl_->tracked = object; }

void ParallelJawGripper::Step() {
  Impl& impl = *impl_;
  const GripperOptions& o = impl.options;

  // Hand servo: the wrench that brings the velocity to (target velocity + gain * pose error)
  // within the servo time constant, clamped to the force and torque limits.
  const Eigen::Isometry3d X_WG = HandPose();
  const Eigen::Vector3d v = FromBullet(impl.hand->getLinearVelocity());
  const Eigen::Vector3d w = FromBullet(impl.hand->getAngularVelocity());
  const Eigen::Vector3d position_error = impl.X_WG_target.translation() - X_WG.translation();
  const Eigen::Vector3d v_wanted =
      impl.v_W_target + ClampNorm(o.position_gain_per_s * position_error, 0.3);
  const Eigen::Vector3d force = ClampNorm(
      impl.carried_mass_kg * (v_wanted - v) / o.servo_time_constant_s, o.max_hand_force_n);
  const Eigen::AngleAxisd rotation_error(impl.X_WG_target.linear() * X_WG.linear().transpose());
  const Eigen::Vector3d w_wanted =
      ClampNorm(o.position_gain_per_s * rotation_error.angle() * rotation_error.axis(), 3.0);
  const Eigen::Matrix3d inertia_W =
      X_WG.linear() * impl.hand_inertia_G.asDiagonal() * X_WG.linear().transpose();
  const Eigen::Vector3d torque =
      ClampNorm(inertia_W * (w_wanted - w) / o.servo_time_constant_s, o.max_hand_torque_nm);
  impl.hand->applyCentralForce(ToBullet(force));
  impl.hand->applyTorque(ToBullet(torque));

  // Finger motors, coupled towards their mean position so they stay centred.
  const double position[2] = {impl.JointPosition(0), impl.JointPosition(1)};
  const double mean = 0.5 * (position[0] + position[1]);
  for (int i = 0; i < 2; ++i) {
    const double velocity =
        impl.finger_direction * o.finger_speed_mps + o.coupling_gain_per_s * (mean - position[i]);
    impl.joints[i]->setTargetLinMotorVelocity(
        std::clamp(velocity, -2.0 * o.finger_speed_mps, 2.0 * o.finger_speed_mps));
  }

  impl.world->Step(1);
  impl.ReadContacts();
}

Eigen::Isometry3d ParallelJawGripper::HandPose() const {
  return FromBullet(impl_->hand->getCenterOfMassTransform());
}

Eigen::Vector3d ParallelJawGripper::HandVelocity() const {
  return FromBullet(impl_->hand->getLinearVelocity());
}

double ParallelJawGripper::Opening() const {
  return impl_->JointPosition(0) + impl_->JointPosition(1);
}

double ParallelJawGripper::FingerSpeed() const {
  double speed = 0.0;
  const Eigen::Vector3d v_hand = HandVelocity();
  for (int i = 0; i < 2; ++i) {
    speed = std::max(speed, (FromBullet(impl_->fingers[i]->getLinearVelocity()) - v_hand).norm());
  }
  return speed;
}

const GripperContacts& ParallelJawGripper::contacts() const { return impl_->contacts; }

const GripperOptions& ParallelJawGripper::options() const { return impl_->options; }

}  // namespace meshgrasp::grasp
