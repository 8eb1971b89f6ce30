// `meshgrasp evaluate` end to end on a small dataset that datagen writes: a classifier trained on
// it by `meshgrasp train`, then the table in the bench's JSON shape with sane figures; given
// classes with an obj_id map; bad input refused without a half-written table.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "perception/core/json_file.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

// Sample-weighted share of `key` (per method `method`, or the class's own figure) over classes.
double Overall(const json& table, const std::string& key, const std::string& method = "") {
  double sum = 0.0;
  int samples = 0;
  for (const json& c : table["classes"]) {
    const double value = method.empty() ? c[key].get<double>() : c[key][method].get<double>();
    sum += value * c["samples"].get<int>();
    samples += c["samples"].get<int>();
  }
  return samples > 0 ? sum / samples : 0.0;
}

TEST(CliEvaluateTest, ScoresADatagenDatasetPerObject) {
  const testing::TempDir dir;
  const std::string data = dir.File("data");
  const auto datagen = RunMeshgrasp("datagen --out " + data + " --scenes 8 --seed 21 --views 2");
  ASSERT_EQ(datagen.exit_code, 0) << datagen.output;
  const auto train = RunMeshgrasp("train --data " + data + " --out " + dir.File("classifier.yml"));
  ASSERT_EQ(train.exit_code, 0) << train.output;

  // With the classifier: every image, the proposed method.
  const auto run = RunMeshgrasp("evaluate --data " + data + " --classifier " +
                                dir.File("classifier.yml") + " --json " + dir.File("table.json"));
  std::printf("%s\n", run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json table = ReadJsonFile(dir.File("table.json"));
  EXPECT_EQ(table["config"]["split"], "train");
  EXPECT_EQ(table["config"]["methods"], json::array({"proposed"}));
  EXPECT_EQ(table["config"]["classes"]["source"], "classifier");
  EXPECT_EQ(table["dataset"]["images"].get<int>(), 16) << "8 scenes of 2 views";
  ASSERT_GE(table["classes"].size(), 3u);
  std::set<std::string> names;
  int samples = 0;
  for (const json& c : table["classes"]) {
    names.insert(c.at("name").get<std::string>());
    samples += c.at("samples").get<int>();
    EXPECT_GE(c.at("samples").get<int>(), 1);
    for (const char* key : {"classification_accuracy", "svm_accuracy"}) {
      EXPECT_GE(c.at(key).get<double>(), 0.0) << key;
      EXPECT_LE(c.at(key).get<double>(), 1.0) << key;
    }
    for (const char* key : {"pose_success", "strict_pose_success", "jaccard"}) {
      ASSERT_EQ(c.at(key).size(), 1u) << key;
      const double value = c[key].at("proposed").get<double>();
      EXPECT_GE(value, 0.0) << key;
      EXPECT_LE(value, 1.0) << key;
    }
    EXPECT_LE(c["strict_pose_success"]["proposed"].get<double>(),
              c["pose_success"]["proposed"].get<double>())
        << "the strict criterion passes only what ADD-S passes here";
  }
  EXPECT_EQ(names.size(), table["classes"].size());
  EXPECT_EQ(samples, table["dataset"]["samples"].get<int>());
  EXPECT_EQ(table["dataset"]["skipped"]["unmapped"].get<int>(), 0);
  // Synthetic scenes the classifier was partly trained on: the gates sit well below what this
  // dataset measures and far above chance (one in six classes), leaving room for the views' hard
  // samples (objects cut by the image's edge or hidden behind others).
  EXPECT_GE(Overall(table, "classification_accuracy"), 0.6);
  EXPECT_GE(Overall(table, "pose_success", "proposed"), 0.5);
  EXPECT_GE(Overall(table, "jaccard", "proposed"), 0.4);
  for (const char* text : {"object", "samples", "Pose success", "proposed"}) {
    EXPECT_NE(run.output.find(text), std::string::npos) << text;
  }

  // Given classes for two objects of an obj_id map, two methods, four images.
  const std::string map = dir.Write("map.json", R"({"2": "can", "4": "box"})");
  const auto given = RunMeshgrasp("evaluate --data " + data + " --obj-map " + map +
                                  " --object can --max-images 4 --methods "
                                  "icp-withnormals,proposed --json " +
                                  dir.File("given.json"));
  ASSERT_EQ(given.exit_code, 0) << given.output;
  const json given_table = ReadJsonFile(dir.File("given.json"));
  EXPECT_EQ(given_table["config"]["classes"]["source"], "given");
  EXPECT_EQ(given_table["config"]["methods"], json::array({"proposed", "icp_withnormals"}));
  EXPECT_EQ(given_table["dataset"]["images"].get<int>(), 4);
  const json& skipped = given_table["dataset"]["skipped"];
  EXPECT_GT(skipped["unmapped"].get<int>() + skipped["not_selected"].get<int>(), 0);
  for (const json& c : given_table["classes"]) {
    EXPECT_EQ(c["name"], "can");
    EXPECT_EQ(c["obj_ids"], json::array({2}));
    // The class is given: right wherever the segment was found.
    EXPECT_EQ(c["classification_accuracy"], c["segmentation_accuracy"]);
    EXPECT_TRUE(c["pose_success"].contains("icp_withnormals"));
  }
}

TEST(CliEvaluateTest, RefusesBadInputWithoutWritingTheTable) {
  const testing::TempDir dir;
  const std::string data = dir.File("data");
  ASSERT_EQ(RunMeshgrasp("datagen --out " + data + " --scenes 1 --seed 3 --views 1").exit_code, 0);
  const std::string out = dir.File("table.json");

  // An obj-map naming an object the library lacks: the file and the obj_id.
  const std::string map = dir.Write("map.json", R"({"1": "cup", "2": "spoon"})");
  auto run = RunMeshgrasp("evaluate --data " + data + " --obj-map " + map + " --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(map), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("spoon"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  // Not a dataset; an unknown split; a method that does not exist.
  run = RunMeshgrasp("evaluate --data " + dir.File("nothing") + " --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunMeshgrasp("evaluate --data " + data + " --split test --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--split"), std::string::npos) << run.output;
  run = RunMeshgrasp("evaluate --data " + data + " --methods proposed,magic --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A scene whose ground truth is broken JSON.
  const std::string gt = data + "/train/000000/scene_gt.json";
  dir.Write("data/train/000000/scene_gt.json", "{\"0\": [{\"obj_id\": 1,");
  run = RunMeshgrasp("evaluate --data " + data + " --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(gt), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // A ground-truth entry without its pose: the field is named.
  dir.Write("data/train/000000/scene_gt.json", R"({"0": [{"obj_id": 1}]})");
  run = RunMeshgrasp("evaluate --data " + data + " --json " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("0[0].cam_R_m2c"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace meshgrasp
