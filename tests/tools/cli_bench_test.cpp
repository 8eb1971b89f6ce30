// The main job end to end: `meshgrasp bench` trains its classifier, runs ten randomised trials per
// object and must reach the grasp-success gates (CTest label `grasp`); its shards merge into the
// table one run gives; `trial` replays and saves one trial; bad input is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/support/bench_tables.h"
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

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The table's classes without timing (timings differ between runs; nothing else may).
// The classes as runs of the same trials agree on them (the re-view's wall times left out).
json Classes(const json& table) { return testing::ClassesWithoutTimings(table.at("classes")); }

TEST(CliBenchTest, TenTrialsPerObjectReachTheGraspSuccessGates) {
  const testing::TempDir dir;
  // The gates are the proposed pipeline's: its column alone runs at full speed. The CI
  // gates (its goals are 90% and 95%) are the bench's own --fail-under, as a user's CI sets them.
  const auto run = RunMeshgrasp("bench --trials-per-object 10 --seed 1 --methods proposed --json " +
                                dir.File("table.json") + " --jsonl " + dir.File("trials.jsonl") +
                                " --save-classifier " + dir.File("classifier.yml") +
                                " --fail-under grasp=0.8,oracle=0.9 --junit " +
                                dir.File("junit.xml") + " --report " + dir.File("report"));
  std::printf("%s\n", run.output.c_str());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string junit = ReadText(dir.File("junit.xml"));
  EXPECT_NE(junit.find("tests=\"10\" failures=\"0\""), std::string::npos) << junit;
  EXPECT_NE(junit.find("classname=\"meshgrasp.bench.teapot\" name=\"grasp_success.oracle &gt;= "
                       "0.900\"/>"),
            std::string::npos)
      << junit;
  // The report's path is printed last.
  EXPECT_NE(run.output.find("report: " + dir.File("report/index.html") + "\ngates: all 10 passed"),
            std::string::npos)
      << run.output;

  // The JSON contract, key by key.
  const json table = ReadJson(dir.File("table.json"));
  for (const char* key : {"config", "classes", "timing_ms", "trials_per_second"}) {
    EXPECT_TRUE(table.contains(key)) << key;
  }
  for (const char* stage : {"render", "segment", "classify", "register", "grasp", "trial"}) {
    EXPECT_GT(table["timing_ms"][stage].get<double>(), 0.0) << stage;
  }
  // The trial's profile: every stage a proposed-only run goes through (no other method, no
  // paper grasp), and per trial the scene's four stages make up its render time.
  for (const char* stage : {"world", "settle", "draw", "sensor", "score", "grasp_plan",
                            "grasp_approach", "grasp_close", "grasp_lift", "oracle"}) {
    EXPECT_GT(table["timing_ms"]["breakdown"].value(stage, 0.0), 0.0) << stage;
  }
  EXPECT_FALSE(table["timing_ms"]["breakdown"].contains("paper_grasp"));
  for (const json& t : ReadLines(dir.File("trials.jsonl"))) {
    const json& ms = t["timing_ms"];
    const double scene = ms["world"].get<double>() + ms["settle"].get<double>() +
                         ms["draw"].get<double>() + ms["sensor"].get<double>();
    EXPECT_LE(scene, ms["render"].get<double>() + 1e-6);
    EXPECT_GE(scene, 0.5 * ms["render"].get<double>());
    EXPECT_EQ(ms["other_methods"].get<double>(), 0.0);
  }
  EXPECT_GT(table["trials_per_second"].get<double>(), 0.0);
  ASSERT_EQ(table["classes"].size(), 5u);
  for (const json& c : table["classes"]) {
    const std::string name = c.at("name");
    EXPECT_EQ(c.at("samples").get<int>(), 10) << name;
    EXPECT_EQ(c.at("jaccard").size(), 1u) << "the columns run, no more";
    EXPECT_TRUE(c.at("jaccard").contains("proposed")) << name;
    EXPECT_FALSE(c.at("grasp_success").contains("paper")) << name;
    EXPECT_TRUE(c.at("classification_accuracy").is_number()) << name;
    // The re-view's block (up to 3 views by default): with re-view at least the first view's
    // success, every trial in the histogram, no trial left needing a new viewpoint.
    const json& r = c.at("re_view");
    EXPECT_GE(r.at("grasp_success").at("proposed").get<double>(),
              c["grasp_success"]["proposed"].get<double>())
        << name;
    EXPECT_TRUE(r.at("grasp_success").at("oracle").is_number()) << name;
    int histogram = 0;
    for (const char* views : {"1", "2", "3"})
      histogram += r.at("views_histogram").at(views).get<int>();
    EXPECT_EQ(histogram, 10) << name;
    EXPECT_GE(r.at("mean_views").get<double>(), 1.0) << name;
    EXPECT_LE(r.at("mean_views").get<double>(), 3.0) << name;
    EXPECT_FALSE(r.at("failures").contains("needs_new_viewpoint")) << name;
    EXPECT_GE(r.at("extra_ms").get<double>(), 0.0) << name;
  }
  EXPECT_EQ(table["config"]["re_view"]["max_views"], 3);
  EXPECT_EQ(table["config"]["re_view"]["policy"], "nbv");
  EXPECT_NE(run.output.find("With re-view (policy nbv"), std::string::npos) << run.output;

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
  for (const json& t : trials) {
    EXPECT_FALSE(t["grasp"].contains("paper")) << "not run";
    EXPECT_EQ(t["methods"].size(), 1u);
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("trials.jsonl.partial")));

  // Shards run disjoint trials and merge into the table one run gives; the same seed gives the
  // same table.
  const std::string common =
      "bench --trials-per-object 2 --seed 3 --methods icp-classic,proposed --classifier " +
      dir.File("classifier.yml");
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

  // PCL's own messages (ICP's "Not enough correspondences found", which the results report) stay
  // off the console unless --verbose lets them through.
  const std::string icp =
      "bench --trials-per-object 1 --seed 3 --methods icp-withnormals "
      "--classifier " +
      dir.File("classifier.yml");
  const auto quiet = RunMeshgrasp(icp + " --json " + dir.File("quiet.json") + " --jsonl " +
                                  dir.File("quiet.jsonl"));
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("[pcl::"), std::string::npos) << quiet.output;
  // What PCL would have warned about is counted in the records instead.
  int without_correspondences = 0;
  for (const json& t : ReadLines(dir.File("quiet.jsonl"))) {
    for (const json& m : t["methods"]) {
      without_correspondences += m["icp_without_correspondences"].get<int>();
    }
  }
  EXPECT_GT(without_correspondences, 0);
  const auto verbose = RunMeshgrasp(icp + " --verbose --json " + dir.File("verbose.json"));
  ASSERT_EQ(verbose.exit_code, 0) << verbose.output;
  EXPECT_NE(verbose.output.find("[pcl::"), std::string::npos) << "nothing to silence: a new case";
  EXPECT_EQ(Classes(ReadJson(dir.File("quiet.json"))), Classes(ReadJson(dir.File("verbose.json"))));

  // Overlapping shards are refused, naming the trial.
  const auto twice =
      RunMeshgrasp("merge " + dir.File("shard0.jsonl") + " " + dir.File("shard0.jsonl"));
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.output.find("appears twice"), std::string::npos) << twice.output;

  // The paper's column needs the paper's grey-HOG SVM: this classifier is not one.
  const auto paper = RunMeshgrasp("bench --trials-per-object 1 --classifier " +
                                  dir.File("classifier.yml") + " --json " + dir.File("p.json"));
  EXPECT_EQ(paper.exit_code, 2);
  EXPECT_NE(paper.output.find("--paper-classifier"), std::string::npos) << paper.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("p.json")));

  // A failing gate: exit 1, a line per object, the JUnit file says which.
  const auto failing = RunMeshgrasp("merge " + dir.File("trials.jsonl") +
                                    " --fail-under oracle=1.01 --junit " + dir.File("fail.xml"));
  EXPECT_EQ(failing.exit_code, 1) << failing.output;
  EXPECT_NE(failing.output.find("gate failed: cup grasp_success.oracle "), std::string::npos)
      << failing.output;
  EXPECT_NE(ReadText(dir.File("fail.xml")).find("tests=\"5\" failures=\"5\""), std::string::npos);

  // The report: Table 1's rows, the first trial of every object saved (the successes' sample),
  // its frames copied by `report` from the bench's report into a site of their own.
  const std::string html = ReadText(dir.File("report/index.html"));
  EXPECT_NE(html.find("<table id=\"table1\">"), std::string::npos);
  const auto report = RunMeshgrasp("report " + dir.File("trials.jsonl") + " --out " +
                                   dir.File("report2") + " --frames " + dir.File("report"));
  ASSERT_EQ(report.exit_code, 0) << report.output;
  for (const char* name : {"overlay", "depth", "model"}) {
    for (const std::string object : {"cup", "bottle"}) {
      EXPECT_TRUE(std::filesystem::exists(
          dir.File("report2/trials/" + object + "-0/" + name + "_thumb.png")))
          << object << " " << name;
    }
  }

  // `trial` replays one trial of the bench, with the command the report gives for it, and saves
  // its frame, overlay and outcome.
  // (The lines come in the order trials finished: the cup's first is not always the file's.)
  const auto cup_first = std::find_if(trials.begin(), trials.end(), [](const json& t) {
    return t["object"] == "cup" && t["index"] == 0;
  });
  ASSERT_NE(cup_first, trials.end());
  const json& first = *cup_first;
  const size_t card = html.find("id=\"" + first["object"].get<std::string>() + "-0\"");
  ASSERT_NE(card, std::string::npos);
  const size_t pre = html.find("<pre>meshgrasp trial ", card);
  ASSERT_NE(pre, std::string::npos);
  std::string command = html.substr(pre + 15, html.find("</pre>", pre) - pre - 15);
  command = command.substr(0, command.rfind(" --save ")) + " --save " + dir.File("replay");
  const auto replay = RunMeshgrasp(command);
  ASSERT_EQ(replay.exit_code, 0) << command << "\n" << replay.output;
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

