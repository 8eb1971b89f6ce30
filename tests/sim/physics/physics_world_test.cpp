// The Bullet world on the five built-in objects: options and table validated, objects without
// mass or volume refused, drops that settle on the table, determinism. Their collision geometry
// is collision_shapes_test's.
#include "sim/physics/physics_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "sim/physics/collision_geometry_cache.h"
#include "tests/support/object_poses.h"
#include "tools/objectgen/objects.h"

namespace meshgrasp::sim {
namespace {

constexpr double kTolerance = 0.002;  // the testbed's penetration and contact tolerance, m

// One cache for the file, so that each library object's decomposition is built once.
CollisionGeometryCache* Geometry() {
  static CollisionGeometryCache* cache = new CollisionGeometryCache();
  return cache;
}

using testing::Above;
using testing::MinZ;
using testing::Object;
using testing::Objects;

double AngleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// A UV sphere, closed and outward-oriented, base on z = 0 (its centre at z = radius).
ObjectModel Sphere(double radius_m, double mass_kg) {
  ObjectModel sphere;
  sphere.name = "sphere";
  sphere.mass_kg = mass_kg;
  sphere.friction = 0.5;
  const int rings = 12, segments = 24;
  TriangleMesh& mesh = sphere.mesh;
  mesh.vertices_O.emplace_back(0.0, 0.0, 0.0);
  for (int r = 1; r < rings; ++r) {
    const double polar = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double azimuth = 2.0 * M_PI * s / segments;
      mesh.vertices_O.emplace_back(radius_m * std::sin(polar) * std::cos(azimuth),
                                   radius_m * std::sin(polar) * std::sin(azimuth),
                                   radius_m * (1.0 - std::cos(polar)));
    }
  }
  mesh.vertices_O.emplace_back(0.0, 0.0, 2.0 * radius_m);
  const int top = static_cast<int>(mesh.vertices_O.size()) - 1;
  const auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) mesh.triangles.emplace_back(0, ring(1, s + 1), ring(1, s));
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.emplace_back(ring(r, s), ring(r, s + 1), ring(r + 1, s + 1));
      mesh.triangles.emplace_back(ring(r, s), ring(r + 1, s + 1), ring(r + 1, s));
    }
  }
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.emplace_back(top, ring(rings - 1, s), ring(rings - 1, s + 1));
  }
  return sphere;
}

// ------------------------------------------------------------------------------------------
// Options.

TEST(PhysicsOptionsTest, DefaultsAreValid) { EXPECT_NO_THROW(PhysicsOptions().Validate()); }

TEST(PhysicsOptionsTest, BadValuesNameTheirField) {
  const auto expect_field = [](PhysicsOptions options, const std::string& field) {
    try {
      options.Validate();
      ADD_FAILURE() << field << " was accepted";
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field);
      EXPECT_EQ(error.file(), "");
    }
  };
  PhysicsOptions options;
  options.time_step_s = 0.0;
  expect_field(options, "PhysicsOptions.time_step_s");
  options = PhysicsOptions();
  options.time_step_s = std::nan("");
  expect_field(options, "PhysicsOptions.time_step_s");
  options = PhysicsOptions();
  options.collision_margin_m = -0.001;
  expect_field(options, "PhysicsOptions.collision_margin_m");
  options = PhysicsOptions();
  options.collision_margin_m = 0.04;  // Bullet's default: half a cup
  expect_field(options, "PhysicsOptions.collision_margin_m");
  options = PhysicsOptions();
  options.solver_iterations = 0;
  expect_field(options, "PhysicsOptions.solver_iterations");
  options = PhysicsOptions();
  options.rolling_friction_m = -0.001;
  expect_field(options, "PhysicsOptions.rolling_friction_m");
  options = PhysicsOptions();
  options.gravity_mps2 = std::numeric_limits<double>::infinity();
  expect_field(options, "PhysicsOptions.gravity_mps2");
  options = PhysicsOptions();
  options.settle_speed_mps = 0.0;
  expect_field(options, "PhysicsOptions.settle_speed_mps");
  options = PhysicsOptions();
  options.settle_angular_speed_radps = -1.0;
  expect_field(options, "PhysicsOptions.settle_angular_speed_radps");
  options = PhysicsOptions();
  options.settle_hold_s = -0.1;
  expect_field(options, "PhysicsOptions.settle_hold_s");
  options = PhysicsOptions();
  options.max_settle_time_s = -1.0;
  expect_field(options, "PhysicsOptions.max_settle_time_s");
}

TEST(PhysicsWorldTest, ConstructorValidatesOptionsAndTable) {
  PhysicsOptions options;
  options.time_step_s = -1.0;
  EXPECT_THROW(PhysicsWorld(TableDescription(), options, Geometry()), InputError);
  TableDescription table;
  table.thickness_m = 0.0;
  try {
    PhysicsWorld world{table, PhysicsOptions(), Geometry()};
    ADD_FAILURE() << "a table without thickness was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "TableDescription.thickness_m");
  }
}

