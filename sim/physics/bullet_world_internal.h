#pragma once
// Private to sim/ and grasp/: the Bullet state behind PhysicsWorld, so that grasp/'s
// implementation files can add a gripper (bodies, constraints) to the same dynamics world.
//
// Contacts: the table, boxes and every hull carry polyhedral features
// (btPolyhedralConvexShape::initializePolyhedralFeatures), so Bullet clips face against face and
// ignores margins between them: the hulls are the exact object surface. Give gripper shapes
// (pads, fingers: btBoxShape or btConvexHullShape) polyhedral features too; a shape without
// them (sphere, capsule) collides through GJK with margins and meets objects
// collision_margin_m early.
//
// Stepping: PhysicsWorld::Step does one stepSimulation(time_step_s, 0) per step; apply gripper
// forces or motor targets between steps (or in a btDiscreteDynamicsWorld internal tick callback).
//
// Precision: this header must be compiled with `pkg-config --cflags bullet-float64`
// (BT_USE_DOUBLE_PRECISION) and linked against the -float64 libraries; a float build of the same
// headers has different object layouts and corrupts memory.

#include <btBulletDynamicsCommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/physics/collision_shapes.h"
#include "sim/physics/physics_world.h"

#ifndef BT_USE_DOUBLE_PRECISION
#error "meshgrasp links Bullet's double-precision build: compile with bullet-float64's cflags"
#endif

namespace meshgrasp::sim {

inline btVector3 ToBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d FromBullet(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform ToBullet(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  return btTransform(
      btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      ToBullet(Eigen::Vector3d(X.translation())));
}

inline Eigen::Isometry3d FromBullet(const btTransform& X) {
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  const btMatrix3x3& R = X.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result.linear()(r, c) = R[r][c];
  }
  result.translation() = FromBullet(X.getOrigin());
  return result;
}

/// Collision filter groups, so grasp/ can keep e.g. finger links from colliding with each other
/// while still touching objects and the table.
enum CollisionGroup : int {
  kTableGroup = 1 << 0,
  kObjectGroup = 1 << 1,
  kGripperGroup = 1 << 2,
};

struct PhysicsWorld::Impl {
  /// One dynamic object: its Bullet body in frame B (centre of mass, principal axes) and the
  /// transform to the object frame O that the rest of meshgrasp speaks.
  struct Object {
    const ObjectModel* model = nullptr;
    std::shared_ptr<const CollisionGeometry> geometry;      // cached; shared between worlds
    std::vector<std::unique_ptr<btCollisionShape>> shapes;  // children first, the root last
    btCollisionShape* shape = nullptr;                      // the root, in `shapes`
    std::unique_ptr<btRigidBody> body;
    Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  };

  Impl(const TableDescription& table, const PhysicsOptions& options);
  /// Removes every constraint and collision object still in the world (grasp/'s too, which it
  /// then still owns), then frees what the Impl owns, in dependency order.
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  PhysicsOptions options;
  TableDescription table;
  CollisionGeometryCache* geometry_cache = nullptr;  // not owned; gives each object's geometry

  // Declared in construction order; destroyed in reverse, the world before its parts.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table_body;
  std::vector<Object> objects;

  /// Things grasp/ may hand over so that the world frees them after removing them from itself.
  std::vector<std::unique_ptr<btTypedConstraint>> owned_constraints;
  std::vector<std::unique_ptr<btRigidBody>> owned_bodies;
  std::vector<std::unique_ptr<btCollisionShape>> owned_shapes;

  std::int64_t step_count = 0;

  /// The body index of a collision object: objects 0.., the table -1, anything else -2.
  int BodyIndex(const btCollisionObject* object) const;
};

}  // namespace meshgrasp::sim
