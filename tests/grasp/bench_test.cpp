// The bench as a library: its seeds are the ones `meshgrasp bench` writes to its JSONL, its
// shards split the trials without overlap, and RunBench runs a shard's trials as TrialRunner
// runs each of them.
#include "grasp/bench.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp::grasp {
namespace {

// Golden values from `meshgrasp bench --seed 5` and `--seed 9 --train-scenes 20` (their JSONL's
// "seed" and config.classifier.train_seed) before the bench moved into this library: a replay
// with `meshgrasp trial --seed` depends on them staying.
TEST(BenchTest, SeedsAreTheOnesTheBenchRecords) {
  EXPECT_EQ(BenchTrialSeed(5, 1, 0), 16555059875163849483ULL);  // cup, trial 0
  EXPECT_EQ(BenchTrialSeed(5, 2, 0), 13310672014091455266ULL);  // can, trial 0
  EXPECT_EQ(BenchTrialSeed(9, 4, 1), 11293062692213917142ULL);  // box, trial 1
  EXPECT_EQ(BenchTrainingSeed(9), 18143267973713359165ULL);
}

TEST(BenchTest, ShardsSplitTheTrialsAndATrialKeepsItsSeed) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const std::vector<BenchTrialSpec> whole = PlanBenchTrials(library, 4, 7, BenchShard{});
  ASSERT_EQ(whole.size(), 4 * library.objects().size());
  std::set<std::pair<std::string, int>> seen;
  for (int index = 0; index < 3; ++index) {
    for (const BenchTrialSpec& spec : PlanBenchTrials(library, 4, 7, BenchShard{index, 3})) {
      EXPECT_TRUE(seen.insert({spec.object, spec.index}).second)
          << spec.object << " " << spec.index << " in two shards";
      EXPECT_EQ(spec.seed, BenchTrialSeed(7, spec.class_id, spec.index));
    }
  }
  EXPECT_EQ(seen.size(), whole.size());
  // Trial t of an object has its seed whatever the number of trials per object.
  const std::vector<BenchTrialSpec> fewer = PlanBenchTrials(library, 2, 7, BenchShard{});
  EXPECT_EQ(fewer[1].object, whole[1].object);
  EXPECT_EQ(fewer[1].seed, whole[1].seed);
  std::set<std::uint64_t> seeds;
  for (const BenchTrialSpec& spec : whole) seeds.insert(spec.seed);
  EXPECT_EQ(seeds.size(), whole.size()) << "every trial its own seed";

  EXPECT_EQ(ParseBenchShard("1/3", "--shard").index, 1);
  EXPECT_EQ(ParseBenchShard("1/3", "--shard").count, 3);
  for (const char* bad : {"2/2", "0/0", "1", "a/b", "-1/2"}) {
    try {
      ParseBenchShard(bad, "--shard");
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find("--shard"), std::string::npos) << error.what();
    }
  }
}

TEST(BenchTest, RunBenchRunsTheShardsTrialsAsTheTrialRunnerDoes) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  BenchOptions options;
  options.trials_per_object = 1;
  options.seed = 5;
  options.shard = {3, static_cast<int>(library.objects().size())};  // the fourth object's trial
  int calls = 0;
  const BenchRun run =
      RunBench(library, nullptr, options, [&calls](const BenchTrial&, int done, int total) {
        ++calls;
        EXPECT_EQ(done, calls);
        EXPECT_EQ(total, 1);
      });
  ASSERT_EQ(run.trials.size(), 1u);
  EXPECT_EQ(calls, 1);
  EXPECT_FALSE(run.renderer.empty());
  const BenchTrial& trial = run.trials.front();
  const ObjectModel& object = library.objects()[3];
  EXPECT_EQ(trial.spec.object, object.name);
  EXPECT_EQ(trial.spec.seed, BenchTrialSeed(5, object.class_id, 0));
  EXPECT_EQ(trial.result.seed, trial.spec.seed);
  TrialRunner runner(library, nullptr, options.trial);
  const TrialResult alone = runner.Run(object.name, trial.spec.seed);
  EXPECT_EQ(trial.result.visible_pixels, alone.visible_pixels);
  ASSERT_EQ(trial.result.methods.size(), alone.methods.size());
  EXPECT_EQ(trial.result.methods.front().jaccard, alone.methods.front().jaccard);
  EXPECT_EQ(trial.result.proposed.failure, alone.proposed.failure);
  EXPECT_EQ(trial.result.oracle.attempt.rise_m, alone.oracle.attempt.rise_m);

  BenchOptions none = options;
  none.trials_per_object = 0;
  EXPECT_THROW(RunBench(library, nullptr, none), InputError);
}

// Workers: the same trials and results for one job and for three, the callback serialised.
TEST(BenchTest, ParallelJobsGiveTheSameTrialsAsOne) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  BenchOptions options;
  options.trials_per_object = 1;
  options.seed = 7;
  options.trial.methods = {RegistrationMethod::kProposed};
  options.jobs = 1;
  const BenchRun one = RunBench(library, nullptr, options);
  options.jobs = 3;
  int calls = 0, last_done = 0;
  const BenchRun three =
      RunBench(library, nullptr, options, [&](const BenchTrial&, int done, int total) {
        ++calls;
        EXPECT_EQ(done, last_done + 1);  // one call at a time, counting up
        last_done = done;
        EXPECT_EQ(total, 5);
      });
  EXPECT_EQ(calls, 5);
  ASSERT_EQ(one.trials.size(), three.trials.size());
  for (size_t i = 0; i < one.trials.size(); ++i) {
    const TrialResult& a = one.trials[i].result;
    const TrialResult& b = three.trials[i].result;
    EXPECT_EQ(one.trials[i].spec.seed, three.trials[i].spec.seed);  // the plan's order
    EXPECT_EQ(a.visible_pixels, b.visible_pixels);
    EXPECT_EQ(a.methods.front().jaccard, b.methods.front().jaccard);
    EXPECT_EQ(a.proposed.success, b.proposed.success);
    EXPECT_EQ(a.oracle.attempt.rise_m, b.oracle.attempt.rise_m);
  }
  options.jobs = -1;
  EXPECT_THROW(RunBench(library, nullptr, options), InputError);
}

TEST(BenchTest, ClassifierSetUpRefusesBadInput) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  BenchClassifierOptions few;
  few.train_scenes = 1;
  EXPECT_THROW(MakeBenchClassifier(library, few, 0), InputError);
  const testing::TempDir dir;
  BenchClassifierOptions bad;
  bad.path = dir.Write("bad.yml", "not a model");
  try {
    MakeBenchClassifier(library, bad, 0);
    ADD_FAILURE() << "a corrupt model file was loaded";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("bad.yml"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace meshgrasp::grasp
