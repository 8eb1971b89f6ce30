// A bench stopped (SIGTERM) or killed (SIGKILL) mid-run loses no finished trial: the same command
// runs only the missing trials and gives the table an uninterrupted run gives.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "perception/core/json_file.h"
#include "tests/support/bench_tables.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

extern char** environ;

namespace meshgrasp {
namespace {

using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

int CountLines(const std::string& path) {
  std::ifstream in(path);
  int lines = 0;
  std::string line;
  while (std::getline(in, line)) ++lines;
  return lines;
}

// Starts `meshgrasp ARGUMENTS` (output to `log`), waits until `jsonl` holds `lines` lines, sends
// `signal`, and returns the wait status.
int RunUntilLinesThenSignal(const std::string& arguments, const std::string& log,
                            const std::string& jsonl, int lines, int signal) {
  const std::string command =
      "exec " + std::string(MESHGRASP_BINARY) + " " + arguments + " > " + log + " 2>&1";
  char* argv[] = {const_cast<char*>("sh"), const_cast<char*>("-c"),
                  const_cast<char*>(command.c_str()), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, environ) != 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  int status = 0;
  while (CountLines(jsonl) < lines && std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;  // ended before the signal
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, signal);
  waitpid(pid, &status, 0);
  return status;
}

TEST(CliBenchResumeTest, StoppedOrKilledBenchResumesWithoutLosingATrial) {
  const testing::TempDir dir;
  ASSERT_EQ(RunMeshgrasp("datagen --out " + dir.File("data") + " --scenes 24 --seed 5").exit_code,
            0);
  ASSERT_EQ(
      RunMeshgrasp("train --data " + dir.File("data") + " --out " + dir.File("classifier.yml"))
          .exit_code,
      0);
  const auto bench = [&dir](int seed) {
    return "bench --trials-per-object 2 --seed " + std::to_string(seed) +
           " --methods proposed --classifier " + dir.File("classifier.yml");
  };
  const std::string common = bench(3);
  ASSERT_EQ(RunMeshgrasp(common + " --json " + dir.File("whole.json")).exit_code, 0);

  // SIGTERM: the trial at hand finishes, its line is written, the exit says so.
  const std::string jsonl = dir.File("trials.jsonl");
  const int stopped = RunUntilLinesThenSignal(common + " --jsonl " + jsonl, dir.File("stop.log"),
                                              jsonl, 2, SIGTERM);
  ASSERT_TRUE(WIFEXITED(stopped)) << "stopped by the signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(stopped), 128 + SIGTERM);
  const int after_stop = CountLines(jsonl);
  EXPECT_GE(after_stop, 2);
  EXPECT_LT(after_stop, 10);

  // SIGKILL: nothing runs after it; a record the kill cut short is simulated on top.
  const int killed = RunUntilLinesThenSignal(common + " --jsonl " + jsonl, dir.File("kill.log"),
                                             jsonl, after_stop + 1, SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(killed) || (WIFEXITED(killed) && WEXITSTATUS(killed) == 0));
  const int after_kill = CountLines(jsonl);
  EXPECT_GT(after_kill, after_stop);
  {
    std::ofstream torn(jsonl, std::ios::app);
    torn << "{\"object\": \"teapot\", \"ind";
  }

  const auto resumed =
      RunMeshgrasp(common + " --jsonl " + jsonl + " --json " + dir.File("resumed.json"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  if (after_kill < 10) {
    EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;
  }
  const json whole = ReadJsonFile(dir.File("whole.json"));
  const json again = ReadJsonFile(dir.File("resumed.json"));
  EXPECT_EQ(testing::ClassesWithoutTimings(whole["classes"]),
            testing::ClassesWithoutTimings(again["classes"]));
  EXPECT_EQ(whole["config"], again["config"]);
  // Every trial once, each line whole.
  std::ifstream in(jsonl);
  std::set<std::pair<std::string, int>> trials;
  std::string line;
  while (std::getline(in, line)) {
    const json record = json::parse(line);
    EXPECT_TRUE(
        trials.insert({record["object"].get<std::string>(), record["index"].get<int>()}).second)
        << line;
  }
  EXPECT_EQ(trials.size(), 10u);

  // Another configuration on the same file is refused, naming it; the file is left as it is.
  const auto other = RunMeshgrasp(bench(4) + " --jsonl " + jsonl);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("another bench configuration"), std::string::npos) << other.output;
  EXPECT_EQ(CountLines(jsonl), 10);
}

}  // namespace
}  // namespace meshgrasp
