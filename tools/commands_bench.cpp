// `meshgrasp bench` (the main job: Table 1 with grasp success), `meshgrasp trial` (one trial,
// verbose) and `meshgrasp merge` (shards' JSONL into one table).
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>

#include "grasp/bench.h"
#include "grasp/grasp_trial.h"
#include "perception/classification/hog_svm_classifier.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "perception/pipeline/detection_overlay.h"
#include "tools/bench_gates.h"
#include "tools/bench_report.h"
#include "tools/commands.h"
#include "tools/html_report.h"

namespace meshgrasp::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void AddClassifierFlags(CLI::App* command, grasp::BenchClassifierOptions* options,
                        std::string* save_classifier) {
  command->add_option("--classifier", options->path,
                      "Load this classifier (from `train`) instead of training one");
  command
      ->add_option("--train-scenes", options->train_scenes,
                   "Generated scenes to train the classifier on")
      ->capture_default_str();
  command->add_option("--train-data", options->train_data,
                      "Keep the generated training dataset here (reused when rerun)");
  command->add_option("--save-classifier", *save_classifier,
                      "Write the trained classifier here (for `trial` and reruns)");
  command->add_flag("--grey-only", options->grey_only,
                    "The paper's classifier features: HOG of the grey crop only");
  command->add_option("--paper-classifier", options->paper_path,
                      "The paper column's grey-HOG classifier (train --grey-only), with "
                      "--classifier");
}

// The perception options bench and trial share: a trial replays a bench record only with the
// bench's values.
void AddPerceptionFlags(CLI::App* command, DetectorOptions* detector) {
  command
      ->add_option("--transfer-d", detector->transfer.d_m,
                   "Grasp-region transfer: scene points within this distance (m) of the "
                   "transferred region belong to it (the project's rule; the paper projects)")
      ->capture_default_str();
  command->add_flag("--split-wall-sides", detector->cloud.model_split_sides,
                    "Model clouds keep the two faces of a wall thinner than a voxel apart "
                    "(CloudOptions::model_split_sides)");
  command
      ->add_option("--surface-samples", detector->ransac.fast.polish.surface_samples,
                   "The proposed method polishes its competing poses on this many samples of "
                   "the mesh surface (FastRansacOptions::polish); 0 = off")
      ->capture_default_str();
  command->add_flag("--upright-prior", detector->upright_prior,
                    "The proposed method fits objects without a symmetry standing upright on the "
                    "support plane only (DetectorOptions::upright_prior)");
  AddColourHolesFlag(command, detector);
}

// --methods and --baseline-start, shared by bench and trial.
void AddMethodFlags(CLI::App* command, std::string* methods, std::string* baseline_start) {
  command
      ->add_option("--methods", *methods,
                   "Table 1's columns, comma-separated: proposed, paper, icp-classic, "
                   "icp-withnormals, icp-nonlinear, prerejective (all = the first five)")
      ->capture_default_str();
  command
      ->add_option("--baseline-start", *baseline_start,
                   "The ICP baselines' start: upright (the model standing or lying on the "
                   "support plane, turned about it, best fit kept) or centroid (identity "
                   "rotation, centroids matched)")
      ->capture_default_str();
}

// --max-views and --re-view, shared by bench and trial.
void AddReViewFlags(CLI::App* command, grasp::ReViewOptions* re_view, std::string* policy) {
  command
      ->add_option("--max-views", re_view->max_views,
                   "Views of the target at most, the first included: the camera moves and looks "
                   "again while a view is not good enough to grasp from (ReViewReason); 1 = the "
                   "first view only")
      ->capture_default_str();
  command
      ->add_option("--re-view", *policy,
                   "How the camera moves for another view: nbv (the candidate view where the "
                   "open pose hypotheses differ most, the grasp region shows and the target is "
                   "large) or simple (orbit by 60 degrees, or step closer)")
      ->capture_default_str();
}