// Every column, the paper's pipeline with its own grey-HOG SVM among them, and the keys the
// scoring rules add (README, "How Table 1 is scored").
TEST(CliBenchTest, EveryColumnWithThePapersPipeline) {
  const testing::TempDir dir;
  const auto run = RunMeshgrasp("bench --trials-per-object 1 --seed 4 --train-scenes 24 --json " +
                                dir.File("table.json") + " --jsonl " + dir.File("trials.jsonl") +
                                " --save-paper-classifier " + dir.File("paper.yml"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json table = ReadJson(dir.File("table.json"));
  EXPECT_EQ(table["config"]["baseline_start"], "upright");
  EXPECT_NE(table["config"]["classifier"]["paper_features"],
            table["config"]["classifier"]["features"]);
  const std::vector<std::string> methods = {"proposed", "paper", "icp_classic", "icp_withnormals",
                                            "icp_nonlinear"};
  EXPECT_EQ(table["config"]["methods"], json(methods));
  for (const json& c : table["classes"]) {
    const std::string name = c.at("name");
    for (const std::string& key : methods) {
      for (const char* figure :
           {"jaccard", "pose_jaccard", "pose_success", "strict_pose_success"}) {
        ASSERT_TRUE(c.at(figure).contains(key)) << name << " " << figure << " " << key;
        EXPECT_GE(c[figure][key].get<double>(), 0.0);
        EXPECT_LE(c[figure][key].get<double>(), 1.0);
      }
      // A sample's scored Jaccard never exceeds its pose's.
      EXPECT_LE(c["jaccard"][key].get<double>(), c["pose_jaccard"][key].get<double>() + 1e-12);
    }
    for (const char* who : {"proposed", "paper", "oracle"}) {
      EXPECT_TRUE(c.at("grasp_success").contains(who)) << name << " " << who;
    }
    for (const char* key : {"svm_accuracy", "regions_left_out", "samples_scored",
                            "samples_without_visible_region", "paper_pipeline"}) {
      EXPECT_TRUE(c.contains(key)) << name << " " << key;
    }
    EXPECT_EQ(c["samples_scored"].get<int>() + c["samples_without_visible_region"].get<int>(),
              c["samples"].get<int>());
  }
  for (const json& t : ReadLines(dir.File("trials.jsonl"))) {
    EXPECT_TRUE(t["grasp"].contains("paper"));
    ASSERT_EQ(t["methods"].size(), methods.size());
    EXPECT_EQ(t["methods"][1]["method"], "paper");
    for (const json& m : t["methods"]) {
      EXPECT_EQ(m["jaccard"].get<double>(),
                m["classified"].get<bool>() ? m["pose_jaccard"].get<double>() : 0.0);
    }
  }
  EXPECT_TRUE(std::filesystem::exists(dir.File("paper.yml")));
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

  const auto methods = RunMeshgrasp("bench --methods proposed,spoon");
  EXPECT_EQ(methods.exit_code, 2);
  EXPECT_NE(methods.output.find("--methods"), std::string::npos) << methods.output;
  EXPECT_NE(methods.output.find("spoon"), std::string::npos) << methods.output;

  const auto start = RunMeshgrasp("bench --baseline-start sideways");
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_NE(start.output.find("--baseline-start"), std::string::npos) << start.output;

  const auto views = RunMeshgrasp("bench --max-views 0");
  EXPECT_EQ(views.exit_code, 2);
  EXPECT_NE(views.output.find("--max-views"), std::string::npos) << views.output;
  const auto policy = RunMeshgrasp("bench --re-view orbit");
  EXPECT_EQ(policy.exit_code, 2);
  EXPECT_NE(policy.output.find("--re-view"), std::string::npos) << policy.output;

  const auto merge = RunMeshgrasp("merge " + dir.Write("broken.jsonl", "{\"object\": \"can\"}\n"));
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_NE(merge.output.find("broken.jsonl"), std::string::npos) << merge.output;
  EXPECT_NE(merge.output.find("line 1"), std::string::npos) << merge.output;

  // The fuzzer's finding: a number beyond a double's range threw out_of_range, which the readers
  // did not catch (merge: internal error; the fuzz target: abort). Now the file's line is named.
  const std::string overflow =
      std::string(MESHGRASP_SOURCE_DIR) +
      "/tests/data/corrupt_trials/number_beyond_double_crashed_merge.jsonl";
  const auto number = RunMeshgrasp("merge " + overflow);
  EXPECT_EQ(number.exit_code, 2);
  EXPECT_NE(number.output.find("number_beyond_double_crashed_merge.jsonl"), std::string::npos)
      << number.output;
  EXPECT_NE(number.output.find("line 1"), std::string::npos) << number.output;

  const auto object = RunMeshgrasp("trial --object spoon --seed 1");
  EXPECT_EQ(object.exit_code, 2);
  EXPECT_NE(object.output.find("spoon"), std::string::npos) << object.output;
}

}  // namespace
}  // namespace meshgrasp
