// `meshgrasp render` end to end: the BOP files it writes and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "perception/frame/frame_io.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using testing::RunMeshgrasp;

std::string ReadFile(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

TEST(CliRenderTest, WritesTheBopFilesConsistently) {
  testing::TempDir dir;
  const std::string out = dir.File("frame");
  const auto result = RunMeshgrasp("render --object can --seed 5 --out " + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* file : {"color.png", "depth.png", "mask.png", "camera.json", "scene_gt.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << file;
  }
  const CameraFile camera = ReadCameraFile(out + "/camera.json");
  EXPECT_EQ(camera.intrinsics.width_px, 640);
  EXPECT_NEAR(camera.depth_scale_mm, 1.0 / 32.0, 1e-12);  // F200: 1/32 mm units
  const nlohmann::json gt = nlohmann::json::parse(ReadFile(out + "/scene_gt.json"));
  ASSERT_EQ(gt.at("0").size(), 1u);
  EXPECT_EQ(gt["0"][0].at("obj_id"), 2);
  EXPECT_EQ(gt["0"][0].at("cam_R_m2c").size(), 9u);
  const double z_mm = gt["0"][0].at("cam_t_m2c")[2].get<double>();
  EXPECT_GT(z_mm, 300.0);
  EXPECT_LT(z_mm, 1100.0);
  // The depth of the can's pixels (mask == obj_id 2), in millimetres via depth_scale, is within
  // the can's size of its origin's depth.
  const RgbdFrame frame = ReadRgbdFrame(out + "/color.png", out + "/depth_clean.png", camera);
  int w = 0, h = 0;
  const std::vector<std::uint16_t> mask = ReadLabelPng(out + "/mask.png", &w, &h);
  int can_pixels = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != 2) continue;
    ++can_pixels;
    EXPECT_NEAR(frame.depth_m[i] * 1000.0, z_mm, 140.0);
  }
  EXPECT_GT(can_pixels, 300);
}

TEST(CliRenderTest, SameSeedSameBytes) {
  testing::TempDir dir;
  ASSERT_EQ(
      RunMeshgrasp("render --object cup --seed 9 --distractors 2 --out " + dir.File("a")).exit_code,
      0);
  ASSERT_EQ(
      RunMeshgrasp("render --object cup --seed 9 --distractors 2 --out " + dir.File("b")).exit_code,
      0);
  for (const char* file : {"color.png", "depth.png", "mask.png", "scene_gt.json"}) {
    EXPECT_EQ(ReadFile(dir.File("a") + "/" + file), ReadFile(dir.File("b") + "/" + file)) << file;
  }
}

TEST(CliRenderTest, BadInputIsAClearErrorWithNoOutput) {
  testing::TempDir dir;
  auto result = RunMeshgrasp("render --object spoon --seed 1 --out " + dir.File("x"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("spoon"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("x")));
  const std::string camera = dir.Write("cam.json", R"({"fy": "tall"})");
  result =
      RunMeshgrasp("render --object can --seed 1 --camera " + camera + " --out " + dir.File("y"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("cam.json"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("fy"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("y")));
}

}  // namespace
}  // namespace meshgrasp
