#pragma once
// Internal to sim/physics (and its tests): the collision geometry of an object mesh, made once per
// mesh (see collision_geometry_cache.h), from which each PhysicsWorld builds its Bullet shapes:
// a box, one convex hull, or the parts of a convex decomposition, chosen by the mesh's shape.
//
// Frames: O is the mesh's object frame; B is the rigid body's frame (mass_properties.h): the
// mesh's centre of mass and principal axes of inertia. All part vertices are stored in B so that
// the Bullet shapes need no child transforms.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <tuple>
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
  /// its hull. The can is convex; the bottle is not: its hull fills the space between shoulder
  /// and cap, where a neck grasp closes the fingers, so it is decomposed too.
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

  /// Every field, in one list that equality and the geometry cache's hash both read, so that
  /// options differing in any field never share a geometry. A field added above must be added
  /// here too; collision_shapes.cpp checks at compile time that the counts agree.
  auto Fields() const {
    return std::tie(collision_margin_m, polyhedral_contacts, convex_volume_ratio,
                    box_volume_tolerance, hull_tolerance_m, max_hull_vertices, max_part_vertices,
                    max_concavity_m, max_parts, voxel_size_m, max_voxels);
  }
  bool operator==(const CollisionShapeOptions& other) const { return Fields() == other.Fields(); }
  bool operator!=(const CollisionShapeOptions& other) const { return !(*this == other); }
};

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
  /// With polyhedral contacts: Bullet's face/edge features of each part, computed once here and
  /// copied by every world into its shapes. Never modified after the geometry is built.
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

}  // namespace meshgrasp::sim