// Applies --methods and --baseline-start to `trial`.
void ApplyMethodFlags(const std::string& methods, const std::string& baseline_start,
                      grasp::TrialOptions* trial) {
  trial->methods = grasp::ParseTrialMethods(methods, "--methods");
  trial->detector.baseline_start = ParseBaselineStart(baseline_start, "--baseline-start");
}

bool Runs(const grasp::TrialOptions& trial, RegistrationMethod method) {
  return std::find(trial.methods.begin(), trial.methods.end(), method) != trial.methods.end();
}

struct BenchFlags {
  grasp::BenchOptions bench;
  std::string camera = sim::kDefaultCameraPreset;
  std::vector<std::string> objects_dirs;
  std::string json_out, jsonl_out, shard = "0/1";
  grasp::BenchClassifierOptions classifier;
  std::string save_classifier, save_paper_classifier;
  std::string methods = "all", baseline_start = "upright";
  std::string re_view = "nbv";
  std::string fail_under, junit_out;
  std::string report_dir;
};

// --fail-under and --junit, shared by bench and merge (a sharded bench is gated after merge).
void AddGateFlags(CLI::App* command, std::string* fail_under, std::string* junit_out) {
  command->add_option(
      "--fail-under", *fail_under,
      "Exit 1 where an object's figure is under its floor: comma-separated "
      "[OBJECT:]NAME=FLOOR, NAME a figure of the JSON's classes "
      "(grasp_success.oracle) or grasp, oracle, jaccard, pose, strict_pose, re_view_grasp, "
      "accuracy (e.g. grasp=0.9,jaccard=0.8)");
  command->add_option("--junit", *junit_out,
                      "Write the --fail-under verdicts as JUnit XML here (a test case per object "
                      "and gate)");
}

// Refuses the gate flags before any work: malformed gates, figures the table will not hold, a
// JUnit file without gates or in a missing directory.
std::vector<Gate> CheckedGates(const std::string& fail_under, const std::string& junit_out,
                               const json& config) {
  if (fail_under.empty()) {
    if (!junit_out.empty()) throw InputError(junit_out, "--junit", "needs --fail-under's gates");
    return {};
  }
  std::vector<Gate> gates = ParseGates(fail_under, "--fail-under");
  ValidateGates(gates, config, "--fail-under");
  if (!junit_out.empty() && !fs::path(junit_out).parent_path().empty() &&
      !fs::is_directory(fs::path(junit_out).parent_path())) {
    throw InputError(junit_out, "--junit", "the output's directory does not exist");
  }
  return gates;
}

// After every output is written: the verdicts into the JUnit file, a line per failed gate on
// stderr, and exit status 1 where any failed.
void ApplyGateFlags(const std::vector<Gate>& gates, const std::string& junit_out,
                    const json& table) {
  if (gates.empty()) return;
  const std::vector<GateVerdict> verdicts = ApplyGates(gates, table);
  if (!junit_out.empty()) {
    WriteTextFileAtomically(junit_out, JunitXml(verdicts, "meshgrasp bench"));
  }
  std::fflush(stdout);  // the table before the verdicts, wherever stdout and stderr go
  int failed = 0;
  for (const GateVerdict& verdict : verdicts) {
    if (verdict.passed) continue;
    ++failed;
    std::fprintf(stderr, "gate failed: %s\n", verdict.message.c_str());
  }
  if (failed > 0) {
    throw Failed{1, std::to_string(failed) + " of " + std::to_string(verdicts.size()) +
                        " gates failed (--fail-under " + gates.front().spec +
                        (gates.size() > 1 ? ",..." : "") + ")"};
  }
  std::printf("gates: all %zu passed\n", verdicts.size());
}

