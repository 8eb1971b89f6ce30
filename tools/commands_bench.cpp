// `meshgrasp bench` (the main job: Table 1 with grasp success), `meshgrasp trial` (one trial,
// verbose) and `meshgrasp merge` (shards' JSONL into one table).
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>

#include "grasp/grasp_trial.h"
#include "perception/classification/hog_svm_classifier.h"
#include "perception/classification/training_crops.h"
#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "perception/pipeline/detection_overlay.h"
#include "sim/dataset/dataset_generation.h"
#include "tools/bench_report.h"
#include "tools/commands.h"

namespace meshgrasp::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Independent seed streams of a bench seed: the classifier's training scenes, and each object's
// trials (trial t of an object has the same seed whatever the number of trials or shards).
std::uint64_t TrainingSeed(std::uint64_t seed) { return sim::SceneSeed(seed, 7); }
std::uint64_t TrialSeed(std::uint64_t seed, int class_id, int t) {
  return sim::SceneSeed(sim::SceneSeed(seed, 1000003 + class_id), t);
}

struct Shard {
  int index = 0, count = 1;
};

Shard ParseShard(const std::string& text) {
  static const std::regex pattern(R"((\d+)/(\d+))");
  std::smatch match;
  if (!std::regex_match(text, match, pattern)) {
    throw InputError("", "--shard", "must be I/K with 0 <= I < K, got '" + text + "'");
  }
  Shard shard{std::stoi(match[1]), std::stoi(match[2])};
  if (shard.count < 1 || shard.index >= shard.count) {
    throw InputError("", "--shard", "must be I/K with 0 <= I < K, got '" + text + "'");
  }
  return shard;
}

struct ClassifierFlags {
  std::string classifier;  // load this model file instead of training
  std::string train_data;  // keep (and reuse) the training dataset here
  std::string save_classifier;
  int train_scenes = 400;  // 200 scenes: 95-97% of targets classified (seeds 5, 7); 400: 96.7-100%
  bool grey_only = false;
};

// The bench's classifier: loaded, or trained on generated scenes disjoint from the trials'.
HogSvmClassifier MakeClassifier(const ObjectLibrary& library, const ClassifierFlags& flags,
                                std::uint64_t seed, const std::string& camera, json* config) {
  if (!flags.classifier.empty()) {
    HogSvmClassifier classifier = HogSvmClassifier::Load(flags.classifier);
    classifier.CheckClassesMatch(library);
    (*config)["classifier"] = {{"source", "file"}, {"path", flags.classifier}};
    return classifier;
  }
  if (flags.train_scenes < 2) {
    throw InputError("", "--train-scenes", "must be at least 2");
  }
  std::string dir = flags.train_data;
  bool temporary = false;
  if (dir.empty()) {
    std::string pattern = (fs::temp_directory_path() / "meshgrasp-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw InputError(pattern, "", "cannot create a temporary directory for the training data");
    }
    dir = pattern;
    temporary = true;
  }
  const auto start = std::chrono::steady_clock::now();
  sim::DatasetOptions data;
  data.out = dir;
  data.scenes = flags.train_scenes;
  data.seed = TrainingSeed(seed);
  data.camera = camera;
  ProgressReporter progress("training scenes");
  try {
    sim::GenerateDataset(library, data,
                         [&progress](int done, int total) { progress.Update(done, total); });
    const TrainingCrops crops = LoadTrainingCrops(dir, TrainingCropOptions{});
    std::vector<std::string> names;
    const std::vector<int> ids = ClassIds(library, &names);
    HogSvmOptions options;
    if (flags.grey_only) {
      options.use_depth = options.use_size = options.use_context = false;
      options.use_extents = options.use_height = false;
    }
    HogSvmClassifier classifier = HogSvmClassifier::Train(crops.crops, ids, names, options);
    if (temporary) fs::remove_all(dir);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "classifier: %zu crops from %d generated scenes, trained in %.1f s\n",
                 crops.crops.size(), crops.scenes, seconds);
    (*config)["classifier"] = {
        {"source", "trained"},
        {"train_scenes", flags.train_scenes},
        {"train_seed", data.seed},
        {"features", flags.grey_only ? "hog-grey" : "hog-grey+depth+context+size+extents+height"}};
    if (!flags.save_classifier.empty()) classifier.Save(flags.save_classifier);
    return classifier;
  } catch (...) {
    if (temporary) fs::remove_all(dir);
    throw;
  }
}

