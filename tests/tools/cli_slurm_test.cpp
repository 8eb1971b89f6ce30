// The Slurm launcher on a real cluster: a single node on localhost (munged, slurmctld and slurmd,
// tests/tools/slurm_local_cluster.sh, configured in a temporary directory) runs a 3-task array of
// a small bench and the dependent merge (tools/slurm/submit_bench.sh); the merged table must be
// the one-process table of the same seed, and the cluster must shut down cleanly.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/bench_tables.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::RunCommand;
using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

const std::string kCluster =
    std::string(MESHGRASP_SOURCE_DIR) + "/tests/tools/slurm_local_cluster.sh";
const std::string kLauncher = std::string(MESHGRASP_SOURCE_DIR) + "/tools/slurm/submit_bench.sh";

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

int CountLines(const std::string& path) {
  std::ifstream in(path);
  int lines = 0;
  std::string line;
  while (std::getline(in, line)) lines += line.empty() ? 0 : 1;
  return lines;
}

bool HaveSlurm() {
  return RunCommand(
             "command -v munged && command -v slurmctld && command -v slurmd && "
             "command -v sbatch")
             .exit_code == 0;
}

// Whether process `pid` runs: an exited one its parent has not reaped yet (state Z) does not.
bool Alive(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const auto close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] != 'Z' &&
         text[close + 2] != 'X';
}

// Stops the cluster however the test leaves (a failed ASSERT included).
class ClusterGuard {
 public:
  explicit ClusterGuard(std::string dir) : dir_(std::move(dir)) {}
  ~ClusterGuard() { Stop(); }
  testing::CommandResult Stop() {
    if (stopped_) return {0, ""};
    stopped_ = true;
    return RunCommand(kCluster + " stop " + dir_);
  }

 private:
  std::string dir_;
  bool stopped_ = false;
};

TEST(CliSlurmTest, AThreeTaskArrayMergesIntoTheOneProcessTable) {
  if (!HaveSlurm()) {
    // `./setup.sh test` installs slurm-wlm and munge and sets this: there the test must run.
    if (std::getenv("MESHGRASP_REQUIRE_SLURM") != nullptr) {
      FAIL() << "slurm-wlm and munge are not installed";
    }
    GTEST_SKIP() << "slurm-wlm and munge are not installed (./setup.sh test installs them)";
  }
  const testing::TempDir dir;
  // One classifier for the whole run and every shard (the launcher's advice).
  ASSERT_EQ(RunMeshgrasp("datagen --out " + dir.File("data") + " --scenes 24 --seed 5").exit_code,
            0);
  ASSERT_EQ(
      RunMeshgrasp("train --data " + dir.File("data") + " --out " + dir.File("classifier.yml"))
          .exit_code,
      0);
  const std::string bench = "--trials-per-object 2 --seed 3 --methods proposed --classifier " +
                            dir.File("classifier.yml");
  const auto whole = RunMeshgrasp("bench --jobs 1 " + bench + " --json " + dir.File("whole.json"));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  const std::string cluster = dir.File("cluster");
  ClusterGuard guard(cluster);
  const auto start = RunCommand(kCluster + " start " + cluster);
  ASSERT_EQ(start.exit_code, 0) << start.output;
  std::vector<long> pids;
  for (const char* daemon : {"munged", "slurmctld", "slurmd"}) {
    std::ifstream pid_file(cluster + "/" + daemon + ".pid");
    long pid = 0;
    ASSERT_TRUE(pid_file >> pid) << daemon << " wrote no pid file";
    EXPECT_TRUE(Alive(pid)) << daemon;
    pids.push_back(pid);
  }

  const std::string run = dir.File("run");
  const auto submit = RunCommand("SLURM_CONF=" + cluster + "/slurm.conf " + kLauncher +
                                 " --shards 3 --out " + run + " --meshgrasp " + MESHGRASP_BINARY +
                                 " --wait --wait-timeout 300 --report -- " + bench);
  ASSERT_EQ(submit.exit_code, 0) << submit.output;
  std::printf("%s\n", submit.output.c_str());

  // Shut down cleanly: each daemon exits on SIGTERM (the script's SIGKILL after 20 s is not).
  const auto stop = guard.Stop();
  EXPECT_EQ(stop.exit_code, 0) << stop.output;
  EXPECT_EQ(stop.output.find("killing"), std::string::npos) << stop.output;
  for (const long pid : pids) EXPECT_FALSE(Alive(pid)) << "pid " << pid << " outlived stop";

  // Three shards, each with trials of its own, together the whole plan.
  int trials = 0;
  for (int shard = 0; shard < 3; ++shard) {
    const int lines = CountLines(run + "/shard-" + std::to_string(shard) + ".jsonl");
    EXPECT_GT(lines, 0) << "shard " << shard;
    trials += lines;
  }
  EXPECT_EQ(trials, 10);
  const json merged = ReadJson(run + "/table.json");
  const json one = ReadJson(dir.File("whole.json"));
  EXPECT_EQ(testing::ClassesWithoutTimings(merged.at("classes")),
            testing::ClassesWithoutTimings(one.at("classes")));
  EXPECT_EQ(merged.at("config"), one.at("config"));
  std::ifstream table(run + "/table.txt");
  const std::string text((std::istreambuf_iterator<char>(table)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Table 1"), std::string::npos) << text;
  // The merge job's report of all shards, with the frames each shard saved (every object's
  // trial 0, the successes' sample) copied in.
  EXPECT_TRUE(std::filesystem::exists(run + "/report/index.html")) << submit.output;
  for (const char* object : {"cup", "can", "teapot", "box", "bottle"}) {
    EXPECT_TRUE(std::filesystem::exists(run + "/report/trials/" + object + "-0/overlay_thumb.png"))
        << object;
  }
}

TEST(CliSlurmTest, TheLauncherRefusesWhatIsItsOwnToSet) {
  const testing::TempDir dir;
  const std::string launcher = kLauncher + " --meshgrasp " + MESHGRASP_BINARY;
  const auto shards = RunCommand(launcher + " --shards 0 --out " + dir.File("a"));
  EXPECT_EQ(shards.exit_code, 2);
  EXPECT_NE(shards.output.find("--shards"), std::string::npos) << shards.output;
  const auto jsonl =
      RunCommand(launcher + " --shards 2 --out " + dir.File("b") + " -- --seed 1 --jsonl x.jsonl");
  EXPECT_EQ(jsonl.exit_code, 2);
  EXPECT_NE(jsonl.output.find("--jsonl"), std::string::npos) << jsonl.output;
  const auto out = RunCommand(launcher + " --shards 2");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("--out"), std::string::npos) << out.output;
  EXPECT_FALSE(std::filesystem::exists(dir.File("a")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("b")));
}

}  // namespace
}  // namespace meshgrasp
