// `meshgrasp annotate` end to end: a scan-like millimetre mesh to an annotation the library loads,
// the check of an annotation (and its completion), and the errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using testing::CommandResult;
using testing::RunMeshgrasp;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(CliAnnotateTest, ScanLikeMeshToALoadedObjectThenCheckedAndCompleted) {
  testing::TempDir dir;
  const std::string scans = dir.File("scans");
  const std::string library = dir.File("library");
  CommandResult result = RunMeshgrasp("generate-objects --scan-like --out " + scans);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  ASSERT_TRUE(std::filesystem::exists(scans + "/can_scan.ply"));

  result = RunMeshgrasp("annotate " + scans + "/can_scan.ply --units mm --name scan_can " +
                        "--class-id 6 --mass 0.35 --out " + library);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(Has(result.output, "16 repeated triangles dropped")) << result.output;
  EXPECT_TRUE(Has(result.output, "open boundary edges")) << result.output;
  EXPECT_TRUE(Has(result.output, "symmetry: continuous")) << result.output;
  ASSERT_TRUE(std::filesystem::exists(library + "/scan_can.ply"));
  const nlohmann::json annotation = ReadJson(library + "/scan_can.json");
  EXPECT_FALSE(annotation.at("grasp_frames").empty());
  EXPECT_FALSE(annotation.at("stable_poses").empty());

  // The library takes it beside the built-ins.
  result = RunMeshgrasp("objects --json --objects " + library);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json objects = nlohmann::json::parse(result.output).at("objects");
  ASSERT_EQ(objects.size(), 6u);
  EXPECT_EQ(objects[5].at("name"), "scan_can");
  EXPECT_GT(objects[5].at("grasp_frames").get<int>(), 0);

  result = RunMeshgrasp("annotate --check " + library + "/scan_can.json");
  EXPECT_EQ(result.exit_code, 0) << result.output;

  // A frame whose 10 mm opening puts the fingers into the can: refused on load, named by the
  // check, which exits 1 and writes the annotation completed.
  nlohmann::json broken = annotation;
  broken["grasp_frames"] = nlohmann::json::array({annotation["grasp_frames"][0]});
  broken["grasp_frames"][0]["name"] = "too_narrow";
  broken["grasp_frames"][0]["opening_width"] = 0.01;
  const std::string broken_dir = dir.File("broken");
  std::filesystem::create_directories(broken_dir);
  std::filesystem::copy_file(library + "/scan_can.ply", broken_dir + "/scan_can.ply");
  std::ofstream(broken_dir + "/scan_can.json") << broken.dump(2);
  result = RunMeshgrasp("objects --objects " + broken_dir);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_TRUE(Has(result.output, "grasp_frames[0] 'too_narrow'")) << result.output;
  EXPECT_TRUE(Has(result.output, "fingers would hit the object")) << result.output;

  const std::string fixed = dir.File("fixed");
  result = RunMeshgrasp("annotate --check " + broken_dir + "/scan_can.json --out " + fixed);
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Has(result.output, "too_narrow")) << result.output;
  result = RunMeshgrasp("objects --objects " + fixed);
  EXPECT_EQ(result.exit_code, 0) << result.output;
}

// A millimetre annotation checked and written completed keeps its size: the mesh goes along in
// metres, as the written annotation is.
TEST(CliAnnotateTest, CheckedMillimetreAnnotationKeepsItsSize) {
  testing::TempDir dir;
  dir.Write("cube.obj",
            "v -20 -20 0\nv 20 -20 0\nv -20 20 0\nv 20 20 0\nv -20 -20 40\nv 20 -20 40\n"
            "v -20 20 40\nv 20 20 40\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\nf 1 2 6\nf 1 6 5\n"
            "f 3 7 8\nf 3 8 4\nf 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\n");
  dir.Write("cubemm.json", R"({"name": "cubemm", "class_id": 9, "mesh": "cube.obj", "units": "mm",
    "mass_kg": 0.1, "friction": 0.5, "grasp_regions": [{"name": "sides", "face_ranges": [[0, 12]]}],
    "grasp_frames": [{"name": "top", "region": "sides", "position": [0, 0, 30],
                      "approach": [0, 0, -1], "closing": [1, 0, 0], "opening_width": 60}]})");
  const std::string out = dir.File("out");
  CommandResult result =
      RunMeshgrasp("annotate --check " + dir.File("cubemm.json") + " --out " + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  result = RunMeshgrasp("objects --json --objects " + out);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json objects = nlohmann::json::parse(result.output).at("objects");
  ASSERT_EQ(objects.size(), 6u);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(objects[5].at("size_m")[axis].get<double>(), 0.04, 1e-6);
  }
}

TEST(CliAnnotateTest, BadInputIsAClearError) {
  testing::TempDir dir;
  CommandResult result =
      RunMeshgrasp("annotate " + std::string(MESHGRASP_SOURCE_DIR) +
                   "/scenes/objects/can.ply --class-id 6 --out " + dir.File("x"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_TRUE(Has(result.output, "--name")) << result.output;
  const std::string corrupt = std::string(MESHGRASP_SOURCE_DIR) +
                              "/tests/data/corrupt_meshes/empty_face_aborts_triangulate.ply";
  result = RunMeshgrasp("annotate " + corrupt + " --name bad --class-id 6 --out " + dir.File("y"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_TRUE(Has(result.output, corrupt)) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("y") + "/bad.json"));
  result = RunMeshgrasp("annotate --check " + dir.File("missing.json"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
}

}  // namespace
}  // namespace meshgrasp
