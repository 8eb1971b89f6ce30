#pragma once
// Private to sim/ (and grasp/, tests): the collision geometry of an object mesh as plain Eigen
// data, made once per mesh and cached, from which each PhysicsWorld builds its Bullet shapes.
//
// Frames: O is the mesh's object frame; B is the rigid body's frame, whose origin is the mesh's
// centre of mass and whose axes are principal axes of inertia (Bullet wants a diagonal inertia
// tensor in the body frame). All part vertices are stored in B so that the Bullet shapes need no
// child transforms.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "perception/model/triangle_mesh.h"
#include "sim/physics/physics_world.h"

// Bullet's contact polyhedron, made here once per part; only the .cpp files see its definition.
class btConvexPolyhedron;

namespace meshgrasp::sim {

struct CollisionShapeOptions {
  /// Bullet's collision margin. With polyhedral contacts Bullet touches the exact hulls and the
  /// margin only steadies GJK; without, hull parts are shrunk by it so that margin-inflated
  /// shapes reproduce the mesh surface instead of floating `margin` above it.
  double collision_margin_m = 0.001;
  /// Contacts between hulls by Bullet's polyhedral clipping (a whole face contact per step)
  /// rather than one GJK point per step. See physics_world.cpp for why.
  bool polyhedral_contacts = true;
  /// A mesh whose volume is at least this fraction of its convex hull's volume is simulated as
  /// its hull. The can is convex; the bottle (at 0.899) is not: its hull fills the space between
  /// shoulder and cap, where a neck grasp closes the fingers, so it is decomposed too (a neck
  /// grasp on the hull measured 0 of 4 lifts); the teapot is at 0.80 and the cup at 0.25.
  double convex_volume_ratio = 0.95;
  /// An axis-aligned box: hull volume and mesh volume within this fraction of the bbox volume.
  double box_volume_tolerance = 0.01;
  /// Hull simplification: greedy vertex selection stops when every dropped hull vertex is
  /// within `hull_tolerance_m` of the kept hull, or at the vertex cap.
  double hull_tolerance_m = 0.0003;
  int max_hull_vertices = 256;  ///< a single-hull object
  int max_part_vertices = 256;  ///< each part of a decomposition
  /// Decomposition: a part is final when its hull adds no empty space deeper than this (the gap
  /// between the part's hull and the real surface, i.e. how far a finger would be held off).
  double max_concavity_m = 0.002;
  int max_parts = 64;
  /// Voxel grid of the concavity estimate: fine enough for the cup's 4 mm wall, coarsened so that
  /// the grid has at most max_voxels cells.
  double voxel_size_m = 0.001;
  int max_voxels = 3000000;
};

/// Mass properties of a closed mesh of uniform density, by the divergence theorem.
struct MeshMassProperties {
  double volume_m3 = 0.0;
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();  ///< centre of mass in O
  /// Inertia about the centre of mass, axes of O, per kg of mass (m^2).
  Eigen::Matrix3d unit_inertia_O = Eigen::Matrix3d::Zero();
};
/// Requires a closed, outward-oriented mesh (positive volume).
MeshMassProperties ComputeMeshMassProperties(const TriangleMesh& mesh);

struct ConvexPart {
  std::vector<Eigen::Vector3d> vertices_B;  ///< hull vertices (shrunk by `surface_offset_m`)
  double margin_m = 0.0;  ///< Bullet margin (shrunk hulls: less than the option for thin parts)
  /// How far Bullet's contact surface lies outside the hull of vertices_B: 0 with polyhedral
  /// contacts (the hull is the surface), margin_m without (the hull was shrunk by it).
  double surface_offset_m = 0.0;
};

struct CollisionGeometry {
  CollisionShapeKind kind = CollisionShapeKind::kConvexHull;
  bool polyhedral_contacts = true;  ///< the option it was made with
  Eigen::Isometry3d X_OB = Eigen::Isometry3d::Identity();
  /// Principal moments of inertia about B's axes, per kg (m^2).
  Eigen::Vector3d unit_inertia_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half_extents_m = Eigen::Vector3d::Zero();  ///< kBox only, centred on B
  double box_margin_m = 0.0;                                     ///< kBox only
  std::vector<ConvexPart> parts;  ///< kConvexHull: one; kConvexDecomposition: several
  /// With polyhedral contacts: Bullet's face/edge features of each part, which every world
  /// copies into its shapes (computing them per world cost ~30 ms for the five objects).
  /// Never modified after the geometry is built.
  std::vector<std::shared_ptr<btConvexPolyhedron>> polyhedra;
  double mesh_volume_m3 = 0.0;
  double hull_volume_m3 = 0.0;   ///< convex hull of the whole mesh
  double parts_volume_m3 = 0.0;  ///< sum of the parts' unshrunk hull volumes
  double max_concavity_m = 0.0;  ///< decomposition: worst estimated gap left
  double build_time_s = 0.0;     ///< wall time it took to make this geometry
};

/// Makes the collision geometry of `mesh` (no cache). Deterministic: the same mesh and options
/// give bit-identical geometry. Throws InputError for a mesh with no volume.
CollisionGeometry BuildCollisionGeometry(const TriangleMesh& mesh,
                                         const CollisionShapeOptions& options);

/// BuildCollisionGeometry through a process-wide cache keyed by the mesh's content and the
/// options. Thread-safe; concurrent requests for the same mesh build it once. The cache keeps
/// the 64 most recently used meshes (scenes make fresh distractor meshes every trial).
std::shared_ptr<const CollisionGeometry> GetCollisionGeometry(const TriangleMesh& mesh,
                                                              const CollisionShapeOptions& options);

/// Empties the cache (for benchmarks of the uncached path, and tests).
void ClearCollisionGeometryCache();

/// Outward face planes (n, d) with n·x <= d inside, of the convex hull of `points`; empty when
/// the points span no volume. For tests and diagnostics.
std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points);

}  // namespace meshgrasp::sim