void AddBenchFlags(CLI::App* command, BenchFlags* flags) {
  grasp::TrialOptions& trial = flags->bench.trial;
  flags->bench.jobs = 0;  // the command's default: every core
  command
      ->add_option("--jobs", flags->bench.jobs,
                   "Trials (and the classifier's training scenes) in parallel, each worker with "
                   "its own world and renderer (0: every core); the results are the same for any "
                   "number")
      ->capture_default_str();
  command->add_option("--trials-per-object", flags->bench.trials_per_object, "Trials per object")
      ->capture_default_str();
  command->add_option("--seed", flags->bench.seed, "Seed of the whole bench")
      ->capture_default_str();
  command->add_option("--camera", flags->camera, "Camera preset or FILE.json")
      ->capture_default_str();
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->add_option("--json", flags->json_out, "Write the table as JSON here");
  command->add_option("--jsonl", flags->jsonl_out, "Write one JSON line per trial here");
  command->add_option("--shard", flags->shard, "Run only shard I of K (0 <= I < K)")
      ->capture_default_str();
  command
      ->add_option("--max-other-objects", trial.max_other_objects,
                   "Other library objects per scene: 0..N")
      ->capture_default_str();
  command
      ->add_option("--max-distractors", trial.max_distractors,
                   "Distractor primitives per scene: 0..N")
      ->capture_default_str();
  AddPerceptionFlags(command, &trial.detector);
  AddAppearanceFlags(command, &trial.appearance);
  command->add_flag("--stable-poses", trial.stable_poses,
                    "Objects rest in their stable poses, as often as they land in each (the "
                    "annotation's, else the mesh's): a mug on its side, a box on its large face");
  AddClassifierFlags(command, &flags->classifier, &flags->save_classifier);
  command->add_option("--save-paper-classifier", flags->save_paper_classifier,
                      "Write the paper column's trained grey-HOG classifier here");
  AddMethodFlags(command, &flags->methods, &flags->baseline_start);
  AddReViewFlags(command, &trial.re_view, &flags->re_view);
  AddGateFlags(command, &flags->fail_under, &flags->junit_out);
  command->add_option("--report", flags->report_dir,
                      "Write an HTML report into this directory (created): Table 1, plots, and a "
                      "gallery of the failed trials' frames (saved only when asked for)");
}

// Prepares --report's directory before any trial: its parent must exist; the frames of an earlier
// run are removed unless this run resumes one (`resuming`: their trials are kept).
void PrepareReportDir(const std::string& dir, bool resuming) {
  const fs::path path(dir);
  if (!path.parent_path().empty() && !fs::is_directory(path.parent_path())) {
    throw InputError(dir, "--report", "the report's parent directory does not exist");
  }
  std::error_code error;
  if (fs::exists(path) && !fs::is_directory(path)) {
    throw InputError(dir, "--report", "exists and is not a directory");
  }
  if (!resuming) fs::remove_all(path / "trials", error);
  fs::create_directories(path / "trials", error);
  if (error) throw InputError(dir, "--report", "cannot create the directory: " + error.message());
}

// The frames of a trial the report shows (ReportKeepsFrames), from the worker that ran it.
void SaveReportFrames(const std::string& dir, const ObjectLibrary& library, const json& config,
                      const grasp::BenchTrialSpec& spec, const grasp::TrialResult& result,
                      const grasp::TrialArtifacts& artifacts, grasp::TrialRunner& runner) {
  const json record = TrialJson(result, spec.index, config);
  if (!ReportKeepsFrames(record)) return;
  const ObjectModel& model = library.Get(spec.object, "object");
  const RgbdFrame& frame = artifacts.frame.frame;
  TrialPictures pictures;
  pictures.frame = &frame;
  pictures.overlay_rgb =
      DrawDetectionOverlay(frame, artifacts.detections, &runner.database(), &library, &model);
  pictures.model_points = runner.database().Get(model).error_points_O;
  pictures.X_CO_truth = artifacts.frame.X_CO.at(0);
  pictures.X_CO_estimate = RecordedEstimate(record);
  pictures.instance = &artifacts.frame.instance;
  WriteTrialPictures((fs::path(dir) / TrialFramesPath(record)).string(), pictures);
}

