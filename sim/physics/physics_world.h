#pragma once
// A Bullet world built from a scene description for one trial and thrown away afterwards
// (the model/state split: the scene is a plain value, this is its running state). Bullet stays
// inside sim/ and grasp/ implementation files; this header exposes only Eigen and project types.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "perception/model/object_model.h"

namespace meshgrasp::sim {

class CollisionGeometryCache;  // collision_geometry_cache.h

struct PhysicsOptions {
  double time_step_s = 1.0 / 240.0;   ///< fixed step
  double gravity_mps2 = 9.81;         ///< along -z of the world
  double collision_margin_m = 0.001;  ///< Bullet's 4 cm default is half a cup
  int solver_iterations = 50;
  /// Bullet's rolling friction of the objects (m: a lever arm, times the other body's friction).
  /// Round objects on their side are polygons to Bullet and rock from facet to facet without it;
  /// 0.5 mm is a can's rolling resistance on a soft tablecloth.
  double rolling_friction_m = 0.0005;
  /// Settling: at rest when every object's linear speed is under this (and angular speed under
  /// settle_angular_speed_radps) for settle_hold_s.
  double settle_speed_mps = 0.01;
  double settle_angular_speed_radps = 0.1;
  double settle_hold_s = 0.1;
  double max_settle_time_s = 6.0;

  /// Throws InputError naming the field for a non-positive step, margin, or iteration count, and
  /// for any other value out of range (negative, not finite).
  void Validate() const;
};

/// A static table whose top face is the world plane z = table_top_z_m.
struct TableDescription {
  Eigen::Vector2d size_m = {1.2, 0.8};  ///< x, y extent of the top, centred on the origin
  double thickness_m = 0.04;
  double top_z_m = 0.0;
  double friction = 0.6;
};

/// How an object's collision geometry was made.
enum class CollisionShapeKind { kBox, kConvexHull, kConvexDecomposition };

class PhysicsWorld {
 public:
  /// An empty world: the table alone. Each object's collision geometry comes from
  /// `geometry_cache` (built there once per mesh and shared between worlds), which must outlive
  /// the world.
  PhysicsWorld(const TableDescription& table, const PhysicsOptions& options,
               CollisionGeometryCache* geometry_cache);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Adds a dynamic body for `model` (mass, friction from its annotation) at pose X_WO. The model
  /// must outlive the world. Returns the body index (0, 1, ...).
  int AddObject(const ObjectModel& model, const Eigen::Isometry3d& X_WO);

  /// Builds `model`'s collision geometry into `geometry_cache` as AddObject under `options` would,
  /// ahead of the first world that needs it (a run's warm-up). Throws AddObject's InputError.
  static void PrepareGeometry(const ObjectModel& model, const PhysicsOptions& options,
                              CollisionGeometryCache* geometry_cache);

  /// Advances the world by `steps` fixed steps.
  void Step(int steps = 1);

  int object_count() const;
  Eigen::Isometry3d Pose(int body) const;        ///< X_WO of the body's object frame
  Eigen::Vector3d CenterOfMass(int body) const;  ///< p_W of the body's centre of mass
  double LinearSpeed(int body) const;            ///< m/s
  double AngularSpeed(int body) const;           ///< rad/s
  CollisionShapeKind ShapeKind(int body) const;
  int ConvexPartCount(int body) const;
  /// Deepest penetration (m, >= 0) among the contact points between `body_a` and `body_b`
  /// (an object index, or -1 for the table) found by the last step's collision detection; 0
  /// when they do not touch. Reads the contact cache only, so calling it changes nothing.
  double MaxPenetration(int body_a, int body_b) const;
  double time_s() const;
  const PhysicsOptions& options() const;

  /// Opaque access for grasp/'s implementation files, which add the gripper to the same world.
  struct Impl;
  Impl& impl();

 private:
  std::unique_ptr<Impl> impl_;
};

struct SettleReport {
  bool settled = false;  ///< false when max_settle_time_s ran out first
  double time_s = 0.0;   ///< simulated time spent
  int steps = 0;
  double max_linear_speed_mps = 0.0;  ///< at the end
};

/// Steps until every object is at rest (see PhysicsOptions) or the time limit runs out.
SettleReport SettleObjects(PhysicsWorld* world);

}  // namespace meshgrasp::sim
