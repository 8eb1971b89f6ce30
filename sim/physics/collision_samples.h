#pragma once
// Points filling the collision shape a PhysicsWorld gives a mesh: what a finger touches in the
// simulation. The shape (a box, the convex hull or a convex decomposition, collision_shapes.h) can
// reach beyond the mesh where a convex part bridges a concavity, so a grasp that clears the mesh
// can still be blocked in the simulation; tools that plan against the mesh check these too.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "perception/model/triangle_mesh.h"
#include "sim/physics/physics_world.h"

namespace meshgrasp::sim {

struct CollisionVolumeSamples {
  std::vector<Eigen::Vector3d> points_O;  ///< in the mesh's frame O
  CollisionShapeKind kind = CollisionShapeKind::kConvexHull;
  int parts = 0;
  double build_seconds = 0.0;  ///< the geometry's build time (the decomposition, mostly)
};

/// About `count` points drawn uniformly (by rejection, from a generator seeded with `seed`) in
/// the volume of each convex part of the collision geometry PhysicsWorld builds for `mesh` under
/// `physics`' margin, each part getting a share by its volume; its hull vertices added. Throws
/// InputError for a mesh with no volume.
CollisionVolumeSamples SampleCollisionVolume(const TriangleMesh& mesh, int count,
                                             std::uint64_t seed,
                                             const PhysicsOptions& physics = {});

}  // namespace meshgrasp::sim
