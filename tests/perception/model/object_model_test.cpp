#include "perception/model/object_model.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "perception/core/error.h"
#include "perception/model/mesh_io.h"
#include "perception/model/object_library.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using nlohmann::json;

// A 40 mm cube standing on z = 0, 12 triangles: faces 0-1 are -x, ... (assimp keeps the order).
TriangleMesh Cube(double edge_m = 0.04) {
  TriangleMesh mesh;
  const double h = 0.5 * edge_m;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_O.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? edge_m : 0.0);
  }
  mesh.triangles = {{0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}};
  return mesh;
}

json ValidAnnotation() {
  return json::parse(R"({
    "name": "cube", "class_id": 7, "mesh": "cube.ply", "mass_kg": 0.1, "friction": 0.5,
    "symmetry": {"type": "discrete", "point": [0, 0, 0.02],
                 "rotations": [[-1, 0, 0, 0, -1, 0, 0, 0, 1]]},
    "grasp_regions": [{"name": "sides", "faces": [0, 1], "face_ranges": [[2, 4]]}],
    "grasp_frames": [{"name": "top", "region": "sides", "position": [0, 0, 0.03],
                      "approach": [0, 0, -1], "closing": [1, 0, 0], "opening_width": 0.06}]
  })");
}

class ObjectModelTest : public ::testing::Test {
 protected:
  ObjectModelTest() { SaveMesh(Cube(), dir_.File("cube.ply")); }

  std::string WriteAnnotation(const json& annotation, const std::string& name = "cube.json") {
    return dir_.Write(name, annotation.dump(2));
  }

  // Loading must fail with an InputError naming this file and this field.
  void ExpectError(const json& annotation, const std::string& field, const std::string& text) {
    const std::string file = WriteAnnotation(annotation);
    try {
      LoadObjectModel(file);
      FAIL() << "no error for field " << field;
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), file) << error.what();
      EXPECT_EQ(error.field(), field) << error.what();
      EXPECT_NE(std::string(error.what()).find(text), std::string::npos) << error.what();
    }
  }

  testing::TempDir dir_;
};

TEST_F(ObjectModelTest, LoadsAValidObject) {
  const ObjectModel model = LoadObjectModel(WriteAnnotation(ValidAnnotation()));
  EXPECT_EQ(model.name, "cube");
  EXPECT_EQ(model.class_id, 7);
  EXPECT_EQ(model.mesh.triangles.size(), 12u);
  ASSERT_EQ(model.grasp_regions.size(), 1u);
  EXPECT_EQ(model.grasp_regions[0].triangles, (std::vector<int>{0, 1, 2, 3}));
  ASSERT_EQ(model.grasp_frames.size(), 1u);
  EXPECT_EQ(model.grasp_frames[0].region, 0);
  EXPECT_EQ(model.symmetry.type, Symmetry::Type::kDiscrete);
  EXPECT_NEAR(model.diameter_m, 0.04 * std::sqrt(3.0), 1e-6);
  // X_OG is a proper rotation whose columns are the annotated axes.
  const Eigen::Isometry3d X_OG = model.grasp_frames[0].X_OG();
  EXPECT_NEAR(X_OG.linear().determinant(), 1.0, 1e-12);
  EXPECT_EQ(Eigen::Vector3d(X_OG.linear().col(2)), Eigen::Vector3d(0, 0, -1));
}

TEST_F(ObjectModelTest, MillimetreAnnotationsScaleMeshAndFrames) {
  SaveMesh(
      [] {
        TriangleMesh mm = Cube();
        for (auto& v : mm.vertices_O) v *= 1000.0;
        return mm;
      }(),
      dir_.File("cube_mm.ply"));
  json annotation = ValidAnnotation();
  annotation["mesh"] = "cube_mm.ply";
  annotation["units"] = "mm";
  annotation["grasp_frames"][0]["position"] = {0, 0, 30};
  annotation["grasp_frames"][0]["opening_width"] = 60;
  const ObjectModel model = LoadObjectModel(WriteAnnotation(annotation));
  EXPECT_NEAR(ComputeBoundingBox(model.mesh).Size().x(), 0.04, 1e-9);
  EXPECT_NEAR(model.grasp_frames[0].p_OG.z(), 0.03, 1e-12);
  EXPECT_NEAR(model.grasp_frames[0].opening_width_m, 0.06, 1e-12);
}

TEST_F(ObjectModelTest, SaveThenLoadRoundTrips) {
  const ObjectModel model = LoadObjectModel(WriteAnnotation(ValidAnnotation()));
  const std::string copy = dir_.File("copy.json");
  SaveObjectAnnotation(model, "cube.ply", copy);
  const ObjectModel again = LoadObjectModel(copy);
  EXPECT_EQ(again.grasp_regions[0].triangles, model.grasp_regions[0].triangles);
  EXPECT_EQ(again.grasp_frames[0].p_OG, model.grasp_frames[0].p_OG);
  EXPECT_EQ(again.symmetry.rotations.size(), 1u);
}

