#include "sim/render/camera_presets.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp::sim {
namespace {

TEST(CameraPresetsTest, ThreePresetsWithTheirFieldsOfView) {
  EXPECT_EQ(CameraPresetNames(),
            (std::vector<std::string>{"realsense-f200", "realsense-d435", "kinect-v1"}));
  const CameraPreset f200 = LoadCameraPreset(kDefaultCameraPreset);
  // F200: 68 x 54 deg depth field of view at 640 x 480.
  EXPECT_NEAR(2.0 * std::atan(320.0 / f200.intrinsics.fx_px) * 180.0 / M_PI, 68.0, 0.05);
  EXPECT_NEAR(2.0 * std::atan(240.0 / f200.intrinsics.fy_px) * 180.0 / M_PI, 54.0, 0.05);
  EXPECT_DOUBLE_EQ(f200.sensor.max_range_m, 1.0);
  EXPECT_DOUBLE_EQ(LoadCameraPreset("kinect-v1").intrinsics.fx_px, 525.0);
  EXPECT_DOUBLE_EQ(LoadCameraPreset("realsense-d435").sensor.max_range_m, 3.0);
}

TEST(CameraPresetsTest, JsonOverridesABase) {
  testing::TempDir dir;
  const std::string file =
      dir.Write("cam.json", R"({"base": "realsense-d435", "fx": 400, "max_range_m": 2.5})");
  const CameraPreset preset = LoadCameraPreset(file);
  EXPECT_DOUBLE_EQ(preset.intrinsics.fx_px, 400.0);
  EXPECT_DOUBLE_EQ(preset.intrinsics.fy_px, 383.0);
  EXPECT_DOUBLE_EQ(preset.sensor.max_range_m, 2.5);
}

TEST(CameraPresetsTest, BadInputNamesTheFileAndField) {
  testing::TempDir dir;
  const auto expect_field = [](const std::string& name_or_file, const std::string& field) {
    try {
      LoadCameraPreset(name_or_file);
      FAIL() << name_or_file;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
  };
  expect_field("realsense-r200", "--camera");
  expect_field(dir.Write("a.json", R"({"fx": "wide"})"), "fx");
  expect_field(dir.Write("b.json", R"({"fx": -3})"), "fx");
  expect_field(dir.Write("c.json", R"({"base": "webcam"})"), "base");
  expect_field(dir.Write("d.json", R"({"cx": 9000})"), "cx");
  expect_field(dir.Write("e.json", "{oops"), "");
  expect_field(dir.File("missing.json"), "");
}

}  // namespace
}  // namespace meshgrasp::sim
