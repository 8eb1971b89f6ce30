// Collision geometry fit for grasping, on the five built-in objects: boxes as boxes, convex
// objects as hulls, the cup, the teapot and the bottle as convex decompositions with the cup's
// cavity and handle hole left open; the body frame from the mass properties; the cache that
// shares one geometry per mesh and options.
#include "sim/physics/collision_shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "perception/model/object_library.h"
#include "sim/physics/collision_geometry_cache.h"
#include "sim/physics/convex_hull.h"
#include "sim/physics/mass_properties.h"
#include "sim/physics/physics_world.h"
#include "tests/support/object_poses.h"
#include "tools/objectgen/objects.h"

namespace meshgrasp::sim {
namespace {

// One cache for the file, so that each library object's decomposition is built once.
CollisionGeometryCache& Geometry() {
  static CollisionGeometryCache* cache = new CollisionGeometryCache();
  return *cache;
}

using testing::Above;
using testing::MinZ;
using testing::Object;
using testing::Objects;

// Whether p_O lies inside part `part` (its margin-inflated hull), by the hull's face planes.
double OutsideDistance(const CollisionGeometry& geometry, int part, const Eigen::Vector3d& p_O,
                       const std::vector<Eigen::Vector4d>& planes) {
  const Eigen::Vector3d p_B = geometry.X_OB.inverse() * p_O;
  double outside = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& plane : planes) {
    outside = std::max(outside, plane.head<3>().dot(p_B) - plane[3]);
  }
  return outside - geometry.parts[part].surface_offset_m;
}

// ------------------------------------------------------------------------------------------
// Geometry.

TEST(CollisionGeometryTest, ShapeKindsFitTheObjects) {
  PhysicsWorld world{TableDescription(), PhysicsOptions(), &Geometry()};
  std::map<std::string, int> body;
  for (const ObjectModel& object : Objects()) {
    body[object.name] =
        world.AddObject(object, Above(object, Eigen::Matrix3d::Identity(), {0, 0}, 0.5));
  }
  EXPECT_EQ(world.ShapeKind(body["box"]), CollisionShapeKind::kBox);
  EXPECT_EQ(world.ConvexPartCount(body["box"]), 1);
  EXPECT_EQ(world.ShapeKind(body["can"]), CollisionShapeKind::kConvexHull);
  EXPECT_EQ(world.ConvexPartCount(body["can"]), 1);
  // The bottle's neck is narrower than its hull there, and grasps close on it.
  for (const char* name : {"cup", "teapot", "bottle"}) {
    EXPECT_EQ(world.ShapeKind(body[name]), CollisionShapeKind::kConvexDecomposition) << name;
    EXPECT_GT(world.ConvexPartCount(body[name]), 1) << name;
    EXPECT_LE(world.ConvexPartCount(body[name]), CollisionShapeOptions().max_parts) << name;
  }
  for (const ObjectModel& object : Objects()) {
    const auto geometry = Geometry().Get(object.mesh, CollisionShapeOptions());
    std::cout << object.name << ": kind " << static_cast<int>(geometry->kind) << ", "
              << geometry->parts.size() << " parts, built in " << geometry->build_time_s
              << " s, worst gap " << 1e3 * geometry->max_concavity_m << " mm\n";
  }
}

// Every convex part inside the real surface plus its margin, and the surface covered: the
// collision shape is the object, to within a millimetre, for the gripper's pads.
TEST(CollisionGeometryTest, PartsCoverTheSurfaceWithinAMillimetre) {
  for (const ObjectModel& object : Objects()) {
    const auto geometry = Geometry().Get(object.mesh, CollisionShapeOptions());
    if (geometry->kind == CollisionShapeKind::kBox) continue;  // exact by construction
    std::vector<std::vector<Eigen::Vector4d>> planes;
    for (const ConvexPart& part : geometry->parts)
      planes.push_back(ConvexHullPlanes(part.vertices_B));
    double worst = 0.0;
    for (const SurfaceSample& sample : SampleSurfaceUniform(object.mesh, 5000, 7)) {
      double nearest = std::numeric_limits<double>::infinity();
      for (size_t part = 0; part < planes.size(); ++part) {
        nearest = std::min(
            nearest, OutsideDistance(*geometry, static_cast<int>(part), sample.p_O, planes[part]));
      }
      worst = std::max(worst, nearest);
    }
    EXPECT_LT(worst, 0.001) << object.name;
  }
}

TEST(CollisionGeometryTest, CupCavityAndHandleHoleStayOpen) {
  const objectgen::CupParams cup;
  const auto geometry = Geometry().Get(Object("cup").mesh, CollisionShapeOptions());
  std::vector<Eigen::Vector3d> empty_O;
  // The cavity, from just above the floor to the rim, on the axis and halfway to the wall.
  for (double z = cup.bottom_m + 0.003; z < cup.height_m; z += 0.005) {
    empty_O.emplace_back(0.0, 0.0, z);
    empty_O.emplace_back(-0.5 * cup.outer_radius_bottom_m, 0.0, z);
    empty_O.emplace_back(0.0, 0.5 * cup.outer_radius_bottom_m, z);
  }
  // The handle's hole: midway between the wall and the handle's inner side.
  const double wall_x =
      cup.outer_radius_bottom_m +
      (cup.outer_radius_top_m - cup.outer_radius_bottom_m) * cup.handle_center_z_m / cup.height_m;
  const double handle_inner_x = wall_x + cup.handle_outreach_m - cup.handle_tube_radius_m;
  empty_O.emplace_back(0.5 * (wall_x + handle_inner_x), 0.0, cup.handle_center_z_m);
  for (size_t part = 0; part < geometry->parts.size(); ++part) {
    const auto planes = ConvexHullPlanes(geometry->parts[part].vertices_B);
    for (const Eigen::Vector3d& p_O : empty_O) {
      EXPECT_GT(OutsideDistance(*geometry, static_cast<int>(part), p_O, planes), 0.001)
          << "part " << part << " fills (" << p_O.transpose() << ")";
    }
  }
}

TEST(CollisionGeometryTest, BodyFrameIsAtTheMeshCentreOfMass) {
  for (const ObjectModel& object : Objects()) {
    const auto geometry = Geometry().Get(object.mesh, CollisionShapeOptions());
    const MeshMassProperties mass = ComputeMeshMassProperties(object.mesh);
    EXPECT_LT((geometry->X_OB.translation() - mass.p_OC).norm(), 1e-6) << object.name;
    // Principal moments per kg: positive, and obeying the triangle inequality.
    const Eigen::Vector3d& I = geometry->unit_inertia_B;
    EXPECT_GT(I.minCoeff(), 0.0) << object.name;
    EXPECT_LE(I.maxCoeff(), I.sum() - I.maxCoeff() + 1e-12) << object.name;
    // Rotation of the inertia tensor into B diagonalises it.
    const Eigen::Matrix3d R_OB = geometry->X_OB.linear();
    const Eigen::Matrix3d I_B = R_OB.transpose() * mass.unit_inertia_O * R_OB;
    if (geometry->kind != CollisionShapeKind::kBox) {
      EXPECT_LT((I_B - Eigen::Matrix3d(I.asDiagonal())).norm(), 1e-9 * I.norm()) << object.name;
    }
  }
}

TEST(MassPropertiesTest, BoxIsAnalytic) {
  const TriangleMesh& box = Object("box").mesh;
  const MeshMassProperties mass = ComputeMeshMassProperties(box);
  const AxisAlignedBox bounds = ComputeBoundingBox(box);
  const Eigen::Vector3d size = bounds.Size();
  EXPECT_NEAR(mass.volume_m3, size.prod(), 1e-9);
  EXPECT_LT((mass.p_OC - bounds.Center()).norm(), 1e-9);
  EXPECT_NEAR(mass.unit_inertia_O(0, 0), (size.y() * size.y() + size.z() * size.z()) / 12, 1e-9);
  EXPECT_NEAR(mass.unit_inertia_O(2, 2), (size.x() * size.x() + size.y() * size.y()) / 12, 1e-9);
  EXPECT_NEAR(mass.unit_inertia_O(0, 1), 0.0, 1e-9);
}

// ------------------------------------------------------------------------------------------
// The cache.

TEST(CollisionGeometryCacheTest, CacheSharesOneGeometryPerMeshAcrossThreads) {
  // A cup moved by a millimetre: not in the cache yet, so the threads race to build it.
  TriangleMesh mesh = Object("cup").mesh;
  for (Eigen::Vector3d& p_O : mesh.vertices_O) p_O.x() += 0.001;
  std::vector<std::shared_ptr<const CollisionGeometry>> results(4);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < results.size(); ++t) {
    threads.emplace_back([&, t] { results[t] = Geometry().Get(mesh, CollisionShapeOptions()); });
  }
  for (std::thread& thread : threads) thread.join();
  for (const auto& result : results) EXPECT_EQ(result.get(), results.front().get());
  // A different margin is a different geometry; a copy of the mesh is the same one.
  CollisionShapeOptions other;
  other.collision_margin_m = 0.002;
  EXPECT_NE(Geometry().Get(Object("can").mesh, other).get(),
            Geometry().Get(Object("can").mesh, CollisionShapeOptions()).get());
  const TriangleMesh copy = mesh;
  EXPECT_EQ(Geometry().Get(copy, CollisionShapeOptions()).get(), results.front().get());
  EXPECT_NE(Geometry().Get(Object("cup").mesh, CollisionShapeOptions()).get(),
            results.front().get());
}