void AddClassifierFlags(CLI::App* command, ClassifierFlags* flags) {
  command->add_option("--classifier", flags->classifier,
                      "Load this classifier (from `train`) instead of training one");
  command
      ->add_option("--train-scenes", flags->train_scenes,
                   "Generated scenes to train the classifier on")
      ->capture_default_str();
  command->add_option("--train-data", flags->train_data,
                      "Keep the generated training dataset here (reused when rerun)");
  command->add_option("--save-classifier", flags->save_classifier,
                      "Write the trained classifier here (for `trial` and reruns)");
  command->add_flag("--grey-only", flags->grey_only,
                    "The paper's classifier features: HOG of the grey crop only");
}

}  // namespace

void RegisterBenchCommand(CLI::App& app) {
  struct Flags {
    int trials_per_object = 10;
    std::uint64_t seed = 0;
    std::string camera = sim::kDefaultCameraPreset;
    std::vector<std::string> objects_dirs;
    std::string json_out, jsonl_out, shard = "0/1";
    ClassifierFlags classifier;
    grasp::TrialOptions trial;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "bench",
      "The main job: randomised grasp trials per object; prints the paper's Table 1 "
      "with grasp success, pose success and stage timings");
  command->add_option("--trials-per-object", flags->trials_per_object, "Trials per object")
      ->capture_default_str();
  command->add_option("--seed", flags->seed, "Seed of the whole bench")->capture_default_str();
  command->add_option("--camera", flags->camera, "Camera preset or FILE.json")
      ->capture_default_str();
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->add_option("--json", flags->json_out, "Write the table as JSON here");
  command->add_option("--jsonl", flags->jsonl_out, "Write one JSON line per trial here");
  command->add_option("--shard", flags->shard, "Run only shard I of K (0 <= I < K)")
      ->capture_default_str();
  command
      ->add_option("--max-other-objects", flags->trial.max_other_objects,
                   "Other library objects per scene: 0..N")
      ->capture_default_str();
  command
      ->add_option("--max-distractors", flags->trial.max_distractors,
                   "Distractor primitives per scene: 0..N")
      ->capture_default_str();
  command
      ->add_option("--transfer-d", flags->trial.detector.transfer.d_m,
                   "Grasp-region transfer: scene points within this distance (m) of the "
                   "transferred region belong to it (the paper's d)")
      ->capture_default_str();
  command->add_flag("--upright-prior", flags->trial.detector.upright_prior,
                    "The proposed method fits objects without a symmetry standing upright on the "
                    "support plane only (DetectorOptions::upright_prior)");
  AddClassifierFlags(command, &flags->classifier);
  command->callback([flags]() {
    // Everything that can be refused is checked before the first trial.
    if (flags->trials_per_object < 1) {
      throw InputError("", "--trials-per-object", "must be at least 1");
    }
    const Shard shard = ParseShard(flags->shard);
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    flags->trial.camera = flags->camera;
    flags->trial.Validate();
    sim::LoadCameraPreset(flags->camera);
    for (const std::string& path : {flags->json_out, flags->jsonl_out}) {
      if (!path.empty() && !fs::path(path).parent_path().empty() &&
          !fs::is_directory(fs::path(path).parent_path())) {
        throw InputError(path, "", "the output's directory does not exist");
      }
    }

    json config = {{"seed", flags->seed},
                   {"trials_per_object", flags->trials_per_object},
                   {"camera", flags->camera},
                   {"max_other_objects", flags->trial.max_other_objects},
                   {"max_distractors", flags->trial.max_distractors},
                   {"grip_force_n", flags->trial.gripper.grip_force_n},
                   {"transfer_d_m", flags->trial.detector.transfer.d_m},
                   {"upright_prior", flags->trial.detector.upright_prior},
                   {"methods", TrialMethodKeys()}};
    json objects = json::array();
    for (const ObjectModel& model : library.objects()) objects.push_back(model.name);
    config["objects"] = objects;
    const HogSvmClassifier classifier =
        MakeClassifier(library, flags->classifier, flags->seed, flags->camera, &config);

    std::ofstream jsonl;
    std::string jsonl_partial;
    if (!flags->jsonl_out.empty()) {
      // Lines are written as trials finish (an interrupted run keeps its finished trials in
      // the .partial file); the file gets its name when the run completes.
      jsonl_partial = flags->jsonl_out + ".partial";
      jsonl.open(jsonl_partial, std::ios::trunc);
      if (!jsonl) throw InputError(jsonl_partial, "", "cannot write the trials file");
    }
    grasp::TrialRunner runner(library, &classifier, flags->trial);
    std::vector<std::pair<std::string, int>> work;
    const int n = flags->trials_per_object;
    for (size_t o = 0; o < library.objects().size(); ++o) {
      for (int t = 0; t < n; ++t) {
        if (static_cast<int>(o * n + t) % shard.count == shard.index) {
          work.emplace_back(library.objects()[o].name, t);
        }
      }
    }
    ProgressReporter progress("trials");
    std::vector<json> trials;
    const auto start = std::chrono::steady_clock::now();
    for (size_t k = 0; k < work.size(); ++k) {
      const ObjectModel& model = library.Get(work[k].first, "--object");
      const grasp::TrialResult result =
          runner.Run(model.name, TrialSeed(flags->seed, model.class_id, work[k].second));
      trials.push_back(TrialJson(result, work[k].second, config));
      if (jsonl.is_open()) jsonl << trials.back().dump() << "\n" << std::flush;
      progress.Update(static_cast<int>(k + 1), static_cast<int>(work.size()));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    json table_config = config;
    if (shard.count > 1) table_config["shard"] = flags->shard;
    BenchTable table = AggregateTrials(trials, library, table_config);
    std::printf("meshgrasp bench: %zu trials (seed %llu, %s, renderer %s)\n\n%s", trials.size(),
                static_cast<unsigned long long>(flags->seed), flags->camera.c_str(),
                runner.RendererDescription().c_str(), table.text.c_str());
    std::printf("Trial loop wall time %.1f s (%.2f trials/s)\n", seconds,
                seconds > 0 ? trials.size() / seconds : 0.0);
    if (jsonl.is_open()) {
      jsonl.close();
      fs::rename(jsonl_partial, flags->jsonl_out);
    }
    if (!flags->json_out.empty()) {
      WriteTextFileAtomically(flags->json_out, table.json.dump(2) + "\n");
    }
  });
}

void RegisterTrialCommand(CLI::App& app) {
  struct Flags {
    std::string object, save, classifier, camera = sim::kDefaultCameraPreset;
    std::uint64_t seed = 0;
    std::vector<std::string> objects_dirs;
    grasp::TrialOptions trial;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "trial", "Replay one grasp trial verbosely (its seed from bench's JSONL) and save it");
  command->add_option("--object", flags->object, "Target object")->required();
  command->add_option("--seed", flags->seed, "The trial's seed")->required();
  command->add_option("--save", flags->save,
                      "Write the frame, the overlay and the outcome into this directory");
  command->add_option("--classifier", flags->classifier,
                      "Classify with this model (bench --save-classifier); without it the "
                      "target's class is given");
  command->add_option("--camera", flags->camera, "Camera preset or FILE.json")
      ->capture_default_str();
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    library.Get(flags->object, "--object");
    flags->trial.camera = flags->camera;
    std::optional<HogSvmClassifier> classifier;
    if (!flags->classifier.empty()) {
      classifier.emplace(HogSvmClassifier::Load(flags->classifier));
      classifier->CheckClassesMatch(library);
    }
    grasp::TrialRunner runner(library, classifier ? &*classifier : nullptr, flags->trial);
    grasp::TrialArtifacts artifacts;
    const grasp::TrialResult result = runner.Run(flags->object, flags->seed, &artifacts);
    json config = {{"trial", true},
                   {"camera", flags->camera},
                   {"classifier", flags->classifier.empty() ? "class given" : flags->classifier}};
    const json record = TrialJson(result, 0, config);

    const auto grasp_line = [](const char* label, const json& g) {
      std::printf("%-8s grasp: %s", label,
                  g["success"].get<bool>() ? "success" : g["failure"].get<std::string>().c_str());
      if (g["attempted"].get<bool>()) {
        std::printf(" (frame %s, %d feasible; rise %.0f mm, grip %.1f N, tilt %.1f deg%s%s)",
                    g["frame"].get<std::string>().c_str(), g["feasible_frames"].get<int>(),
                    g["rise_mm"].get<double>(), g["grip_force_n"].get<double>(),
                    g["tilt_deg"].get<double>(),
                    g["approach_detail"].get<std::string>().empty() ? "" : "; approach ",
                    g["approach_detail"].get<std::string>().c_str());
      } else if (g.contains("first_rejection")) {
        std::printf(" (best frame: %s)", g["first_rejection"].get<std::string>().c_str());
      }
      std::printf("\n");
    };
    std::printf(
        "trial %s seed %llu: %d other objects, %d distractors, %s, camera %.2f m at "
        "%.0f deg; %d visible pixels\n",
        result.object.c_str(), static_cast<unsigned long long>(result.seed), result.other_objects,
        result.distractors, result.lying ? "lying" : "upright", result.camera_distance_m,
        result.camera_elevation_rad * 180.0 / M_PI, result.visible_pixels);
    std::printf("segment %d (%d pixels, %.0f%% target); classified as %s (score %.2f)\n",
                result.segment, result.segment_pixels, 100.0 * result.segment_purity,
                result.predicted_name.c_str(), result.class_score);
    if (result.merged_segments > 0) {
      std::printf("proposed registration joined %d segment(s) split off the target\n",
                  result.merged_segments);
    }
    for (const json& m : record["methods"]) {
      std::printf("  %-16s %-20s fitness %.2f  ADD-S %s  Jaccard %.2f  %.0f ms\n",
                  m["method"].get<std::string>().c_str(), m["status"].get<std::string>().c_str(),
                  m["fitness"].get<double>(),
                  m.contains("add_s_relative")
                      ? (std::to_string(m["add_s_relative"].get<double>()).substr(0, 5) + " d" +
                         (m["pose_success"].get<bool>() ? " (pass)" : " (fail)"))
                            .c_str()
                      : "-",
                  m["jaccard"].get<double>(), m["register_ms"].get<double>());
    }
    grasp_line("proposed", record["grasp"]["proposed"]);
    grasp_line("oracle", record["grasp"]["oracle"]);
    std::printf("%.0f ms\n", result.timing.trial_ms);

    if (!flags->save.empty()) {
      WriteRenderedFrame(artifacts.scene, artifacts.settled, artifacts.frame, library,
                         runner.RendererDescription(), flags->save);
      const RgbdFrame& frame = artifacts.frame.frame;
      const std::vector<std::uint8_t> overlay = DrawDetectionOverlay(
          frame, artifacts.detections, &runner.database(), &library, library.Find(flags->object));
      WriteColorPng((fs::path(flags->save) / "overlay.png").string(), frame.width(), frame.height(),
                    overlay);
      WriteTextFileAtomically((fs::path(flags->save) / "outcome.json").string(),
                              record.dump(2) + "\n");
      std::printf("saved %s\n", flags->save.c_str());
    }
  });
}

void RegisterMergeCommand(CLI::App& app) {
  struct Flags {
    std::vector<std::string> inputs;
    std::vector<std::string> objects_dirs;
    std::string json_out;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command =
      app.add_subcommand("merge", "Join the JSONL of bench shards into the table one run gives");
  command->add_option("trials", flags->inputs, "JSONL files from bench --jsonl")->required();
  command->add_option("--json", flags->json_out, "Write the table as JSON here");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    std::vector<json> trials = ReadTrialLines(flags->inputs);
    const json config = trials.front()["config"];
    const size_t count = trials.size();
    const BenchTable table = AggregateTrials(std::move(trials), library, config);
    std::printf("meshgrasp merge: %zu trials from %zu files\n\n%s", count, flags->inputs.size(),
                table.text.c_str());
    if (!flags->json_out.empty()) {
      WriteTextFileAtomically(flags->json_out, table.json.dump(2) + "\n");
    }
  });
}

}  // namespace meshgrasp::tools
