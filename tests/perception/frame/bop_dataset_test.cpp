// The BOP reader on a hand-made scene: intrinsics from cam_K, depth in depth_scale units to
// metres, poses in millimetres to metres, visible masks by scene_gt index; the split folders'
// order; bad files refused naming the file and the field.
#include "perception/frame/bop_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

constexpr int kWidth = 8, kHeight = 6;

// DIR/SPLIT/000000 with one image (number 3) holding two objects; the second is hidden (an
// empty mask). The depth image reads 0.1 mm units: 5000 = 500 mm.
std::string WriteScene(const testing::TempDir& dir, const std::string& split) {
  const std::string scene = dir.File(split + "/000000");
  std::filesystem::create_directories(scene + "/rgb");
  std::filesystem::create_directories(scene + "/depth");
  std::filesystem::create_directories(scene + "/mask_visib");
  dir.Write(split + "/000000/scene_camera.json",
            R"({"3": {"cam_K": [500, 0, 4, 0, 510, 3, 0, 0, 1], "depth_scale": 0.1}})");
  dir.Write(split + "/000000/scene_gt.json",
            R"({"3": [{"obj_id": 2, "cam_R_m2c": [1, 0, 0, 0, 0, -1, 0, 1, 0],
                       "cam_t_m2c": [10, -20, 500]},
                      {"obj_id": 7, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                       "cam_t_m2c": [0, 0, 800]}]})");
  WriteColorPng(scene + "/rgb/000003.png", kWidth, kHeight,
                std::vector<std::uint8_t>(kWidth * kHeight * 3, 128));
  std::vector<float> depth_m(kWidth * kHeight, 0.5f);
  depth_m[0] = 0.0f;  // no reading
  WriteDepthPng(scene + "/depth/000003.png", kWidth, kHeight, depth_m, 0.1);
  std::vector<std::uint16_t> visible(kWidth * kHeight, 0);
  for (int i = 10; i < 22; ++i) visible[i] = 255;
  WriteLabelPng(scene + "/mask_visib/000003_000000.png", kWidth, kHeight, visible);
  WriteLabelPng(scene + "/mask_visib/000003_000001.png", kWidth, kHeight,
                std::vector<std::uint16_t>(kWidth * kHeight, 0));
  return scene;
}

TEST(BopDatasetTest, ReadsFramesPosesAndVisibleMasks) {
  const testing::TempDir dir;
  WriteScene(dir, "train");
  WriteScene(dir, "test");
  EXPECT_EQ(FindBopSplit(dir.path().string(), ""), "test") << "test comes before train";
  EXPECT_EQ(FindBopSplit(dir.path().string(), "train"), "train");
  const std::vector<std::string> scenes = ListBopScenes(dir.path().string(), "test");
  ASSERT_EQ(scenes.size(), 1u);

  const BopScene scene(scenes.front());
  ASSERT_EQ(scene.images(), std::vector<int>{3});
  const BopImage image = scene.ReadImage(3);
  EXPECT_EQ(image.scene, "test/000000");
  EXPECT_EQ(image.frame.width(), kWidth);
  EXPECT_EQ(image.frame.height(), kHeight);
  EXPECT_DOUBLE_EQ(image.frame.intrinsics.fx_px, 500.0);
  EXPECT_DOUBLE_EQ(image.frame.intrinsics.fy_px, 510.0);
  EXPECT_DOUBLE_EQ(image.frame.intrinsics.cx_px, 4.0);
  EXPECT_DOUBLE_EQ(image.frame.intrinsics.cy_px, 3.0);
  // 5000 units of 0.1 mm; float depth, so to a micrometre.
  EXPECT_NEAR(image.frame.depth_m[5], 0.5, 1e-6);
  EXPECT_EQ(image.frame.depth_m[0], 0.0f);

  ASSERT_EQ(image.objects.size(), 2u);
  const BopObject& first = image.objects[0];
  EXPECT_EQ(first.obj_id, 2);
  EXPECT_EQ(first.index, 0);
  EXPECT_TRUE(first.X_CO.translation().isApprox(Eigen::Vector3d(0.01, -0.02, 0.5)));
  EXPECT_TRUE((first.X_CO.linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_EQ(first.visible_pixels, 12);
  EXPECT_EQ(image.objects[1].obj_id, 7);
  EXPECT_EQ(image.objects[1].visible_pixels, 0);
  EXPECT_TRUE(scene.ReadImage(3, false).objects[0].visible_mask.empty());
}

// The InputError's file and field.
template <typename Call>
std::pair<std::string, std::string> ErrorOf(Call call) {
  try {
    call();
  } catch (const InputError& error) {
    return {error.file(), error.field()};
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(BopDatasetTest, RefusesBadFilesNamingFileAndField) {
  const testing::TempDir dir;
  EXPECT_EQ(ErrorOf([&] { FindBopSplit(dir.path().string(), ""); }).second, "--split");
  EXPECT_EQ(ErrorOf([&] { FindBopSplit(dir.path().string(), "val"); }).second, "--split");
  const std::string scene = WriteScene(dir, "test");

  dir.Write("test/000000/scene_gt.json", R"({"3": [{"obj_id": 2, "cam_t_m2c": [0, 0, 1]}]})");
  const auto missing = ErrorOf([&] { BopScene(scene).ReadImage(3); });
  EXPECT_EQ(missing.first, scene + "/scene_gt.json");
  EXPECT_EQ(missing.second, "3[0].cam_R_m2c");

  dir.Write("test/000000/scene_camera.json", R"({"3": {"cam_K": [1, 2]}})");
  EXPECT_EQ(ErrorOf([&] { BopScene(scene).ReadImage(3); }).second, "3.cam_K");
  dir.Write("test/000000/scene_camera.json", R"({"three": {}})");
  EXPECT_EQ(ErrorOf([&] { BopScene scene_again(scene); }).second, "three");
  dir.Write("test/000000/scene_camera.json", "{not json");
  EXPECT_EQ(ErrorOf([&] { BopScene scene_again(scene); }).first, scene + "/scene_camera.json");

  dir.Write("test/000000/scene_camera.json",
            R"({"3": {"cam_K": [500, 0, 4, 0, 510, 3, 0, 0, 1]}})");
  dir.Write("test/000000/scene_gt.json",
            R"({"3": [{"obj_id": 2, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                       "cam_t_m2c": [0, 0, 1]}]})");
  std::filesystem::remove(scene + "/mask_visib/000003_000000.png");
  EXPECT_EQ(ErrorOf([&] { BopScene(scene).ReadImage(3); }).first,
            scene + "/mask_visib/000003_000000.png");
}

}  // namespace
}  // namespace meshgrasp