// The bench's configuration, copied into every trial record (without the shard).
json BenchConfig(const BenchFlags& flags, const ObjectLibrary& library) {
  const grasp::TrialOptions& trial = flags.bench.trial;
  json config = {{"seed", flags.bench.seed},
                 {"trials_per_object", flags.bench.trials_per_object},
                 {"camera", flags.camera},
                 {"max_other_objects", trial.max_other_objects},
                 {"max_distractors", trial.max_distractors},
                 {"grip_force_n", trial.gripper.grip_force_n},
                 {"transfer_d_m", trial.detector.transfer.d_m},
                 {"upright_prior", trial.detector.upright_prior},
                 {"split_wall_sides", trial.detector.cloud.model_split_sides},
                 {"surface_samples", trial.detector.ransac.fast.polish.surface_samples},
                 {"appearance", AppearanceConfig(trial.appearance)},
                 {"baseline_start", ToString(trial.detector.baseline_start)},
                 {"methods", TrialMethodKeys(trial.methods)}};
  // Only when on, so that the JSONL files written before the option resume and merge as before.
  if (trial.stable_poses) config["stable_poses"] = true;
  if (trial.detector.colour_holes) config["colour_holes"] = true;
  if (trial.re_view.max_views > 1 && Runs(trial, RegistrationMethod::kProposed)) {
    config["re_view"] = {{"max_views", trial.re_view.max_views},
                         {"policy", grasp::ToString(trial.re_view.policy)}};
  }
  json objects = json::array();
  for (const ObjectModel& model : library.objects()) objects.push_back(model.name);
  config["objects"] = objects;
  return config;
}

// The classifier's part of the configuration; reports a trained one on stderr and saves it
// where --save-classifier asks.
json ClassifierConfig(const grasp::BenchClassifier& made, const BenchFlags& flags) {
  json config;
  if (!made.trained) {
    config = {{"source", "file"}, {"path", flags.classifier.path}};
    if (!flags.classifier.paper_path.empty()) config["paper_path"] = flags.classifier.paper_path;
    return config;
  }
  std::fprintf(stderr, "classifier: %zu crops from %d generated scenes, trained in %.1f s\n",
               made.crops, made.scenes, made.train_s);
  config = {{"source", "trained"},
            {"train_scenes", flags.classifier.train_scenes},
            {"train_seed", made.train_seed},
            {"features", made.classifier.features().Describe()}};
  if (flags.classifier.paper) config["paper_features"] = made.paper().features().Describe();
  if (!flags.save_classifier.empty()) made.classifier.Save(flags.save_classifier);
  if (!flags.save_paper_classifier.empty()) made.paper().Save(flags.save_paper_classifier);
  return config;
}

// SIGINT and SIGTERM while a bench runs: the handler records the signal, the trial loop stops
// before its next trial. The previous handlers come back when this goes out of scope.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = [](int signal) { received_ = signal; };
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static int Received() { return received_; }

 private:
  static inline volatile std::sig_atomic_t received_ = 0;
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