TEST(PhysicsWorldTest, ObjectWithoutMassIsRefused) {
  ObjectModel model = Object("can");
  model.mass_kg = 0.0;
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  try {
    world.AddObject(model, Eigen::Isometry3d::Identity());
    ADD_FAILURE() << "a massless object was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "mass_kg");
  }
  EXPECT_EQ(world.object_count(), 0);
}

TEST(PhysicsWorldTest, ObjectWithoutVolumeIsRefused) {
  ObjectModel flat = Object("box");
  for (Eigen::Vector3d& p_O : flat.mesh.vertices_O) p_O.z() = 0.0;
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  try {
    world.AddObject(flat, Eigen::Isometry3d::Identity());
    ADD_FAILURE() << "a flat object was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "mesh");
  }
}

// ------------------------------------------------------------------------------------------
// Settling.

struct Rest {
  SettleReport report;
  Eigen::Isometry3d X_WO;
};

Rest Drop(const ObjectModel& model, const Eigen::Matrix3d& R_WO) {
  const TableDescription table;
  PhysicsWorld world{table, PhysicsOptions(), Geometry()};
  world.AddObject(model, Above(model, R_WO, {0.0, 0.0}, 0.05, table.top_z_m));
  Rest rest;
  rest.report = SettleObjects(&world);
  rest.X_WO = world.Pose(0);
  std::cout << model.name << ": settled " << rest.report.settled << " after " << rest.report.time_s
            << " s simulated (" << rest.report.steps << " steps)\n";
  return rest;
}

void ExpectOnTable(const ObjectModel& model, const Eigen::Isometry3d& X_WO) {
  const TableDescription table;
  const double min_z = MinZ(model, X_WO) - table.top_z_m;
  EXPECT_GE(min_z, -kTolerance) << model.name << " sinks into the table";
  EXPECT_LE(min_z, kTolerance) << model.name << " does not touch the table";
  EXPECT_LT(std::abs(X_WO.translation().x()), 0.5 * table.size_m.x()) << model.name;
  EXPECT_LT(std::abs(X_WO.translation().y()), 0.5 * table.size_m.y()) << model.name;
}

class UprightDropTest : public ::testing::TestWithParam<std::string> {};

TEST_P(UprightDropTest, SettlesUprightOnTheTable) {
  const ObjectModel& model = Object(GetParam());
  const Rest rest = Drop(model, Eigen::Matrix3d::Identity());
  EXPECT_TRUE(rest.report.settled);
  EXPECT_LT(rest.report.max_linear_speed_mps, PhysicsOptions().settle_speed_mps);
  ExpectOnTable(model, rest.X_WO);
  // The teapot rocks on its slightly domed bottom: a degree or two.
  EXPECT_LT(AngleDegrees(rest.X_WO.linear().col(2), Eigen::Vector3d::UnitZ()), 3.0);
  EXPECT_LT(rest.X_WO.translation().head<2>().norm(), 0.01) << "it slid";
}

INSTANTIATE_TEST_SUITE_P(FiveObjects, UprightDropTest,
                         ::testing::Values("cup", "can", "teapot", "box", "bottle"));

class SideDropTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SideDropTest, SettlesLyingOnItsSide) {
  const ObjectModel& model = Object(GetParam());
  // Long axis (z) horizontal; the box lies on a large face (its x axis up).
  const Eigen::Matrix3d R_WO =
      (GetParam() == "box" ? Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())
                           : Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Rest rest = Drop(model, R_WO);
  EXPECT_TRUE(rest.report.settled);
  ExpectOnTable(model, rest.X_WO);
  EXPECT_LT(std::abs(rest.X_WO.linear().col(2).z()), std::sin(3.0 * M_PI / 180.0))
      << "its axis is no longer horizontal";
  EXPECT_LT(rest.X_WO.translation().head<2>().norm(), 0.02) << "it rolled away";
}

INSTANTIATE_TEST_SUITE_P(LongObjects, SideDropTest, ::testing::Values("can", "bottle", "box"));

