// datagen -> train -> detect --classifier, end to end through the binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using testing::RunMeshgrasp;

TEST(CliClassifierTest, DatagenTrainDetect) {
  testing::TempDir dir;
  const std::string data = dir.File("data");
  auto result = RunMeshgrasp("datagen --out " + data + " --scenes 12 --views 2 --seed 4");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("datagen 12/12"), std::string::npos) << result.output;  // progress
  // A rerun of the same configuration continues (here: finds everything complete).
  result = RunMeshgrasp("datagen --out " + data + " --scenes 12 --views 2 --seed 4");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("0 scenes written, 12 already complete"), std::string::npos)
      << result.output;
  // Another configuration in the same directory is refused.
  result = RunMeshgrasp("datagen --out " + data + " --scenes 12 --views 2 --seed 5");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("another configuration"), std::string::npos) << result.output;

  const std::string model = dir.File("classifier.yml");
  result = RunMeshgrasp("train --data " + data + " --out " + model + " --seed 1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("confusion"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("background"), std::string::npos) << result.output;
  ASSERT_TRUE(std::filesystem::exists(model));

  const std::string frame = data + "/train/000000";
  std::ofstream(dir.File("camera.json")) << [&] {
    std::ifstream in(data + "/camera.json");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  result = RunMeshgrasp("detect --color " + frame + "/rgb/000000.png --depth " + frame +
                        "/depth/000000.png --camera " + dir.File("camera.json") + " --classifier " +
                        model + " --json " + dir.File("out.json"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream out(dir.File("out.json"));
  EXPECT_TRUE(nlohmann::json::parse(out).contains("detections"));

  // A corrupt model file is refused, naming it.
  const std::string corrupt = dir.Write("corrupt.yml", "%YAML:1.0\n---\nformat: [1, 2\n");
  result = RunMeshgrasp("detect --color " + frame + "/rgb/000000.png --depth " + frame +
                        "/depth/000000.png --camera " + dir.File("camera.json") + " --classifier " +
                        corrupt + " --json " + dir.File("out2.json"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("corrupt.yml"), std::string::npos) << result.output;
  // Both or neither of --object and --classifier: refused.
  result = RunMeshgrasp("detect --color a.png --depth b.png --camera c.json --json d.json");
  EXPECT_NE(result.exit_code, 0);
}

}  // namespace
}  // namespace meshgrasp