void RunBenchCommand(BenchFlags* flags) {
  // Everything that can be refused is checked before the first trial.
  if (flags->bench.trials_per_object < 1) {
    throw InputError("", "--trials-per-object", "must be at least 1");
  }
  flags->bench.shard = grasp::ParseBenchShard(flags->shard, "--shard");
  ApplyMethodFlags(flags->methods, flags->baseline_start, &flags->bench.trial);
  flags->bench.trial.re_view.policy = grasp::ParseReViewPolicy(flags->re_view, "--re-view");
  flags->classifier.paper = Runs(flags->bench.trial, RegistrationMethod::kPaper);
  const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
  flags->bench.trial.camera = flags->classifier.camera = flags->camera;
  flags->classifier.appearance = flags->bench.trial.appearance;
  flags->classifier.stable_poses = flags->bench.trial.stable_poses;
  flags->bench.trial.Validate();
  sim::LoadCameraPreset(flags->camera);
  for (const std::string& path : {flags->json_out, flags->jsonl_out}) {
    if (!path.empty() && !fs::path(path).parent_path().empty() &&
        !fs::is_directory(fs::path(path).parent_path())) {
      throw InputError(path, "", "the output's directory does not exist");
    }
  }

  json config = BenchConfig(*flags, library);
  const std::vector<Gate> gates = CheckedGates(flags->fail_under, flags->junit_out, config);
  if (flags->classifier.path.empty() && flags->classifier.train_scenes < 2) {
    throw InputError("", "--train-scenes", "must be at least 2");
  }
  if (!flags->report_dir.empty()) {
    PrepareReportDir(flags->report_dir, !flags->jsonl_out.empty() && fs::exists(flags->jsonl_out) &&
                                            fs::file_size(flags->jsonl_out) > 0);
    // A report's replay commands need the classifier the trials ran with: a trained one is kept
    // in the report's directory unless --save-classifier names another place.
    const fs::path dir(flags->report_dir);
    if (flags->classifier.path.empty() && flags->save_classifier.empty()) {
      flags->save_classifier = (dir / "classifier.yml").string();
    }
    if (flags->classifier.path.empty() && flags->classifier.paper &&
        flags->save_paper_classifier.empty()) {
      flags->save_paper_classifier = (dir / "paper-classifier.yml").string();
    }
  }
  ProgressReporter training("training scenes");
  flags->classifier.jobs = flags->bench.jobs;  // the training scenes on the trials' workers
  const grasp::BenchClassifier classifier = grasp::MakeBenchClassifier(
      library, flags->classifier, flags->bench.seed,
      [&training](int done, int total) { training.Update(done, total); });
  config["classifier"] = ClassifierConfig(classifier, *flags);

  // Lines are appended as trials finish, so that a run stopped (SIGINT, SIGTERM: after the
  // trial at hand) or killed keeps every finished trial; the same command resumes it, running
  // only the trials the file lacks.
  const std::vector<grasp::BenchTrialSpec> plan = grasp::PlanBenchTrials(
      library, flags->bench.trials_per_object, flags->bench.seed, flags->bench.shard);
  std::set<TrialKey> planned;
  for (const grasp::BenchTrialSpec& spec : plan) planned.insert({spec.object, spec.index});
  std::vector<json> trials;
  std::set<TrialKey> finished;
  std::ofstream jsonl;
  if (!flags->jsonl_out.empty()) {
    if (fs::exists(flags->jsonl_out)) {
      trials = ReadFinishedTrials(flags->jsonl_out, config);
      for (const json& record : trials) {
        const TrialKey key = KeyOf(record);
        if (planned.count(key) == 0) {
          throw InputError(flags->jsonl_out, "",
                           "trial " + key.first + " " + std::to_string(key.second) +
                               " is not one of this run's (another shard or trial count?)");
        }
        finished.insert(key);
      }
      if (!trials.empty()) {
        std::fprintf(stderr, "resuming %s: %zu of %zu trials already done\n",
                     flags->jsonl_out.c_str(), trials.size(), plan.size());
      }
    }
    jsonl.open(flags->jsonl_out, std::ios::app);
    if (!jsonl) throw InputError(flags->jsonl_out, "", "cannot write the trials file");
  }
  flags->bench.skip = [&finished](const grasp::BenchTrialSpec& spec) {
    return finished.count({spec.object, spec.index}) > 0;
  };
  const StopSignals stop_signals;
  flags->bench.stop = [] { return StopSignals::Received() != 0; };
  if (!flags->report_dir.empty()) {
    flags->bench.trial_artifacts =
        [&](const grasp::BenchTrialSpec& spec, const grasp::TrialResult& result,
            const grasp::TrialArtifacts& artifacts, grasp::TrialRunner& runner) {
          SaveReportFrames(flags->report_dir, library, config, spec, result, artifacts, runner);
        };
  }
  ProgressReporter progress("trials");
  // Each new trial is kept as its JSONL line until the table is made: a parsed record holds
  // several times its text's memory, and a long run would grow by it trial after trial.
  std::vector<std::string> lines;
  flags->bench.keep_trials = false;  // the records are all the table needs
  const grasp::BenchRun run = grasp::RunBench(
      library, &classifier.classifier, flags->bench,
      [&](const grasp::BenchTrial& trial, int done, int total) {
        lines.push_back(TrialJson(trial.result, trial.spec.index, config).dump());
        if (jsonl.is_open()) jsonl << lines.back() << "\n" << std::flush;
        progress.Update(done, total);
      },
      &classifier.paper());
  if (run.stopped) {
    throw Interrupted{StopSignals::Received(),
                      "stopped by signal " + std::to_string(StopSignals::Received()) + " after " +
                          std::to_string(trials.size() + lines.size()) + " of " +
                          std::to_string(plan.size()) + " trials" +
                          (flags->jsonl_out.empty() ? " (nothing kept: no --jsonl)"
                                                    : "; they are in " + flags->jsonl_out +
                                                          ", the same command resumes")};
  }
  for (std::string& line : lines) {
    trials.push_back(json::parse(line));
    std::string().swap(line);
  }
  json table_config = config;
  if (flags->bench.shard.count > 1) table_config["shard"] = flags->shard;
  const BenchTable table = AggregateTrials(trials, library, table_config);
  std::printf("meshgrasp bench: %zu trials (seed %llu, %s, renderer %s)\n\n%s", trials.size(),
              static_cast<unsigned long long>(flags->bench.seed), flags->camera.c_str(),
              run.renderer.c_str(), table.text.c_str());
  std::printf("Trial loop wall time %.1f s (%.2f trials/s)\n", run.loop_s,
              run.loop_s > 0 ? trials.size() / run.loop_s : 0.0);
  if (!flags->json_out.empty()) {
    WriteTextFileAtomically(flags->json_out, table.json.dump(2) + "\n");
  }
  if (!flags->report_dir.empty()) {
    HtmlReportOptions report;
    report.renderer = run.renderer;
    report.classifier = flags->classifier.path.empty() ? flags->save_classifier : "";
    report.paper_classifier =
        flags->classifier.paper_path.empty() ? flags->save_paper_classifier : "";
    WriteHtmlReport(flags->report_dir, table.json, trials, report);
    std::printf("report: %s\n", (fs::path(flags->report_dir) / "index.html").c_str());
  }
  ApplyGateFlags(gates, flags->junit_out, table.json);
}

