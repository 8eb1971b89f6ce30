#include "grasp/bench.h"

#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <regex>

#include "perception/classification/training_crops.h"
#include "perception/core/error.h"
#include "perception/core/workers.h"
#include "sim/dataset/dataset_generation.h"
#include "sim/physics/collision_geometry_cache.h"

namespace meshgrasp::grasp {
namespace {

namespace fs = std::filesystem;

// The bench seed's streams, as SceneSeed indices (SplitMix64 of seed and index): the training
// scenes', and one per object class, offset far past the small indices.
constexpr int kTrainingStream = 7;
constexpr int kObjectStreamBase = 1000003;

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Generates the training scenes into `dir` and trains on their crops.
BenchClassifier TrainBenchClassifier(const ObjectLibrary& library,
                                     const BenchClassifierOptions& options,
                                     std::uint64_t bench_seed, const std::string& dir,
                                     const BenchProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  sim::DatasetOptions data;
  data.out = dir;
  data.scenes = options.train_scenes;
  data.seed = BenchTrainingSeed(bench_seed);
  data.camera = options.camera;
  data.appearance = options.appearance;
  data.stable_poses = options.stable_poses;
  data.jobs = options.jobs;
  sim::GenerateDataset(library, data, progress);
  const TrainingCrops crops = LoadTrainingCrops(dir, TrainingCropOptions{});
  std::vector<std::string> names;
  const std::vector<int> ids = ClassIds(library, &names);
  HogSvmOptions features;
  if (options.grey_only) features.features = ClassifierFeatures::Paper();
  BenchClassifier out{HogSvmClassifier::Train(crops.crops, ids, names, features), std::nullopt};
  if (options.paper && !options.grey_only) {  // the paper's SVM on the same crops
    HogSvmOptions paper;
    paper.features = ClassifierFeatures::Paper();
    out.paper_classifier = HogSvmClassifier::Train(crops.crops, ids, names, paper);
  }
  out.trained = true;
  out.train_seed = data.seed;
  out.crops = crops.crops.size();
  out.scenes = crops.scenes;
  out.train_s = SecondsSince(start);
  return out;
}

bool IsPaperClassifier(const HogSvmClassifier& classifier) {
  return classifier.features().Describe() == ClassifierFeatures::Paper().Describe();
}

}  // namespace

std::uint64_t BenchTrainingSeed(std::uint64_t bench_seed) {
  return sim::SceneSeed(bench_seed, kTrainingStream);
}

std::uint64_t BenchTrialSeed(std::uint64_t bench_seed, int class_id, int index) {
  return sim::SceneSeed(sim::SceneSeed(bench_seed, kObjectStreamBase + class_id), index);
}

BenchShard ParseBenchShard(const std::string& text, const std::string& field) {
  static const std::regex pattern(R"((\d+)/(\d+))");
  std::smatch match;
  if (!std::regex_match(text, match, pattern)) {
    throw InputError("", field, "must be I/K with 0 <= I < K, got '" + text + "'");
  }
  BenchShard shard{std::stoi(match[1]), std::stoi(match[2])};
  if (shard.count < 1 || shard.index >= shard.count) {
    throw InputError("", field, "must be I/K with 0 <= I < K, got '" + text + "'");
  }
  return shard;
}

std::vector<BenchTrialSpec> PlanBenchTrials(const ObjectLibrary& library, int trials_per_object,
                                            std::uint64_t bench_seed, const BenchShard& shard) {
  std::vector<BenchTrialSpec> plan;
  const int n = trials_per_object;
  for (size_t o = 0; o < library.objects().size(); ++o) {
    const ObjectModel& model = library.objects()[o];
    for (int t = 0; t < n; ++t) {
      if (static_cast<int>(o * n + t) % shard.count != shard.index) continue;
      plan.push_back(
          {model.name, model.class_id, t, BenchTrialSeed(bench_seed, model.class_id, t)});
    }
  }
  return plan;
}

std::vector<int> ClassIds(const ObjectLibrary& library, std::vector<std::string>* names) {
  std::vector<int> ids{0};
  names->assign({"background"});
  for (const ObjectModel& model : library.objects()) {
    ids.push_back(model.class_id);
    names->push_back(model.name);
  }
  return ids;
}

void BenchClassifierOptions::Validate() const {
  if (path.empty() && train_scenes < 2) {
    throw InputError("", "BenchClassifierOptions.train_scenes", "must be at least 2");
  }
}

BenchClassifier MakeBenchClassifier(const ObjectLibrary& library,
                                    const BenchClassifierOptions& options, std::uint64_t bench_seed,
                                    const BenchProgress& progress) {
  options.Validate();
  if (!options.path.empty()) {
    BenchClassifier out{HogSvmClassifier::Load(options.path), std::nullopt};
    out.classifier.CheckClassesMatch(library);
    if (!options.paper_path.empty()) {
      out.paper_classifier = HogSvmClassifier::Load(options.paper_path);
      out.paper_classifier->CheckClassesMatch(library);
      if (!IsPaperClassifier(*out.paper_classifier)) {
        throw InputError(options.paper_path, "features",
                         "the paper's pipeline classifies with HOG of the grey crop only, this "
                         "classifier sees " +
                             out.paper_classifier->features().Describe() +
                             " (train it with --grey-only)");
      }
    } else if (options.paper && !IsPaperClassifier(out.classifier)) {
      throw InputError(options.path, "features",
                       "the paper's pipeline needs the paper's grey-HOG classifier and this one "
                       "sees " +
                           out.classifier.features().Describe() +
                           ": give it with --paper-classifier (train --grey-only), or leave "
                           "paper out of --methods");
    }
    return out;
  }
  std::string dir = options.train_data;
  const bool temporary = dir.empty();
  if (temporary) {
    std::string pattern = (fs::temp_directory_path() / "meshgrasp-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw InputError(pattern, "", "cannot create a temporary directory for the training data");
    }
    dir = pattern;
  }
  try {
    BenchClassifier out = TrainBenchClassifier(library, options, bench_seed, dir, progress);
    if (temporary) fs::remove_all(dir);
    return out;
  } catch (...) {
    if (temporary) fs::remove_all(dir);
    throw;
  }
}

void BenchOptions::Validate() const {
  if (trials_per_object < 1) {
    throw InputError("", "BenchOptions.trials_per_object", "must be at least 1");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw InputError("", "BenchOptions.shard", "must have 0 <= index < count");
  }
  if (jobs < 0 || jobs > 1024) throw InputError("", "--jobs", "must be 0..1024 (0: every core)");
  trial.Validate();
}

BenchRun RunBench(const ObjectLibrary& library, const SegmentClassifier* classifier,
                  const BenchOptions& options, const BenchTrialDone& trial_done,
                  const SegmentClassifier* paper_classifier) {
  options.Validate();
  const std::vector<BenchTrialSpec> plan =
      PlanBenchTrials(library, options.trials_per_object, options.seed, options.shard);
  std::vector<size_t> todo;
  for (size_t k = 0; k < plan.size(); ++k) {
    if (!(options.skip && options.skip(plan[k]))) todo.push_back(k);
  }
  const int jobs = ResolveJobs(options.jobs, todo.size());
  BenchRun run;
  std::vector<std::optional<TrialResult>> results(plan.size());
  std::atomic<size_t> next{0};
  std::atomic<bool> stopped{false};
  std::mutex mutex;  // guards results, done, run.renderer and the callback
  int done = static_cast<int>(plan.size() - todo.size());
  sim::CollisionGeometryCache geometry;  // shared: each mesh decomposed once, by whoever needs it
  const auto work = [&] {
    TrialRunner runner(library, classifier, options.trial, paper_classifier, &geometry);
    // Every library object prepared first: the run's memory is flat after this warm-up and no
    // trial's time holds a model's preparation. All are needed whatever the plan: a scene's
    // other objects come from the whole library, and class verification registers other
    // classes' models.
    for (const ObjectModel& model : library.objects()) {
      if (stopped) return;
      runner.Prepare(model.name);
    }
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (run.renderer.empty()) run.renderer = runner.RendererDescription();
    }
    for (;;) {
      if (stopped || (options.stop && options.stop())) {
        stopped = true;
        return;
      }
      const size_t i = next++;
      if (i >= todo.size()) return;
      const BenchTrialSpec& spec = plan[todo[i]];
      TrialArtifacts artifacts;
      BenchTrial trial{
          spec, runner.Run(spec.object, spec.seed, options.trial_artifacts ? &artifacts : nullptr)};
      if (options.trial_artifacts) options.trial_artifacts(spec, trial.result, artifacts, runner);
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      ++run.trials_run;
      if (trial_done) trial_done(trial, done, static_cast<int>(plan.size()));
      if (options.keep_trials) results[todo[i]] = std::move(trial.result);
    }
  };
  const auto start = std::chrono::steady_clock::now();
  RunWorkers(jobs, stopped, work);
  run.loop_s = SecondsSince(start);
  // The plan's order, whatever order the workers finished in.
  for (size_t k = 0; k < plan.size(); ++k) {
    if (results[k]) run.trials.push_back({plan[k], std::move(*results[k])});
  }
  run.stopped = stopped && static_cast<size_t>(run.trials_run) < todo.size();
  return run;
}

}  // namespace meshgrasp::grasp
