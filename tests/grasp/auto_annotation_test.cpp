// Automatic annotation (grasp/annotate/): repair, stable poses, object frame, symmetry, antipodal
// grasps, regions, and the check of an existing annotation; on the built-in meshes and on
// scan-like copies of them (noise, holes, a bulge, bad triangles, mm, an origin off the body).
#include "grasp/annotate/auto_annotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "perception/core/error.h"
#include "perception/model/mesh_primitives.h"
#include "sim/physics/mass_properties.h"
#include "tools/objectgen/objects.h"
#include "tools/objectgen/scan_like.h"

namespace meshgrasp::grasp {
namespace {

const objectgen::GeneratedObject& Generated(const std::string& name) {
  static const std::vector<objectgen::GeneratedObject> objects = objectgen::MakeAllObjects();
  for (const auto& object : objects) {
    if (object.model.name == name) return object;
  }
  throw std::runtime_error(name);
}

AnnotateOptions Options(const std::string& name, int class_id) {
  AnnotateOptions options;
  options.name = name;
  options.class_id = class_id;
  options.mass_kg = Generated(name).model.mass_kg;
  options.friction = Generated(name).model.friction;
  return options;
}

TEST(MeshRepairTest, DropsZeroAreaAndRepeatedTrianglesAndCountsTheRest) {
  TriangleMesh mesh = Generated("can").model.mesh;
  const size_t triangles = mesh.triangles.size();
  mesh.vertices_O.push_back(0.5 * (mesh.vertices_O[0] + mesh.vertices_O[1]));
  mesh.triangles.emplace_back(0, 1, static_cast<int>(mesh.vertices_O.size()) - 1);
  mesh.triangles.push_back(mesh.triangles[5]);
  mesh.triangles.push_back(mesh.triangles[7]);
  mesh.triangles.erase(mesh.triangles.begin() + 100);  // a hole
  const MeshRepairReport report = RepairMesh(&mesh);
  EXPECT_EQ(report.zero_area_triangles, 1);
  EXPECT_EQ(report.repeated_triangles, 2);
  EXPECT_EQ(report.boundary_edges, 3);
  EXPECT_EQ(mesh.triangles.size(), triangles - 1);
  EXPECT_NE(report.Summary().find("3 open boundary edges"), std::string::npos) << report.Summary();
}

TEST(SymmetryDetectionTest, FindsEachBuiltInShapesSymmetry) {
  const auto detect = [](const std::string& name) {
    const TriangleMesh& mesh = Generated(name).model.mesh;
    return DetectSymmetry(mesh, sim::ComputeMeshMassProperties(mesh).p_OC, 0.002);
  };
  const Symmetry can = detect("can");
  EXPECT_EQ(can.type, Symmetry::Type::kContinuous);
  EXPECT_GT(std::abs(can.axis_O.z()), 0.999);
  EXPECT_TRUE(can.flip);
  const Symmetry bottle = detect("bottle");
  EXPECT_EQ(bottle.type, Symmetry::Type::kContinuous);
  EXPECT_FALSE(bottle.flip);
  EXPECT_EQ(detect("box").type, Symmetry::Type::kDiscrete);
  EXPECT_EQ(detect("box").rotations.size(), 3u);  // the three half turns
  EXPECT_EQ(detect("cup").type, Symmetry::Type::kNone);
  EXPECT_EQ(detect("teapot").type, Symmetry::Type::kNone);
}

TEST(AutoAnnotationTest, BuiltInCupKeepsItsFrameAndFindsHandleAndRim) {
  const AnnotationResult result = AnnotateMesh(Generated("cup").model.mesh, Options("cup", 1));
  EXPECT_TRUE(result.kept_file_up);
  EXPECT_LT(result.X_SO.translation().norm(), 0.01);  // under the centre of mass, near the axis
  EXPECT_GT(result.X_SO.linear()(2, 2), 0.9999);
  ASSERT_GE(result.model.grasp_regions.size(), 2u);
  EXPECT_GE(result.model.FindRegion("handle"), 0);
  EXPECT_GE(result.model.FindRegion("rim"), 0);
  EXPECT_EQ(result.model.symmetry.type, Symmetry::Type::kNone);
  // A frame from straight above exists for the upright cup, and every frame passes the loader.
  bool from_above = false;
  for (const GraspFrame& frame : result.model.grasp_frames) {
    from_above |= frame.approach_O.z() < -0.95;
  }
  EXPECT_TRUE(from_above);
  const auto directory = std::filesystem::temp_directory_path() / "meshgrasp_annotate_cup";
  std::filesystem::remove_all(directory);
  const ObjectModel loaded = LoadObjectModel(WriteAnnotation(result.model, directory.string()));
  EXPECT_EQ(loaded.grasp_frames.size(), result.model.grasp_frames.size());
  EXPECT_EQ(loaded.stable_poses.size(), result.model.stable_poses.size());
  EXPECT_NEAR(loaded.stable_poses.front().down_O.z(), -1.0, 1e-9);
}

TEST(AutoAnnotationTest, TeapotsTwoPartsStickingOutAreRegionsWithFrames) {
  const AnnotationResult result =
      AnnotateMesh(Generated("teapot").model.mesh, Options("teapot", 3));
  const int handle = result.model.FindRegion("part_180");  // the handle, at -x
  const int spout = result.model.FindRegion("part_0");     // the spout, at +x
  ASSERT_GE(handle, 0);
  ASSERT_GE(spout, 0);
  int handle_frames = 0;
  for (const GraspFrame& frame : result.model.grasp_frames) {
    handle_frames += frame.region == handle;
    EXPECT_LE(frame.opening_width_m, 0.085);
  }
  EXPECT_GE(handle_frames, 1);
}

// A scan-like copy: millimetres, an origin 14 cm off the body and turned, subdivided to ~20k
// triangles, noise, holes, a bulge, zero-area, repeated and non-manifold triangles.
TriangleMesh ScanLike(const std::string& name, double tilt_deg) {
  objectgen::ScanLikeOptions options;
  options.seed = 7;
  options.tilt_deg = tilt_deg;
  return objectgen::MakeScanLike(Generated(name).model.mesh, options);
}

TEST(AutoAnnotationTest, ScanLikeCanIsRepairedReExpressedAndRound) {
  const AnnotationResult result = AnnotateMesh(ScanLike("can", 0.0), Options("can", 2));
  EXPECT_EQ(result.repairs.repeated_triangles, 16);
  EXPECT_GT(result.repairs.zero_area_triangles, 0);
  EXPECT_GT(result.repairs.boundary_edges, 0);
  EXPECT_GT(result.repairs.non_manifold_edges, 0);
  EXPECT_EQ(result.model.symmetry.type, Symmetry::Type::kContinuous);
  // The object frame undoes the file's shift: the can stands on z = 0 about its axis.
  const AxisAlignedBox box = ComputeBoundingBox(result.model.mesh);
  EXPECT_NEAR(box.min.z(), 0.0, 1e-9);
  EXPECT_NEAR(box.Center().x(), 0.0, 0.003);
  EXPECT_NEAR(box.Center().y(), 0.0, 0.003);
  EXPECT_NEAR(box.max.z(), 0.122, 0.004);
  EXPECT_FALSE(result.model.grasp_frames.empty());
}

TEST(AutoAnnotationTest, ScanLikeBottleLyingInItsFileIsStoodUp) {
  const AnnotationResult result = AnnotateMesh(ScanLike("bottle", 90.0), Options("bottle", 5));
  EXPECT_FALSE(result.kept_file_up);
  EXPECT_EQ(result.model.symmetry.type, Symmetry::Type::kContinuous);
  const AxisAlignedBox box = ComputeBoundingBox(result.model.mesh);
  EXPECT_NEAR(box.max.z(), 0.245, 0.006) << "standing on its base, not lying";
  EXPECT_GE(result.model.FindRegion("neck"), 0);
}

TEST(AnnotationCheckTest, BuiltInFramesPassAndABrokenOneIsNamedAndReplaced) {
  const ObjectModel& can = Generated("can").model;
  AnnotationCheck check = CheckAnnotation(can, Options("can", 2));
  EXPECT_TRUE(check.problems.empty()) << check.problems.front();
  // The case: pads inside the 66 mm can, a 10 mm opening.
  ObjectModel broken = can;
  broken.grasp_frames.resize(1);
  broken.grasp_frames[0].name = "inside";
  broken.grasp_frames[0].p_OG = Eigen::Vector3d(0.0, 0.0, 0.06);
  broken.grasp_frames[0].approach_O = -Eigen::Vector3d::UnitX();
  broken.grasp_frames[0].closing_O = Eigen::Vector3d::UnitY();
  broken.grasp_frames[0].opening_width_m = 0.010;
  check = CheckAnnotation(broken, Options("can", 2));
  ASSERT_FALSE(check.problems.empty());
  EXPECT_NE(check.problems.front().find("'inside'"), std::string::npos);
  EXPECT_GT(check.frames_added, 0);
  EXPECT_FALSE(check.completed.grasp_frames.empty());
}

}  // namespace
}  // namespace meshgrasp::grasp