// `meshgrasp trial`'s report: the scene, the segment and class, each method's registration and
// both grasps.
void PrintTrial(const grasp::TrialResult& result, const json& record) {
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
  for (const char* who : {"proposed", "paper", "oracle"}) {
    if (record["grasp"].contains(who)) grasp_line(who, record["grasp"][who]);
  }
  if (!record.contains("re_view")) return;
  const json& re_view = record["re_view"];
  const json& steps = re_view["steps"];
  for (size_t v = 0; v < steps.size(); ++v) {
    const json& step = steps[v];
    const std::string reason = step["reason"].get<std::string>();
    std::printf(
        "view %zu: camera %.2f m at %.0f deg, azimuth %.0f deg; %d pixels, fitness %.2f: %s\n",
        v + 1, step["camera_distance_m"].get<double>(), step["camera_elevation_deg"].get<double>(),
        step["camera_azimuth_deg"].get<double>(), step["segment_pixels"].get<int>(),
        step["fitness"].get<double>(),
        reason.empty() ? "good enough" : ("look again (" + reason + ")").c_str());
  }
  if (steps.size() > 1) {
    std::printf("re-view: grasped from view %d, %.0f ms more\n",
                re_view["final_view"].get<int>() + 1, re_view["extra_ms"].get<double>());
    grasp_line("re-view proposed", re_view["proposed"]);
    grasp_line("re-view oracle", re_view["oracle"]);
  }
}

}  // namespace