TEST(CollisionGeometryCacheTest, CacheForgetsTheLeastRecentlyUsed) {
  const auto cup = Geometry().Get(Object("cup").mesh, CollisionShapeOptions());
  const auto box = [](int k) {
    TriangleMesh mesh = Object("box").mesh;
    for (Eigen::Vector3d& p_O : mesh.vertices_O) p_O.x() *= 1.0 + 0.001 * (k + 1);
    return mesh;
  };
  std::vector<std::shared_ptr<const CollisionGeometry>> boxes;
  for (int k = 0; k < 100; ++k) {
    boxes.push_back(Geometry().Get(box(k), CollisionShapeOptions()));
    if (k % 10 == 0) {  // the library objects in use all along stay cached
      EXPECT_EQ(Geometry().Get(Object("cup").mesh, CollisionShapeOptions()).get(), cup.get());
      for (const ObjectModel& object : Objects()) {
        Geometry().Get(object.mesh, CollisionShapeOptions());
      }
    }
  }
  EXPECT_EQ(Geometry().Get(box(99), CollisionShapeOptions()).get(), boxes[99].get());
  EXPECT_NE(Geometry().Get(box(0), CollisionShapeOptions()).get(), boxes[0].get());
  EXPECT_EQ(boxes[0]->kind, CollisionShapeKind::kBox);  // still alive for its holder
  EXPECT_LE(Geometry().size(), Geometry().capacity());
}