// The five side by side with a centimetre between them, tilted so that some fall against their
// neighbours.
std::vector<Eigen::Isometry3d> CrowdedScene() {
  std::vector<Eigen::Isometry3d> poses;
  double x = -0.25;
  int k = 0;
  for (const ObjectModel& object : Objects()) {
    const Eigen::Matrix3d R_WO =
        (Eigen::AngleAxisd(0.4 * k, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(k % 2 == 0 ? 0.15 : -0.15, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    Eigen::Isometry3d X_WO = Above(object, R_WO, {0.0, 0.0}, 0.05);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& p_O : object.mesh.vertices_O) {
      lo = std::min(lo, (X_WO * p_O).x());
      hi = std::max(hi, (X_WO * p_O).x());
    }
    X_WO.translation().x() += x - lo;
    x += (hi - lo) + 0.01;
    poses.push_back(X_WO);
    ++k;
  }
  return poses;
}

TEST(PhysicsWorldTest, FiveObjectsTogetherSettleWithoutOverlapping) {
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  const std::vector<Eigen::Isometry3d> poses = CrowdedScene();
  for (size_t i = 0; i < Objects().size(); ++i) world.AddObject(Objects()[i], poses[i]);
  const SettleReport report = SettleObjects(&world);
  std::cout << "five objects: settled " << report.settled << " after " << report.time_s
            << " s simulated\n";
  EXPECT_TRUE(report.settled);
  for (int a = 0; a < world.object_count(); ++a) {
    const ObjectModel& model = Objects()[a];
    EXPECT_GE(MinZ(model, world.Pose(a)), -kTolerance) << model.name;
    EXPECT_LT(world.Pose(a).translation().head<2>().norm(), 0.5) << model.name << " fell off";
    EXPECT_LE(world.MaxPenetration(a, -1), kTolerance) << model.name << " in the table";
    for (int b = a + 1; b < world.object_count(); ++b) {
      EXPECT_LE(world.MaxPenetration(a, b), kTolerance)
          << model.name << " and " << Objects()[b].name << " overlap";
    }
  }
}

TEST(PhysicsWorldTest, SphereDroppedIntoTheCupStaysInsideBelowTheRim) {
  const objectgen::CupParams cup;
  const ObjectModel& cup_model = Object("cup");
  const ObjectModel sphere = Sphere(0.012, 0.02);
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  const Eigen::Isometry3d X_WC = Above(cup_model, Eigen::Matrix3d::Identity(), {0.1, 0.05}, 0.0);
  const int cup_body = world.AddObject(cup_model, X_WC);
  // From 3 cm above the rim, a little off the axis so it hits the floor and rolls.
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.translation() = X_WC * Eigen::Vector3d(0.005, 0.003, cup.height_m + 0.03);
  const int sphere_body = world.AddObject(sphere, X_WS);
  const SettleReport report = SettleObjects(&world);
  EXPECT_TRUE(report.settled);
  // The sphere's centre in the cup's frame.
  const Eigen::Vector3d p_CS =
      world.Pose(cup_body).inverse() * (world.Pose(sphere_body) * Eigen::Vector3d(0, 0, 0.012));
  EXPECT_LT(p_CS.z(), cup.height_m - 0.012) << "the sphere did not go in";
  EXPECT_NEAR(p_CS.z(), cup.bottom_m + 0.012, kTolerance) << "it does not rest on the floor";
  EXPECT_LT(p_CS.head<2>().norm(), cup.outer_radius_bottom_m - cup.wall_m) << "outside the wall";
  EXPECT_LE(world.MaxPenetration(cup_body, sphere_body), kTolerance);
  EXPECT_LT(AngleDegrees(world.Pose(cup_body).linear().col(2), Eigen::Vector3d::UnitZ()), 2.0);
}

TEST(PhysicsWorldTest, SameDropTwiceGivesBitIdenticalPoses) {
  const auto run = [] {
    PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
    const std::vector<Eigen::Isometry3d> poses = CrowdedScene();
    for (size_t i = 0; i < Objects().size(); ++i) world.AddObject(Objects()[i], poses[i]);
    world.Step(240);
    std::vector<Eigen::Matrix4d> result;
    for (int body = 0; body < world.object_count(); ++body) {
      result.push_back(world.Pose(body).matrix());
    }
    return result;
  };
  const std::vector<Eigen::Matrix4d> first = run();
  const std::vector<Eigen::Matrix4d> second = run();
  ASSERT_EQ(first.size(), second.size());
  for (size_t body = 0; body < first.size(); ++body) {
    EXPECT_TRUE((first[body].array() == second[body].array()).all()) << "body " << body;
  }
}

TEST(PhysicsWorldTest, PoseRoundTripsThroughTheBodyFrame) {
  // Placing at X_WO and reading back before any step returns X_WO (the centre-of-mass offset
  // and principal axes are undone exactly, up to rounding).
  PhysicsWorld world{TableDescription(), PhysicsOptions(), Geometry()};
  for (const ObjectModel& object : Objects()) {
    const Eigen::Isometry3d X_WO = Eigen::Translation3d(0.1, -0.2, 0.3) *
                                   Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
    const int body = world.AddObject(object, X_WO);
    EXPECT_TRUE(world.Pose(body).isApprox(X_WO, 1e-12)) << object.name;
  }
  EXPECT_EQ(world.time_s(), 0.0);
  world.Step(3);
  EXPECT_DOUBLE_EQ(world.time_s(), 3 * PhysicsOptions().time_step_s);
}

TEST(PhysicsWorldTest, SettleGivesUpAtTheTimeLimit) {
  PhysicsOptions options;
  options.max_settle_time_s = 0.05;  // not enough to fall 5 cm
  PhysicsWorld world(TableDescription(), options, Geometry());
  world.AddObject(Object("can"), Above(Object("can"), Eigen::Matrix3d::Identity(), {0, 0}, 0.05));
  const SettleReport report = SettleObjects(&world);
  EXPECT_FALSE(report.settled);
  EXPECT_EQ(report.steps, 12);
  EXPECT_GT(report.max_linear_speed_mps, options.settle_speed_mps);
}

}  // namespace
}  // namespace meshgrasp::sim