void RegisterBenchCommand(CLI::App& app) {
  auto flags = std::make_shared<BenchFlags>();
  CLI::App* command = app.add_subcommand(
      "bench",
      "The main job: randomised grasp trials per object; prints the paper's Table 1 "
      "with grasp success, pose success and stage timings");
  AddBenchFlags(command, flags.get());
  command->callback([flags]() { RunBenchCommand(flags.get()); });
}

void RegisterTrialCommand(CLI::App& app) {
  struct Flags {
    std::string object, save, classifier, paper_classifier, camera = sim::kDefaultCameraPreset;
    std::string methods = "all", baseline_start = "upright", re_view = "nbv";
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
  command->add_option("--paper-classifier", flags->paper_classifier,
                      "The paper column's grey-HOG classifier (bench --save-paper-classifier); "
                      "without it the paper column uses --classifier");
  AddMethodFlags(command, &flags->methods, &flags->baseline_start);
  AddReViewFlags(command, &flags->trial.re_view, &flags->re_view);
  AddPerceptionFlags(command, &flags->trial.detector);
  AddAppearanceFlags(command, &flags->trial.appearance);
  command->add_flag("--stable-poses", flags->trial.stable_poses,
                    "Objects rest in their stable poses (as bench --stable-poses)");
  command
      ->add_option("--max-other-objects", flags->trial.max_other_objects,
                   "Other library objects per scene (as bench's)")
      ->capture_default_str();
  command
      ->add_option("--max-distractors", flags->trial.max_distractors,
                   "Distractor primitives per scene (as bench's)")
      ->capture_default_str();
  command->add_option("--camera", flags->camera, "Camera preset or FILE.json")
      ->capture_default_str();
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    library.Get(flags->object, "--object");
    flags->trial.camera = flags->camera;
    ApplyMethodFlags(flags->methods, flags->baseline_start, &flags->trial);
    flags->trial.re_view.policy = grasp::ParseReViewPolicy(flags->re_view, "--re-view");
    std::optional<HogSvmClassifier> classifier, paper_classifier;
    if (!flags->classifier.empty()) {
      classifier.emplace(HogSvmClassifier::Load(flags->classifier));
      classifier->CheckClassesMatch(library);
    }
    if (!flags->paper_classifier.empty()) {
      paper_classifier.emplace(HogSvmClassifier::Load(flags->paper_classifier));
      paper_classifier->CheckClassesMatch(library);
    }
    grasp::TrialRunner runner(library, classifier ? &*classifier : nullptr, flags->trial,
                              paper_classifier ? &*paper_classifier : nullptr);
    grasp::TrialArtifacts artifacts;
    const grasp::TrialResult result = runner.Run(flags->object, flags->seed, &artifacts);
    json config = {{"trial", true},
                   {"camera", flags->camera},
                   {"classifier", flags->classifier.empty() ? "class given" : flags->classifier},
                   {"methods", TrialMethodKeys(flags->trial.methods)}};
    const json record = TrialJson(result, 0, config);

    PrintTrial(result, record);
    std::printf("%.0f ms\n", result.timing.trial_ms);

    if (!flags->save.empty()) {
      WriteRenderedFrame(artifacts.scene, artifacts.settled, artifacts.frame, library,
                         runner.RendererDescription(), flags->save);
      const RgbdFrame& frame = artifacts.frame.frame;
      const std::vector<std::uint8_t> overlay = DrawDetectionOverlay(
          frame, artifacts.detections, &runner.database(), &library, library.Find(flags->object));
      WriteColorPng((fs::path(flags->save) / "overlay.png").string(), frame.width(), frame.height(),
                    overlay);
      for (size_t v = 0; v < artifacts.views.size(); ++v) {
        // The re-view's further views, each in its own directory with its overlay.
        const std::string dir =
            (fs::path(flags->save) / ("view-" + std::to_string(v + 2))).string();
        const sim::SceneFrame& view = artifacts.views[v];
        WriteRenderedFrame(artifacts.scene, artifacts.settled, view, library,
                           runner.RendererDescription(), dir);
        WriteColorPng(
            (fs::path(dir) / "overlay.png").string(), view.frame.width(), view.frame.height(),
            DrawDetectionOverlay(view.frame, artifacts.view_detections[v], &runner.database(),
                                 &library, library.Find(flags->object)));
      }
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
    std::string json_out, fail_under, junit_out;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command =
      app.add_subcommand("merge", "Join the JSONL of bench shards into the table one run gives");
  command->add_option("trials", flags->inputs, "JSONL files from bench --jsonl")->required();
  command->add_option("--json", flags->json_out, "Write the table as JSON here");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  AddGateFlags(command, &flags->fail_under, &flags->junit_out);
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    std::vector<json> trials = ReadTrialLines(flags->inputs);
    const json config = trials.front()["config"];
    const std::vector<Gate> gates = CheckedGates(flags->fail_under, flags->junit_out, config);
    const size_t count = trials.size();
    const BenchTable table = AggregateTrials(std::move(trials), library, config);
    std::printf("meshgrasp merge: %zu trials from %zu files\n\n%s", count, flags->inputs.size(),
                table.text.c_str());
    if (!flags->json_out.empty()) {
      WriteTextFileAtomically(flags->json_out, table.json.dump(2) + "\n");
    }
    ApplyGateFlags(gates, flags->junit_out, table.json);
  });
}

