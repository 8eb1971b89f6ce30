// The main job end to end: `meshgrasp bench` trains its classifier, runs ten randomised trials per
// object and must reach the grasp-success gates (CTest label `grasp`); shards merge into the
// table one run gives; `trial` replays and saves one trial; bad input is refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

std::vector<json> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<json> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(json::parse(line));
  return lines;
}

// The table's classes without timing (timings differ between runs; nothing else may).
json Classes(const json& table) { return table.at("classes"); }

TEST(CliBenchTest, TenTrialsPerObjectReachTheGraspSuccessGates) {
  const testing::TempDir dir;
  const auto run = RunMeshgrasp("bench --trials-per-object 10 --seed 1 --json " +
                                dir.File("table.json") + " --jsonl " + dir.File("trials.jsonl") +
                                " --save-classifier " + dir.File("classifier.yml"));
  std::printf("%s\n", run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << run.output;

  // The JSON contract, key by key.
  const json table = ReadJson(dir.File("table.json"));
  for (const char* key : {"config", "classes", "timing_ms", "trials_per_second"}) {
    EXPECT_TRUE(table.contains(key)) << key;
  }
  for (const char* stage : {"render", "segment", "classify", "register", "grasp", "trial"}) {
    EXPECT_GT(table["timing_ms"][stage].get<double>(), 0.0) << stage;
  }
  EXPECT_GT(table["trials_per_second"].get<double>(), 0.0);
  ASSERT_EQ(table["classes"].size(), 5u);
  for (const json& c : table["classes"]) {
    const std::string name = c.at("name");
    EXPECT_EQ(c.at("samples").get<int>(), 10) << name;
    for (const char* key : {"proposed", "icp_classic", "icp_withnormals", "icp_nonlinear"}) {
      EXPECT_TRUE(c.at("jaccard").contains(key)) << name << " " << key;
      EXPECT_TRUE(c.at("pose_success").contains(key)) << name << " " << key;
    }
    EXPECT_TRUE(c.at("classification_accuracy").is_number()) << name;
    // The CI gates (its goals are 90% and 95%).
    EXPECT_GE(c["grasp_success"]["proposed"].get<double>(), 0.8) << name;
    EXPECT_GE(c["grasp_success"]["oracle"].get<double>(), 0.9) << name;
  }

  // One JSONL line per trial, each with its seed; every failure has a reason.
  const std::vector<json> trials = ReadLines(dir.File("trials.jsonl"));
  ASSERT_EQ(trials.size(), 50u);
  std::set<unsigned long long> seeds;
  for (const json& t : trials) {
    seeds.insert(t.at("seed").get<unsigned long long>());
    for (const char* who : {"proposed", "oracle"}) {
      const json& g = t["grasp"][who];
      EXPECT_EQ(g["success"].get<bool>(), g["failure"].get<std::string>().empty()) << t.dump();
    }
  }
  EXPECT_EQ(seeds.size(), 50u) << "every trial has its own scene";
  EXPECT_FALSE(std::filesystem::exists(dir.File("trials.jsonl.partial")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("classifier.yml")));
}

// Its own CTest entry (cli_bench_shards_test), so that it runs beside the gates: a classifier
// trained on few scenes is enough to show that shards, merge and replay agree with one run.
TEST(CliBenchTest, ShardsMergeAndReplayAgreeWithOneRun) {
  const testing::TempDir dir;
  const auto train = RunMeshgrasp(
      "bench --trials-per-object 1 --seed 2 --train-scenes 40 "
      "--save-classifier " +
      dir.File("classifier.yml"));
  ASSERT_EQ(train.exit_code, 0) << train.output;

  // Shards run disjoint trials and merge into the table one run gives; the same seed gives the
  // same table.
  const std::string common =
      "bench --trials-per-object 2 --seed 3 --classifier " + dir.File("classifier.yml");
  ASSERT_EQ(RunMeshgrasp(common + " --json " + dir.File("whole.json")).exit_code, 0);
  ASSERT_EQ(RunMeshgrasp(common + " --json " + dir.File("again.json")).exit_code, 0);
  for (int shard = 0; shard < 2; ++shard) {
    const auto part = RunMeshgrasp(common + " --shard " + std::to_string(shard) + "/2 --jsonl " +
                                   dir.File("shard" + std::to_string(shard) + ".jsonl"));
    ASSERT_EQ(part.exit_code, 0) << part.output;
  }
  EXPECT_EQ(ReadLines(dir.File("shard0.jsonl")).size() + ReadLines(dir.File("shard1.jsonl")).size(),
            10u);
  const auto merge = RunMeshgrasp("merge " + dir.File("shard0.jsonl") + " " +
                                  dir.File("shard1.jsonl") + " --json " + dir.File("merged.json"));
  ASSERT_EQ(merge.exit_code, 0) << merge.output;
  const json whole = ReadJson(dir.File("whole.json"));
  EXPECT_EQ(Classes(whole), Classes(ReadJson(dir.File("again.json"))));
  EXPECT_EQ(Classes(whole), Classes(ReadJson(dir.File("merged.json"))));
  EXPECT_EQ(whole["config"], ReadJson(dir.File("merged.json"))["config"]);

  // Overlapping shards are refused, naming the trial.
  const auto twice =
      RunMeshgrasp("merge " + dir.File("shard0.jsonl") + " " + dir.File("shard0.jsonl"));
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.output.find("appears twice"), std::string::npos) << twice.output;

  // `trial` replays one trial of the bench and saves its frame, overlay and outcome.
  const std::vector<json> trials = ReadLines(dir.File("shard0.jsonl"));
  ASSERT_FALSE(trials.empty());
  const json& first = trials.front();
  const auto replay =
      RunMeshgrasp("trial --object " + first["object"].get<std::string>() + " --seed " +
                   std::to_string(first["seed"].get<unsigned long long>()) + " --classifier " +
                   dir.File("classifier.yml") + " --save " + dir.File("replay"));
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  for (const char* file :
       {"color.png", "depth.png", "overlay.png", "outcome.json", "camera.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.File(std::string("replay/") + file))) << file;
  }
  const json outcome = ReadJson(dir.File("replay/outcome.json"));
  // The same trial: same perception, same grasp, same physics (timings aside).
  EXPECT_EQ(outcome["classification"]["predicted"], first["classification"]["predicted"]);
  ASSERT_EQ(outcome["methods"].size(), first["methods"].size());
  for (size_t m = 0; m < first["methods"].size(); ++m) {
    EXPECT_EQ(outcome["methods"][m]["status"], first["methods"][m]["status"]) << m;
    EXPECT_EQ(outcome["methods"][m]["jaccard"], first["methods"][m]["jaccard"]) << m;
  }
  for (const char* who : {"proposed", "oracle"}) {
    for (const char* key : {"success", "failure", "frame", "rise_mm"}) {
      EXPECT_EQ(outcome["grasp"][who].value(key, json()), first["grasp"][who].value(key, json()))
          << who << " " << key;
    }
  }
}

TEST(CliBenchTest, BadInputIsRefusedBeforeAnyWork) {
  const testing::TempDir dir;
  const auto shard = RunMeshgrasp("bench --shard 2/2 --json " + dir.File("t.json"));
  EXPECT_EQ(shard.exit_code, 2);
  EXPECT_NE(shard.output.find("--shard"), std::string::npos) << shard.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("t.json")));

  const auto trials = RunMeshgrasp("bench --trials-per-object 0");
  EXPECT_EQ(trials.exit_code, 2);
  EXPECT_NE(trials.output.find("--trials-per-object"), std::string::npos) << trials.output;

  const auto classifier = RunMeshgrasp("bench --classifier " + dir.Write("bad.yml", "not a model") +
                                       " --json " + dir.File("t.json"));
  EXPECT_EQ(classifier.exit_code, 2);
  EXPECT_NE(classifier.output.find("bad.yml"), std::string::npos) << classifier.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("t.json")));

  const auto merge = RunMeshgrasp("merge " + dir.Write("broken.jsonl", "{\"object\": \"can\"}\n"));
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_NE(merge.output.find("broken.jsonl"), std::string::npos) << merge.output;
  EXPECT_NE(merge.output.find("line 1"), std::string::npos) << merge.output;

  const auto object = RunMeshgrasp("trial --object spoon --seed 1");
  EXPECT_EQ(object.exit_code, 2);
  EXPECT_NE(object.output.find("spoon"), std::string::npos) << object.output;
}

}  // namespace
}  // namespace meshgrasp