// A continuous symmetry may flip end for end; the flag round-trips and must be a boolean.
TEST_F(ObjectModelTest, ContinuousSymmetryWithFlip) {
  json annotation = ValidAnnotation();
  annotation["symmetry"] = {
      {"type", "continuous"}, {"axis", {0, 0, 1}}, {"point", {0, 0, 0.02}}, {"flip", true}};
  const ObjectModel model = LoadObjectModel(WriteAnnotation(annotation));
  EXPECT_TRUE(model.symmetry.flip);
  const Eigen::Matrix3d F = model.symmetry.FlipRotation();
  EXPECT_NEAR((F * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(F.determinant(), 1.0, 1e-12);
  const std::string copy = dir_.File("flip.json");
  SaveObjectAnnotation(model, "cube.ply", copy);
  EXPECT_TRUE(LoadObjectModel(copy).symmetry.flip);
  annotation["symmetry"]["flip"] = "yes";
  ExpectError(annotation, "symmetry.flip", "expected true or false");
}

TEST_F(ObjectModelTest, MissingFileSaysItDoesNotExist) {
  try {
    LoadObjectModel(dir_.File("nope.json"));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos);
  }
}

TEST_F(ObjectModelTest, TruncatedJsonNamesTheFile) {
  // An object cut off after its first member.
  const std::string broken = dir_.Write("broken.json", R"({"name": "cube",)");
  try {
    LoadObjectModel(broken);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), broken);
    EXPECT_NE(std::string(error.what()).find("not valid JSON"), std::string::npos);
  }
}

TEST_F(ObjectModelTest, MissingOrMistypedFields) {
  json annotation = ValidAnnotation();
  annotation.erase("mass_kg");
  ExpectError(annotation, "mass_kg", "missing");
  annotation = ValidAnnotation();
  annotation["class_id"] = "seven";
  ExpectError(annotation, "class_id", "expected an integer");
  annotation = ValidAnnotation();
  annotation["class_id"] = 0;
  ExpectError(annotation, "class_id", "background");
}

TEST_F(ObjectModelTest, MeshThatDoesNotExistOrLoad) {
  json annotation = ValidAnnotation();
  annotation["mesh"] = "absent.ply";
  ExpectError(annotation, "mesh", "does not exist");
  dir_.Write("garbage.ply", "not a mesh");
  annotation["mesh"] = "garbage.ply";
  ExpectError(annotation, "mesh", "does not load");
}