void RegisterReportCommand(CLI::App& app) {
  struct Flags {
    std::vector<std::string> inputs, frames_dirs, objects_dirs;
    std::string out, classifier, paper_classifier;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "report", "Write the HTML report of bench JSONL (merged shards) into a directory");
  command->add_option("trials", flags->inputs, "JSONL files from bench --jsonl")->required();
  command->add_option("--out", flags->out, "The report's directory (created)")->required();
  command->add_option("--frames", flags->frames_dirs,
                      "A bench --report directory whose saved frames the gallery shows "
                      "(repeatable: one per shard)");
  command->add_option("--classifier", flags->classifier,
                      "The classifier the replay commands name (the bench's --save-classifier)");
  command->add_option("--paper-classifier", flags->paper_classifier,
                      "The paper column's classifier the replay commands name");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    for (const std::string& dir : flags->frames_dirs) {
      if (!fs::is_directory(dir)) throw InputError(dir, "--frames", "is not a directory");
    }
    std::vector<json> trials = ReadTrialLines(flags->inputs);
    const json config = trials.front()["config"];
    const BenchTable table = AggregateTrials(trials, library, config);
    // Frames already in the report's own directory (report --out DIR --frames DIR) stay there;
    // the others are copied in, so that the site stands alone.
    std::vector<std::string> sources;
    bool frames_in_place = false;
    for (const std::string& dir : flags->frames_dirs) {
      std::error_code error;
      const bool in_place = fs::equivalent(dir, flags->out, error);
      frames_in_place = frames_in_place || in_place;
      if (!in_place) sources.push_back(dir);
    }
    PrepareReportDir(flags->out, /*resuming=*/frames_in_place);
    int copied = 0;
    for (const json& record : trials) {
      for (const std::string& dir : sources) {
        const fs::path from = fs::path(dir) / TrialFramesPath(record);
        if (!fs::is_directory(from)) continue;
        const fs::path to = fs::path(flags->out) / TrialFramesPath(record);
        fs::create_directories(to);
        fs::copy(from, to, fs::copy_options::overwrite_existing | fs::copy_options::recursive);
        ++copied;
        break;
      }
    }
    HtmlReportOptions report;
    report.classifier = flags->classifier;
    report.paper_classifier = flags->paper_classifier;
    WriteHtmlReport(flags->out, table.json, trials, report);
    std::printf("meshgrasp report: %zu trials from %zu files, frames of %d\nreport: %s\n",
                trials.size(), flags->inputs.size(), copied,
                (fs::path(flags->out) / "index.html").c_str());
  });
}

}  // namespace meshgrasp::tools
