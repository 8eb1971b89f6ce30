#pragma once
// The bench, the testbed's main job (the paper's Table 1 with grasp success), as a library: the
// seeds it derives from its own, the classifier it classifies with, the share of its trials a
// shard runs, and the trial loop. `meshgrasp bench` parses flags into these options, calls them
// and prints or writes what they return; a C++ program can do the same without the command line.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "grasp/grasp_trial.h"
#include "perception/classification/hog_svm_classifier.h"
#include "perception/model/object_library.h"
#include "sim/render/camera_presets.h"

namespace meshgrasp::grasp {

/// The seed of the classifier's training scenes, a stream of the bench seed apart from every
/// trial's.
std::uint64_t BenchTrainingSeed(std::uint64_t bench_seed);
/// The seed of trial `index` (0..N-1) of the object of class `class_id`: the same whatever the
/// number of trials per object or of shards. `meshgrasp trial --seed` replays it.
std::uint64_t BenchTrialSeed(std::uint64_t bench_seed, int class_id, int index);

/// Shard `index` of `count` (0 <= index < count) runs every count-th trial of the bench.
struct BenchShard {
  int index = 0;
  int count = 1;
};
/// "I/K" with 0 <= I < K. Throws InputError naming `field` otherwise.
BenchShard ParseBenchShard(const std::string& text, const std::string& field);

/// One trial of a bench.
struct BenchTrialSpec {
  std::string object;  ///< a library name
  int class_id = 0;
  int index = 0;           ///< the trial's number within its object, 0..trials_per_object-1
  std::uint64_t seed = 0;  ///< BenchTrialSeed
};
/// The trials `shard` runs, in order: the library's objects, each object's trials 0..N-1; trial
/// t of the o-th object is the bench's (o * N + t)-th, and shard I of K runs those whose number is
/// I modulo K.
std::vector<BenchTrialSpec> PlanBenchTrials(const ObjectLibrary& library, int trials_per_object,
                                            std::uint64_t bench_seed, const BenchShard& shard);

/// The classifier's classes for a library: 0 (background) first, then each object's class id;
/// `names` receives their names in the same order.
std::vector<int> ClassIds(const ObjectLibrary& library, std::vector<std::string>* names);

/// Reports `done` of `total` steps of a long run.
using BenchProgress = std::function<void(int done, int total)>;

/// The bench's classifier: loaded from a model file, or trained on generated scenes that are
/// disjoint from the trials' (their seed is BenchTrainingSeed).
struct BenchClassifierOptions {
  std::string path;        ///< load this model file (from `meshgrasp train`); "" = train one
  int train_scenes = 400;  ///< generated scenes to train on, at least 2
  /// Where the training scenes are generated (and reused when complete from an earlier run);
  /// "" = a temporary directory, removed afterwards.
  std::string train_data;
  bool grey_only = false;  ///< the paper's classifier features: HOG of the grey crop only
  std::string camera = sim::kDefaultCameraPreset;  ///< of the training scenes
  sim::AppearanceRandomization appearance;         ///< of the training scenes
  bool stable_poses = false;                       ///< of the training scenes
  /// The paper's pipeline (RegistrationMethod::kPaper) runs and needs its grey-HOG SVM: trained
  /// beside the classifier on the same crops, or loaded from paper_path; a loaded classifier
  /// with the paper's features (ClassifierFeatures::Paper()) serves both.
  bool paper = false;
  std::string paper_path;  ///< load the paper's classifier from this file
  /// Training scenes generated at once (sim::DatasetOptions::jobs; 0: every core).
  int jobs = 1;

  /// Throws InputError naming the field.
  void Validate() const;
};

struct BenchClassifier {
  HogSvmClassifier classifier;
  /// The paper's grey-HOG SVM, when BenchClassifierOptions::paper asked for it and `classifier`
  /// is not one (see paper()).
  std::optional<HogSvmClassifier> paper_classifier;
  bool trained = false;  ///< trained here (else loaded from BenchClassifierOptions::path)
  // When trained:
  std::uint64_t train_seed = 0;  ///< of the training dataset (BenchTrainingSeed)
  size_t crops = 0;              ///< training crops
  int scenes = 0;                ///< training scenes
  double train_s = 0.0;          ///< generating the scenes and training, wall time

