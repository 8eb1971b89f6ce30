// The five built-in models: generated from parameters and committed under scenes/objects.
#include "tools/objectgen/objects.h"

#include <gtest/gtest.h>

#include "perception/model/object_library.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp::objectgen {
namespace {

class BuiltInObjectTest : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    generated_ = new std::vector<GeneratedObject>(MakeAllObjects());
    library_ = new ObjectLibrary(LoadDefaultObjectLibrary());
  }
  static void TearDownTestSuite() {
    delete generated_;
    delete library_;
  }
  const GeneratedObject& generated() const { return (*generated_)[GetParam()]; }
  const ObjectModel& committed() const {
    const ObjectModel* model = library_->Find(generated().model.name);
    EXPECT_NE(model, nullptr) << generated().model.name << " is not in scenes/objects";
    return *model;
  }

  static std::vector<GeneratedObject>* generated_;
  static ObjectLibrary* library_;
};
std::vector<GeneratedObject>* BuiltInObjectTest::generated_ = nullptr;
ObjectLibrary* BuiltInObjectTest::library_ = nullptr;

TEST_P(BuiltInObjectTest, SizeMatchesItsParametersWithin2mm) {
  const AxisAlignedBox box = ComputeBoundingBox(committed().mesh);
  const AxisAlignedBox& expected = generated().expected_box;
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(box.min[axis], expected.min[axis], 0.002) << "axis " << axis;
    EXPECT_NEAR(box.max[axis], expected.max[axis], 0.002) << "axis " << axis;
  }
}

TEST_P(BuiltInObjectTest, WatertightWithPositiveVolume) {
  const WatertightReport report = CheckWatertight(committed().mesh);
  EXPECT_TRUE(report.watertight) << "boundary " << report.boundary_edges << ", non-manifold "
                                 << report.non_manifold_edges << ", inconsistent "
                                 << report.inconsistent_edges;
  EXPECT_GT(ComputeSignedVolume(committed().mesh), 0.0);
}

TEST_P(BuiltInObjectTest, RegionsNonEmptyAndEveryFrameWithinTheGrippersReach) {
  const ObjectModel& model = committed();
  EXPECT_FALSE(model.grasp_regions.empty());
  for (const GraspRegion& region : model.grasp_regions) EXPECT_FALSE(region.triangles.empty());
  ASSERT_FALSE(model.grasp_frames.empty());
  // 40k samples: about one per 0.1-0.3 cm^2 on these surfaces, dense enough that a finger
  // volume (12 x 22 x 48 mm) touching the surface holds samples.
  const auto samples = SampleSurfaceUniform(model.mesh, 40000, 11);
  const GripperGeometry gripper;
  for (const GraspFrame& frame : model.grasp_frames) {
    const GraspReachReport report = CheckGraspReach(frame, gripper, samples);
    EXPECT_TRUE(report.reachable) << model.name << "/" << frame.name << ": " << report.reason;
    EXPECT_LT(report.span_along_closing_m, frame.opening_width_m) << frame.name;
    EXPECT_LE(frame.opening_width_m, gripper.max_opening_m) << frame.name;
  }
}

// The committed files are what the generator makes today (regenerate with
// `meshgrasp generate-objects` after changing a parameter).
TEST_P(BuiltInObjectTest, CommittedFilesMatchTheGenerator) {
  const ObjectModel& expected = generated().model;
  const ObjectModel& model = committed();
  EXPECT_EQ(model.class_id, expected.class_id);
  ASSERT_EQ(model.mesh.triangles.size(), expected.mesh.triangles.size());
  ASSERT_EQ(model.mesh.vertices_O.size(), expected.mesh.vertices_O.size());
  for (size_t i = 0; i < model.mesh.vertices_O.size(); ++i) {
    // PLY stores single-precision floats: 1e-7 m bounds their rounding at these sizes.
    ASSERT_LT((model.mesh.vertices_O[i] - expected.mesh.vertices_O[i]).norm(), 1e-7) << i;
  }
  EXPECT_EQ(model.mesh.triangles, expected.mesh.triangles);
  ASSERT_EQ(model.grasp_regions.size(), expected.grasp_regions.size());
  for (size_t r = 0; r < model.grasp_regions.size(); ++r) {
    EXPECT_EQ(model.grasp_regions[r].name, expected.grasp_regions[r].name);
    EXPECT_EQ(model.grasp_regions[r].triangles, expected.grasp_regions[r].triangles);
  }
  EXPECT_EQ(model.grasp_frames.size(), expected.grasp_frames.size());
}

std::string ObjectName(const ::testing::TestParamInfo<int>& info) {
  static const char* const kNames[] = {"cup", "can", "teapot", "box", "bottle"};
  return kNames[info.param];
}
INSTANTIATE_TEST_SUITE_P(FiveObjects, BuiltInObjectTest, ::testing::Range(0, 5), ObjectName);

TEST(ObjectGeneratorTest, ClassIdsFollowThePaperOrder) {
  const std::vector<GeneratedObject> objects = MakeAllObjects();
  const std::vector<std::string> names{"cup", "can", "teapot", "box", "bottle"};
  ASSERT_EQ(objects.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(objects[i].model.name, names[i]);
    EXPECT_EQ(objects[i].model.class_id, static_cast<int>(i) + 1);
  }
}

TEST(ObjectGeneratorTest, ParametersChangeTheSize) {
  CanParams tall;
  tall.height_m = 0.2;
  const GeneratedObject can = MakeCan(tall);
  // Vertices are rounded to single precision (as files store them): 1e-7 m covers that.
  EXPECT_NEAR(ComputeBoundingBox(can.model.mesh).Size().z(), 0.2, 1e-7);
  EXPECT_TRUE(CheckWatertight(can.model.mesh).watertight);
}

TEST(ObjectGeneratorTest, WrittenFilesLoadBackAsALibrary) {
  testing::TempDir dir;
  WriteObjects(MakeAllObjects(), dir.path().string());
  const ObjectLibrary library = LoadObjectLibrary({dir.path().string()});
  EXPECT_EQ(library.objects().size(), 5u);
  for (const ObjectModel& model : library.objects()) {
    EXPECT_LT(std::filesystem::file_size(model.mesh_path), 1u << 20) << model.mesh_path;
  }
}

}  // namespace
}  // namespace meshgrasp::objectgen