TEST(CollisionGeometryCacheTest, RebuildingGivesBitIdenticalGeometry) {
  const TriangleMesh& mesh = Object("cup").mesh;
  const auto cached = Geometry().Get(mesh, CollisionShapeOptions());
  const CollisionGeometry rebuilt = BuildCollisionGeometry(mesh, CollisionShapeOptions());
  ASSERT_EQ(rebuilt.parts.size(), cached->parts.size());
  for (size_t part = 0; part < rebuilt.parts.size(); ++part) {
    EXPECT_EQ(rebuilt.parts[part].vertices_B, cached->parts[part].vertices_B) << "part " << part;
    EXPECT_EQ(rebuilt.parts[part].margin_m, cached->parts[part].margin_m);
  }
  EXPECT_TRUE(rebuilt.X_OB.isApprox(cached->X_OB, 0.0));
}

TEST(CollisionGeometryCacheTest, EveryOptionIsPartOfTheKey) {
  // One change per field of CollisionShapeOptions::Fields() (collision_shapes.cpp checks that
  // it lists every field), on the box, which is cheap to build whatever the options.
  const std::vector<std::function<void(CollisionShapeOptions*)>> changes = {
      [](CollisionShapeOptions* o) { o->collision_margin_m = 0.002; },
      [](CollisionShapeOptions* o) { o->polyhedral_contacts = false; },
      [](CollisionShapeOptions* o) { o->convex_volume_ratio = 0.9; },
      [](CollisionShapeOptions* o) { o->box_volume_tolerance = 0.02; },
      [](CollisionShapeOptions* o) { o->hull_tolerance_m = 0.0005; },
      [](CollisionShapeOptions* o) { o->max_hull_vertices = 128; },
      [](CollisionShapeOptions* o) { o->max_part_vertices = 128; },
      [](CollisionShapeOptions* o) { o->max_concavity_m = 0.003; },
      [](CollisionShapeOptions* o) { o->max_parts = 32; },
      [](CollisionShapeOptions* o) { o->voxel_size_m = 0.002; },
      [](CollisionShapeOptions* o) { o->max_voxels = 1000000; },
  };
  ASSERT_EQ(changes.size(), std::tuple_size_v<decltype(CollisionShapeOptions().Fields())>);
  const TriangleMesh& box = Object("box").mesh;
  CollisionGeometryCache cache;
  const CollisionShapeOptions defaults;
  const auto base = cache.Get(box, defaults);
  for (size_t c = 0; c < changes.size(); ++c) {
    CollisionShapeOptions options;
    changes[c](&options);
    EXPECT_FALSE(options == defaults) << "field " << c;
    EXPECT_NE(cache.Get(box, options).get(), base.get()) << "field " << c;
  }
  EXPECT_EQ(cache.Get(box, defaults).get(), base.get());
  EXPECT_EQ(cache.size(), changes.size() + 1);
  // Caches are separate objects: another one builds its own.
  CollisionGeometryCache other;
  EXPECT_NE(other.Get(box, defaults).get(), base.get());
}

}  // namespace
}  // namespace meshgrasp::sim