  /// The classifier the paper's pipeline uses: paper_classifier, else `classifier`.
  const HogSvmClassifier& paper() const {
    return paper_classifier ? *paper_classifier : classifier;
  }
};

/// Loads the classifier (checking its classes against the library's) or trains one, and the
/// paper's when asked for (BenchClassifierOptions::paper). `progress` (may be empty) follows the
/// training scenes' generation. Throws InputError for a bad file or option, and for a loaded
/// classifier that is not the paper's when the paper's is needed and paper_path is empty.
BenchClassifier MakeBenchClassifier(const ObjectLibrary& library,
                                    const BenchClassifierOptions& options, std::uint64_t bench_seed,
                                    const BenchProgress& progress = {});

struct BenchOptions {
  int trials_per_object = 10;
  std::uint64_t seed = 0;  ///< the bench seed every other seed derives from
  BenchShard shard;
  TrialOptions trial;
  /// Planned trials for which this returns true are not run (a resumed run's finished ones); may
  /// be empty.
  std::function<bool(const BenchTrialSpec&)> skip;
  /// Asked before each trial; true stops the run there (an interrupted run); may be empty. With
  /// several jobs it is asked from every worker thread, so it must be thread-safe.
  std::function<bool()> stop;
  /// Worker threads, each with its own TrialRunner (physics world, renderer and its EGL context,
  /// caches) and nothing written that another reads; 0 = the machine's hardware threads. The
  /// trials and their results are the same for any number (each trial is its seed's alone).
  int jobs = 1;
  /// BenchRun::trials holds every trial's result; false leaves it empty (a caller that keeps what
  /// it needs from the trial callback, so that a run of thousands of trials holds no results).
  bool keep_trials = true;
  /// Called right after each trial on the worker that ran it, outside the callbacks' lock, with
  /// the trial's artifacts (TrialRunner::Run's) and that worker's runner (its prepared models):
  /// to save a trial's frames, say. Empty: no artifacts are kept. With several jobs it is called
  /// from every worker at once, so it must be thread-safe.
  std::function<void(const BenchTrialSpec&, const TrialResult&, const TrialArtifacts&,
                     TrialRunner&)>
      trial_artifacts;

  /// Throws InputError naming the field.
  void Validate() const;
};

struct BenchTrial {
  BenchTrialSpec spec;
  TrialResult result;
};

struct BenchRun {
  /// PlanBenchTrials' order, less the skipped; empty unless BenchOptions::keep_trials.
  std::vector<BenchTrial> trials;
  int trials_run = 0;    ///< trials this run ran (not those skipped)
  bool stopped = false;  ///< BenchOptions::stop ended the run early
  double loop_s = 0.0;   ///< the trial loop's wall time
  std::string renderer;  ///< the renderer's description (SceneRenderer::Description)
};

/// Called after each trial with it and the count of the shard's trials done and in all (the
/// skipped ones counted done). With several jobs, calls come one at a time (under a lock) in the
/// order trials finish.
using BenchTrialDone = std::function<void(const BenchTrial& trial, int done, int total)>;

/// Runs the trials of `options.shard` (PlanBenchTrials) on `options.jobs` workers, each with its
/// own TrialRunner, which take the next planned trial as they finish one.
/// `classifier` may be null: the targets' classes are then given; `paper_classifier` is the
/// paper's pipeline's (null = `classifier`). Same options, same results.
BenchRun RunBench(const ObjectLibrary& library, const SegmentClassifier* classifier,
                  const BenchOptions& options, const BenchTrialDone& trial_done = {},
                  const SegmentClassifier* paper_classifier = nullptr);

}  // namespace meshgrasp::grasp
