// `meshgrasp objects` end to end: the binary, its JSON contract, and its errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using testing::CommandResult;
using testing::RunMeshgrasp;

TEST(CliObjectsTest, JsonListsTheFiveObjects) {
  const CommandResult result = RunMeshgrasp("objects --json");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = nlohmann::json::parse(result.output);
  ASSERT_EQ(json.at("objects").size(), 5u);
  const std::vector<std::string> names{"cup", "can", "teapot", "box", "bottle"};
  for (size_t i = 0; i < names.size(); ++i) {
    const nlohmann::json& object = json["objects"][i];
    EXPECT_EQ(object.at("name"), names[i]);
    EXPECT_EQ(object.at("class_id"), static_cast<int>(i) + 1);
    EXPECT_TRUE(object.at("mesh").is_string());
    EXPECT_EQ(object.at("size_m").size(), 3u);
    EXPECT_GT(object.at("triangles").get<int>(), 0);
    EXPECT_FALSE(object.at("grasp_regions").empty());
    EXPECT_GT(object.at("grasp_frames").get<int>(), 0);
  }
}

TEST(CliObjectsTest, TableListsTheFiveObjects) {
  const CommandResult result = RunMeshgrasp("objects");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* name : {"cup", "can", "teapot", "box", "bottle"}) {
    EXPECT_NE(result.output.find(name), std::string::npos) << name;
  }
}

TEST(CliObjectsTest, MissingObjectsDirectoryIsAClearError) {
  const CommandResult result = RunMeshgrasp("objects --objects /nonexistent/meshgrasp_dir");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("/nonexistent/meshgrasp_dir"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("does not exist"), std::string::npos) << result.output;
}

TEST(CliObjectsTest, UserObjectsAreAdded) {
  testing::TempDir dir;
  // A user's object in millimetres: a tetrahedron as OBJ.
  dir.Write("wedge.obj",
            "v 0 0 0\nv 50 0 0\nv 0 50 0\nv 0 0 50\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  dir.Write("wedge.json", R"({"name": "wedge", "class_id": 6, "mesh": "wedge.obj", "units": "mm",
    "mass_kg": 0.05, "friction": 0.5,
    "grasp_regions": [{"name": "all", "face_ranges": [[0, 4]]}],
    "grasp_frames": []})");
  const CommandResult result = RunMeshgrasp("objects --json --objects " + dir.path().string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json json = nlohmann::json::parse(result.output);
  ASSERT_EQ(json.at("objects").size(), 6u);
  EXPECT_EQ(json["objects"][5]["name"], "wedge");
  EXPECT_NEAR(json["objects"][5]["size_m"][0].get<double>(), 0.05, 1e-6);
}

TEST(CliObjectsTest, BrokenUserAnnotationNamesFileAndField) {
  testing::TempDir dir;
  dir.Write("bad.json", R"({"name": "bad", "class_id": 9, "mesh": "missing.ply",
    "mass_kg": 1, "friction": 0.5, "grasp_regions": [], "grasp_frames": []})");
  const CommandResult result = RunMeshgrasp("objects --objects " + dir.path().string());
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("bad.json"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("'mesh'"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace meshgrasp
