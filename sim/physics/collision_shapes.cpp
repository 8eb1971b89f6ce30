#include "sim/physics/collision_shapes.h"

// The polyhedral features of hull shapes; the dynamics world lives in physics_world.cpp.
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "perception/core/error.h"
#include "sim/physics/convex_decomposition.h"
#include "sim/physics/convex_hull.h"
#include "sim/physics/mass_properties.h"

namespace meshgrasp::sim {
namespace {

// ---- CollisionShapeOptions::Fields lists every field --------------------------------------------
// An aggregate can be brace-initialised from at most as many values as it has fields; counting
// how many values of a type convertible to anything it accepts counts its fields.

struct AnyField {
  template <typename T>
  operator T() const;  // declared only: used in unevaluated contexts
};

template <size_t>
using AnyFieldAt = AnyField;

template <typename T, typename Indices, typename = void>
struct BraceInitializable : std::false_type {};

template <typename T, size_t... I>
struct BraceInitializable<T, std::index_sequence<I...>,
                          std::void_t<decltype(T{AnyFieldAt<I>{}...})>> : std::true_type {};

template <typename T, size_t N = 0>
constexpr size_t AggregateFieldCount() {
  if constexpr (BraceInitializable<T, std::make_index_sequence<N + 1>>::value) {
    return AggregateFieldCount<T, N + 1>();
  } else {
    return N;
  }
}

static_assert(std::is_aggregate_v<CollisionShapeOptions>);
static_assert(AggregateFieldCount<CollisionShapeOptions>() ==
                  std::tuple_size_v<decltype(CollisionShapeOptions().Fields())>,
              "CollisionShapeOptions::Fields() must list every field of the struct");

// ---- Building -----------------------------------------------------------------------------------

void ValidateOptions(const CollisionShapeOptions& options) {
  MESHGRASP_DEMAND(options.collision_margin_m > 0.0);
  MESHGRASP_DEMAND(options.max_concavity_m > 0.0 && options.voxel_size_m > 0.0);
  MESHGRASP_DEMAND(options.max_hull_vertices >= 8 && options.max_part_vertices >= 8);
  MESHGRASP_DEMAND(options.max_parts >= 1 && options.max_voxels >= 1000);
}

// The hull in B, reduced to the vertex cap. Without polyhedral contacts it is shrunk by the
// margin first and reduced after, so that the cap holds for what Bullet gets (shrinking splits
// every vertex where more than three faces meet).
ConvexPart MakePart(const std::vector<Eigen::Vector3d>& hull_vertices_O,
                    const Eigen::Isometry3d& X_BO, int max_vertices,
                    const CollisionShapeOptions& options) {
  std::vector<Eigen::Vector3d> vertices_B;
  for (const Eigen::Vector3d& p_O : hull_vertices_O) vertices_B.push_back(X_BO * p_O);
  ConvexPart part;
  if (options.polyhedral_contacts) {
    part.margin_m = options.collision_margin_m;
    part.surface_offset_m = 0.0;
    part.vertices_B = ReduceHullVertices(vertices_B, max_vertices, options.hull_tolerance_m);
    return part;
  }
  Hull shrunk;
  part.margin_m = ComputeHull(vertices_B, options.collision_margin_m, &shrunk);
  part.surface_offset_m = part.margin_m;
  part.vertices_B = ReduceHullVertices(shrunk.vertices, max_vertices, options.hull_tolerance_m);
  return part;
}

// An axis-aligned box mesh becomes Bullet's box, which keeps its margin inside its extents, so
// the surface stays exact. B is the box's centre with O's axes.
void MakeBox(const AxisAlignedBox& box, const CollisionShapeOptions& options,
             CollisionGeometry* geometry) {
  geometry->kind = CollisionShapeKind::kBox;
  geometry->X_OB.setIdentity();
  geometry->X_OB.translation() = box.Center();
  const Eigen::Vector3d size = box.Size();
  geometry->box_half_extents_m = 0.5 * size;
  geometry->box_margin_m =
      std::min(options.collision_margin_m, 0.25 * geometry->box_half_extents_m.minCoeff());
  geometry->unit_inertia_B = Eigen::Vector3d(size.y() * size.y() + size.z() * size.z(),
                                             size.x() * size.x() + size.z() * size.z(),
                                             size.x() * size.x() + size.y() * size.y()) /
                             12.0;
  geometry->parts_volume_m3 = box.Size().prod();
}

// The parts of the mesh's convex decomposition, in B.
void MakeDecomposition(const TriangleMesh& mesh, const Eigen::Isometry3d& X_BO,
                       const CollisionShapeOptions& options, CollisionGeometry* geometry) {
  geometry->kind = CollisionShapeKind::kConvexDecomposition;
  for (const DecompositionPart& part : DecomposeConvex(mesh, options)) {
    // Slivers under a cubic millimetre carry no contact worth the cost of a child shape.
    if (part.hull.volume_m3 < 1e-9) continue;
    geometry->parts.push_back(
        MakePart(part.hull.vertices, X_BO, options.max_part_vertices, options));
    geometry->parts_volume_m3 += part.hull.volume_m3;
    geometry->max_concavity_m = std::max(geometry->max_concavity_m, part.depth_m);
  }
  MESHGRASP_DEMAND(!geometry->parts.empty());
}

// Bullet's polyhedral features of each part, for every world to copy.
std::vector<std::shared_ptr<btConvexPolyhedron>> MakePolyhedra(
    const std::vector<ConvexPart>& parts) {
  std::vector<std::shared_ptr<btConvexPolyhedron>> polyhedra;
  for (const ConvexPart& part : parts) {
    btConvexHullShape shape(part.vertices_B.front().data(),
                            static_cast<int>(part.vertices_B.size()),
                            static_cast<int>(sizeof(Eigen::Vector3d)));
    shape.setMargin(part.margin_m);
    shape.initializePolyhedralFeatures();
    MESHGRASP_DEMAND(shape.getConvexPolyhedron() != nullptr);
    polyhedra.push_back(std::make_shared<btConvexPolyhedron>(*shape.getConvexPolyhedron()));
  }
  return polyhedra;
}

}  // namespace

CollisionGeometry BuildCollisionGeometry(const TriangleMesh& mesh,
                                         const CollisionShapeOptions& options) {
  ValidateOptions(options);
  const auto start = std::chrono::steady_clock::now();
  if (mesh.triangles.empty() || mesh.vertices_O.empty()) {
    throw InputError("", "mesh", "a collision shape needs a mesh with triangles");
  }
  const MeshMassProperties mass = ComputeMeshMassProperties(mesh);
  if (!(mass.volume_m3 > 0.0)) {
    throw InputError("", "mesh",
                     "a collision shape needs a closed, outward-oriented mesh; its volume is " +
                         std::to_string(mass.volume_m3) + " m^3");
  }
  const AxisAlignedBox box = ComputeBoundingBox(mesh);
  const Hull hull = MakeHull(mesh.vertices_O);

  CollisionGeometry geometry;
  geometry.polyhedral_contacts = options.polyhedral_contacts;
  geometry.mesh_volume_m3 = mass.volume_m3;
  geometry.hull_volume_m3 = hull.volume_m3;
  const double box_volume = box.Size().prod();
  const bool is_box =
      std::abs(hull.volume_m3 - box_volume) <= options.box_volume_tolerance * box_volume &&
      std::abs(mass.volume_m3 - box_volume) <= options.box_volume_tolerance * box_volume;
  if (is_box) {
    MakeBox(box, options, &geometry);
  } else {
    const PrincipalFrame frame = ComputePrincipalFrame(mass);
    geometry.X_OB = frame.X_OB;
    geometry.unit_inertia_B = frame.unit_inertia_B;
    const Eigen::Isometry3d X_BO = geometry.X_OB.inverse();
    if (mass.volume_m3 >= options.convex_volume_ratio * hull.volume_m3) {
      geometry.kind = CollisionShapeKind::kConvexHull;
      geometry.parts.push_back(MakePart(hull.vertices, X_BO, options.max_hull_vertices, options));
      geometry.parts_volume_m3 = hull.volume_m3;
    } else {
      MakeDecomposition(mesh, X_BO, options, &geometry);
    }
  }
  if (options.polyhedral_contacts) geometry.polyhedra = MakePolyhedra(geometry.parts);
  geometry.build_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return geometry;
}

}  // namespace meshgrasp::sim
