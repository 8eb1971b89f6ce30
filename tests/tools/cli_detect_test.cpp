// `meshgrasp detect` on files: a rendered frame, then broken inputs.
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

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream stream(path);
  return nlohmann::json::parse(stream);
}

class CliDetectTest : public ::testing::Test {
 protected:
  CliDetectTest() : frame_(dir_.File("frame")) {
    const auto result = RunMeshgrasp("render --object bottle --seed 21 --out " + frame_);
    EXPECT_EQ(result.exit_code, 0) << result.output;
  }
  std::string Detect(const std::string& color, const std::string& depth, const std::string& camera,
                     const std::string& extra = "") {
    return "detect --color " + color + " --depth " + depth + " --camera " + camera +
           " --object bottle --json " + dir_.File("out.json") + " " + extra;
  }
  testing::TempDir dir_;
  std::string frame_;
};

TEST_F(CliDetectTest, DetectsTheRenderedBottleAndWritesTheContract) {
  const auto result =
      RunMeshgrasp(Detect(frame_ + "/color.png", frame_ + "/depth.png", frame_ + "/camera.json",
                          "--overlay " + dir_.File("overlay.png")));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json out = ReadJson(dir_.File("out.json"));
  ASSERT_FALSE(out.at("detections").empty());
  const nlohmann::json& best = out["detections"][0];
  for (const char* key : {"class", "score", "status", "cam_R_m2c", "cam_t_m2c", "fitness",
                          "rmse_mm", "grasp_rects"}) {
    EXPECT_TRUE(best.contains(key)) << key;
  }
  EXPECT_EQ(best["class"], "bottle");
  EXPECT_EQ(best["status"], "ok");
  EXPECT_EQ(best["cam_R_m2c"].size(), 9u);
  EXPECT_EQ(best["grasp_rects"].size(), 2u);  // neck, body
  // The estimate is near the truth: translation within 3 cm of scene_gt's.
  const nlohmann::json gt = ReadJson(frame_ + "/scene_gt.json");
  double squared = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = best["cam_t_m2c"][k].get<double>() - gt["0"][0]["cam_t_m2c"][k].get<double>();
    squared += d * d;
  }
  EXPECT_LT(std::sqrt(squared), 30.0);
  EXPECT_TRUE(std::filesystem::exists(dir_.File("overlay.png")));
}

TEST_F(CliDetectTest, AllBlackDepthGivesAnEmptyList) {
  const CameraFile camera = ReadCameraFile(frame_ + "/camera.json");
  WriteDepthPng(dir_.File("black.png"), 640, 480, std::vector<float>(640 * 480, 0.0f),
                camera.depth_scale_mm);
  const auto result =
      RunMeshgrasp(Detect(frame_ + "/color.png", dir_.File("black.png"), frame_ + "/camera.json"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(ReadJson(dir_.File("out.json")).at("detections").empty());
}

TEST_F(CliDetectTest, BrokenInputsAreClearErrors) {
  const std::string color = frame_ + "/color.png", depth = frame_ + "/depth.png",
                    camera = frame_ + "/camera.json";
  // Unreadable image.
  const std::string garbage = dir_.Write("garbage.png", "not a png");
  auto result = RunMeshgrasp(Detect(garbage, depth, camera));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("garbage.png"), std::string::npos) << result.output;
  // Mismatched sizes: the camera says 320x240.
  std::string text = ReadJson(camera).dump();
  nlohmann::json small = ReadJson(camera);
  small["width"] = 320;
  small["height"] = 240;
  small["cx"] = 160;
  small["cy"] = 120;
  const std::string small_camera = dir_.Write("small.json", small.dump());
  result = RunMeshgrasp(Detect(color, depth, small_camera));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("but the camera is 320x240"), std::string::npos) << result.output;
  // A camera file with a missing field.
  nlohmann::json missing = ReadJson(camera);
  missing.erase("fy");
  result = RunMeshgrasp(Detect(color, depth, dir_.Write("missing.json", missing.dump())));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("'fy'"), std::string::npos) << result.output;
  // Unknown method.
  result = RunMeshgrasp(Detect(color, depth, camera, "--method magic"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("magic"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("out.json")));
}

TEST_F(CliDetectTest, EveryMethodRuns) {
  for (const char* method :
       {"paper", "prerejective", "icp-classic", "icp-withnormals", "icp-nonlinear"}) {
    const auto result =
        RunMeshgrasp(Detect(frame_ + "/color.png", frame_ + "/depth.png", frame_ + "/camera.json",
                            std::string("--method ") + method));
    ASSERT_EQ(result.exit_code, 0) << method << ": " << result.output;
    EXPECT_EQ(ReadJson(dir_.File("out.json")).at("method"), method);
  }
}

}  // namespace
}  // namespace meshgrasp