TEST_F(ObjectModelTest, MeshWithZeroFacesOrNonFiniteVertices) {
  dir_.Write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  json annotation = ValidAnnotation();
  annotation["mesh"] = "points.obj";
  const std::string file = WriteAnnotation(annotation);
  EXPECT_THROW(LoadObjectModel(file), InputError);
  dir_.Write("nan.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
  annotation["mesh"] = "nan.obj";
  ExpectError(annotation, "mesh", "non-finite");
}

TEST_F(ObjectModelTest, RegionFaceIndexOutOfRange) {
  json annotation = ValidAnnotation();
  annotation["grasp_regions"][0]["faces"] = {0, 12};
  ExpectError(annotation, "grasp_regions[0].faces", "out of range");
  annotation = ValidAnnotation();
  annotation["grasp_regions"][0]["face_ranges"] = {{10, 13}};
  ExpectError(annotation, "grasp_regions[0].face_ranges", "out of range");
  annotation = ValidAnnotation();
  annotation["grasp_regions"][0]["faces"] = json::array();
  annotation["grasp_regions"][0].erase("face_ranges");
  ExpectError(annotation, "grasp_regions[0]", "no faces");
}

TEST_F(ObjectModelTest, FrameAxesNotOrthonormal) {
  json annotation = ValidAnnotation();
  annotation["grasp_frames"][0]["approach"] = {0, 0, -2};
  ExpectError(annotation, "grasp_frames[0].approach", "not a unit vector");
  annotation = ValidAnnotation();
  annotation["grasp_frames"][0]["closing"] = {0.6, 0, -0.8};
  ExpectError(annotation, "grasp_frames[0].closing", "not orthogonal");
  annotation = ValidAnnotation();
  annotation["grasp_frames"][0]["region"] = "lid";
  ExpectError(annotation, "grasp_frames[0].region", "no grasp region");
}

TEST_F(ObjectModelTest, OpeningWiderThanTheGripper) {
  json annotation = ValidAnnotation();
  annotation["grasp_frames"][0]["opening_width"] = 0.09;
  ExpectError(annotation, "grasp_frames[0].opening_width", "wider than the gripper");
}

// The loader checks every frame as the planner will use it, and names the frame and what collides.
TEST_F(ObjectModelTest, FrameTheGripperCannotExecuteIsRefusedOnLoad) {
  json annotation = ValidAnnotation();
  annotation["grasp_frames"][0]["opening_width"] = 0.03;  // the 40 mm cube does not fit
  ExpectError(annotation, "grasp_frames[0] 'top'", "the open fingers would hit the object");
  annotation["grasp_frames"][0]["opening_width"] = 0.06;
  annotation["grasp_frames"][0]["position"] = {0.0, 0.0, 0.14};
  ExpectError(annotation, "grasp_frames[0] 'top'", "nothing between the pads");
  // Off for inspection (`annotate --check`).
  ObjectLoadOptions options;
  options.check_frames = false;
  EXPECT_NO_THROW(LoadObjectModel(WriteAnnotation(annotation), options));
}

TEST_F(ObjectModelTest, ImplausibleMassOrFrictionIsRefused) {
  json annotation = ValidAnnotation();
  annotation["mass_kg"] = 40.0;  // 625 t/m^3 for a 40 mm cube: the units are wrong
  ExpectError(annotation, "mass_kg", "density");
  annotation["mass_kg"] = 60.0;
  ExpectError(annotation, "mass_kg", "above 50 kg");
  annotation["mass_kg"] = 0.1;
  annotation["friction"] = 5.0;
  ExpectError(annotation, "friction", "above 3");
}

TEST_F(ObjectModelTest, StablePosesRoundTripAndAreChecked) {
  json annotation = ValidAnnotation();
  annotation["stable_poses"] = json::parse(R"([{"down": [0, 0, -1], "probability": 0.6},
                                                {"down": [1, 0, 0], "probability": 0.4}])");
  const ObjectModel model = LoadObjectModel(WriteAnnotation(annotation));
  ASSERT_EQ(model.stable_poses.size(), 2u);
  EXPECT_DOUBLE_EQ(model.stable_poses[1].probability, 0.4);
  SaveObjectAnnotation(model, "cube.ply", dir_.File("again.json"));
  EXPECT_EQ(LoadObjectModel(dir_.File("again.json")).stable_poses.size(), 2u);
  annotation["stable_poses"][0]["down"] = {0.0, 0.0, -2.0};
  ExpectError(annotation, "stable_poses[0].down", "not a unit vector");
  annotation["stable_poses"][0]["down"] = {0.0, 0.0, -1.0};
  annotation["stable_poses"][0]["probability"] = 1.5;
  ExpectError(annotation, "stable_poses[0].probability", "(0, 1]");
}

TEST_F(ObjectModelTest, LibraryRefusesMissingDirectoryAndDuplicates) {
  EXPECT_THROW(LoadObjectLibrary({dir_.File("no_such_dir")}), InputError);
  WriteAnnotation(ValidAnnotation(), "cube.json");
  json twin = ValidAnnotation();
  twin["name"] = "cube2";
  WriteAnnotation(twin, "cube2.json");
  try {
    LoadObjectLibrary({dir_.path().string()});
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "class_id");
  }
}

// Reach against the default gripper (38 mm pads, 12 mm fingers, palm 10 mm behind the pads) on a
// hand-made 40 mm cube: a top grasp with a 60 mm opening is fine; a 30 mm opening puts the fingers
// into the cube; a frame 10 cm above grips air; a frame 5 mm above the table puts the palm
// (29 mm behind the pad centre) below the cube's top face.
TEST_F(ObjectModelTest, GraspReachOnAHandMadeCube) {
  ObjectModel model = LoadObjectModel(WriteAnnotation(ValidAnnotation()));
  const auto samples = SampleSurfaceUniform(model.mesh, 20000, 1);
  GraspFrame frame = model.grasp_frames[0];
  const GripperGeometry gripper;
  GraspReachReport report = CheckGraspReach(frame, gripper, samples);
  EXPECT_TRUE(report.reachable) << report.reason;
  EXPECT_NEAR(report.span_along_closing_m, 0.04, 1e-3);
  frame.opening_width_m = 0.03;
  report = CheckGraspReach(frame, gripper, samples);
  EXPECT_FALSE(report.reachable);
  EXPECT_GT(report.samples_in_fingers, 0);
  frame = model.grasp_frames[0];
  frame.p_OG.z() = 0.14;
  EXPECT_EQ(CheckGraspReach(frame, gripper, samples).reason, "nothing between the pads");
  frame = model.grasp_frames[0];
  frame.p_OG.z() = 0.005;
  EXPECT_GT(CheckGraspReach(frame, gripper, samples).samples_in_palm, 0);
}

}  // namespace
}  // namespace meshgrasp
