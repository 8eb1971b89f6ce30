// `meshgrasp datagen` (synthetic BOP dataset + crops) and `meshgrasp train` (HOG + linear SVM).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "perception/classification/crop_selection.h"
#include "perception/classification/hog_svm_classifier.h"
#include "perception/classification/training_crops.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "sim/dataset/dataset_generation.h"
#include "tools/commands.h"

namespace meshgrasp::tools {

ProgressReporter::ProgressReporter(std::string label)
    : label_(std::move(label)),
      terminal_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()) {}

void ProgressReporter::Update(int done, int total) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int percent = total > 0 ? 100 * done / total : 100;
  if (terminal_) {
    const int filled = percent * 30 / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d %3d%% %.0fs", label_.c_str(), filled,
                 "==============================", 30 - filled, "", done, total, percent, elapsed);
    if (done == total) std::fprintf(stderr, "\n");
  } else if (percent / 10 != last_decile_ || done == total) {
    // Not a terminal (a log, CI): a line per tenth instead of a redrawn bar.
    last_decile_ = percent / 10;
    std::fprintf(stderr, "%s %d/%d (%d%%, %.0f s)\n", label_.c_str(), done, total, percent,
                 elapsed);
  }
}

void AddAppearanceFlags(CLI::App* command, sim::AppearanceRandomization* appearance) {
  command->add_flag(
      "--textures", [appearance](std::int64_t) { appearance->textures = true; },
      "Procedural table and object patterns (wood, checker, speckle, label bands)");
  command->add_flag(
      "--extra-lights", [appearance](std::int64_t) { appearance->lights = true; },
      "A colour temperature for the light and up to two more lights");
  command->add_flag(
      "--camera-effects", [appearance](std::int64_t) { appearance->camera_effects = true; },
      "Exposure, white balance, blur, noise and a colour image 0..2 px off the depth image");
  command->add_flag(
      "--room", [appearance](std::int64_t) { appearance->room = true; },
      "A room around the table: its legs, a floor, walls, shelves, furniture and boxes on it");
  command->add_flag(
      "--randomize-appearance",
      [appearance](std::int64_t) { *appearance = sim::AppearanceRandomization::All(); },
      "All four");
}

nlohmann::json AppearanceConfig(const sim::AppearanceRandomization& appearance) {
  nlohmann::json config = nlohmann::json::object();
  for (const auto& [name, on] : appearance.Fields()) config[name] = on;
  return config;
}

void RegisterDatagenCommand(CLI::App& app) {
  struct Flags {
    sim::DatasetOptions options;
    std::vector<std::string> objects_dirs;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command = app.add_subcommand(
      "datagen", "Render randomised scenes into a BOP-format dataset with the classifier's crops");
  command->add_option("--out", flags->options.out, "Dataset directory")->required();
  command->add_option("--scenes", flags->options.scenes, "Number of scenes")->required();
  command->add_option("--seed", flags->options.seed, "Seed of the dataset")->required();
  command->add_option("--camera", flags->options.camera, "Camera preset or FILE.json")
      ->capture_default_str();
  command->add_option("--views", flags->options.views_per_scene, "Views per scene")
      ->capture_default_str();
  AddAppearanceFlags(command, &flags->options.appearance);
  command
      ->add_option("--tumble", flags->options.tumble_fraction,
                   "Share of objects released in a random orientation, to rest on any stable "
                   "face (a mug on its side, a box on its large face)")
      ->capture_default_str();
  command
      ->add_option("--supports", flags->options.support_fraction,
                   "Share of scenes whose target stands on a stand or a tray of its own")
      ->capture_default_str();
  command->add_flag("--stable-poses", flags->options.stable_poses,
                    "Objects rest in their stable poses, as often as they land in each");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  flags->options.jobs = 0;  // the command's default: every core
  command
      ->add_option("--jobs", flags->options.jobs,
                   "Scenes generated at once, each worker with its own renderer (0: every "
                   "core); the dataset is the same for any number")
      ->capture_default_str();
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    ProgressReporter progress("datagen");
    const sim::DatasetReport report =
        sim::GenerateDataset(library, flags->options,
                             [&progress](int done, int total) { progress.Update(done, total); });
    std::printf(
        "%d scenes written, %d already complete; %d images, %d crops in %.1f s "
        "(%.2f images/s)\n",
        report.scenes_written, report.scenes_skipped, report.images, report.crops, report.seconds,
        report.seconds > 0 ? report.images / report.seconds : 0.0);
  });
}

namespace {

void PrintEvaluation(const ClassifierEvaluation& evaluation) {
  std::printf("%-12s %8s %10s\n", "class", "samples", "accuracy");
  for (const ClassAccuracy& c : evaluation.classes) {
    std::printf("%-12s %8d %9.2f%%\n", c.name.c_str(), c.samples, 100.0 * c.Accuracy());
  }
  std::printf("overall accuracy %.2f%%\n\nconfusion (rows: true, columns: predicted)\n%-12s",
              100.0 * evaluation.overall_accuracy, "");
  for (const ClassAccuracy& c : evaluation.classes) std::printf(" %10s", c.name.c_str());
  std::printf("\n");
  for (size_t r = 0; r < evaluation.classes.size(); ++r) {
    std::printf("%-12s", evaluation.classes[r].name.c_str());
    for (int count : evaluation.confusion[r]) std::printf(" %10d", count);
    std::printf("\n");
  }
}

// The three held-out tables: every crop (fragments included: a cup's rim, a bottle's cap); per
// object, the paper's test samples (each object in each held-out image by its segment holding
// most of it, and every background segment); and per object for objects wholly in the frame.
void PrintHeldOutEvaluations(const HogSvmClassifier& classifier,
                             const std::vector<LabelledCrop>& test) {
  PrintEvaluation(classifier.Evaluate(test));
  int unknown = 0;
  const std::vector<LabelledCrop> objects = PerObjectCrops(test, &unknown);
  std::printf(
      "\nper object (each object in each held-out image by its segment holding most of "
      "it, and every background segment): %zu samples",
      objects.size());
  if (unknown > 0) std::printf(" (%d object crops without an object index left out)", unknown);
  std::printf("\n");
  PrintEvaluation(classifier.Evaluate(objects));
  // Most errors left are objects cut by the image's edge (a lying bottle whose neck is out of
  // the frame is a can-sized cylinder); the objects wholly in the frame apart, as KITTI's
  // untruncated objects.
  std::vector<LabelledCrop> in_frame;
  for (const LabelledCrop& crop : objects) {
    if (!crop.at_border) in_frame.push_back(crop);
  }
  std::printf(
      "\nper object, those not cut by the image's edge (their segment's box inside the "
      "image): %zu of %zu samples\n",
      in_frame.size(), objects.size());
  PrintEvaluation(classifier.Evaluate(in_frame));
}

template <typename... Values>
std::string Format(const char* format, Values... values) {
  const int size = std::snprintf(nullptr, 0, format, values...);
  std::string text(static_cast<size_t>(size) + 1, '\0');
  std::snprintf(text.data(), text.size(), format, values...);
  text.pop_back();
  return text;
}

// The misclassified held-out crops as CSV, with what the features saw of each.
void WriteMisclassifiedCsv(const HogSvmClassifier& classifier,
                           const std::vector<LabelledCrop>& test, const std::string& path) {
  std::string csv =
      "scene,crop,true,predicted,score,width_m,height_m,extent0_m,extent1_m,extent2_m,"
      "top_height_m\n";
  for (const LabelledCrop& crop : test) {
    const ClassScore result = classifier.ClassifyCrop(crop);
    if (result.class_id == crop.class_id) continue;
    csv += Format("%s,%s,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", crop.scene.c_str(),
                  crop.name.c_str(), crop.class_id, result.class_id, result.score, crop.width_m,
                  crop.height_m, crop.extents_m[0], crop.extents_m[1], crop.extents_m[2],
                  crop.top_height_m);
  }
  WriteTextFileAtomically(path, csv);
}

struct TrainFlags {
  std::string data, out;
  double test_fraction = 0.33;
  std::uint64_t seed = 0;
  bool grey_only = false;
  HogSvmOptions options;
  std::string errors;
  std::vector<std::string> objects_dirs;
};

void AddTrainFlags(CLI::App* command, TrainFlags* flags) {
  command->add_option("--data", flags->data, "Dataset directory (BOP format)")->required();
  command->add_option("--out", flags->out, "Model file to write (YAML)")->required();
  command->add_option("--test-fraction", flags->test_fraction, "Share of scenes held out")
      ->capture_default_str();
  command->add_option("--seed", flags->seed, "Seed of the train/test split")->capture_default_str();
  command->add_flag("--grey-only", flags->grey_only,
                    "The paper's features: HOG of the grey crop only (default adds HOG of the "
                    "depth relief, HOG of the context around the box, the box's metric size, the "
                    "segment's 3D extents and height above the table)");
  command->add_option("--c", flags->options.svm.c, "SVM soft-margin weight C")
      ->capture_default_str();
  ClassifierFeatures& features = flags->options.features;
  command->add_flag(
      "--no-size", [&features](std::int64_t) { features.size = false; },
      "Leave out the segment's metric box size");
  command->add_flag(
      "--no-extents", [&features](std::int64_t) { features.extents = false; },
      "Leave out the segment's 3D extents (for a dataset without crops_mask/)");
  command->add_flag(
      "--no-height", [&features](std::int64_t) { features.height = false; },
      "Leave out the segment's height above the support plane");
  command->add_flag(
      "--no-context", [&features](std::int64_t) { features.context = false; },
      "Leave out HOG of the context around the box");
  command
      ->add_option("--size-weight", features.size_weight,
                   "Scale of the size features against HOG's")
      ->capture_default_str();
  command
      ->add_option("--max-iterations", flags->options.svm.max_iterations,
                   "Most solver iterations per SVM")
      ->capture_default_str();
  command->add_flag("--balance", flags->options.svm.balance_classes,
                    "Weight positives and negatives equally in each SVM");
  command->add_option("--errors", flags->errors,
                      "Write the misclassified held-out crops to this CSV file");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
}

void RunTrain(const TrainFlags& flags) {
  const ObjectLibrary library = LoadDefaultObjectLibrary(flags.objects_dirs);
  const auto start = std::chrono::steady_clock::now();
  const TrainingCrops data = LoadTrainingCrops(flags.data, TrainingCropOptions{});
  const auto loaded = std::chrono::steady_clock::now();
  std::vector<LabelledCrop> train, test;
  SplitByScene(data.crops, flags.test_fraction, flags.seed, &train, &test);
  std::vector<std::string> names;
  const std::vector<int> ids = ClassIds(library, &names);
  HogSvmOptions options = flags.options;
  if (flags.grey_only) {
    // The paper's features; the model file still records --size-weight as given.
    options.features = ClassifierFeatures::Paper();
    options.features.size_weight = flags.options.features.size_weight;
  }
  const HogSvmClassifier classifier = HogSvmClassifier::Train(train, ids, names, options);
  const auto trained = std::chrono::steady_clock::now();
  std::printf(
      "%zu crops from %d scenes (%d segmented here): %zu train, %zu test scenes' "
      "crops held out; loaded in %.1f s, trained in %.1f s\n\n",
      data.crops.size(), data.scenes, data.scenes_with_made_crops, train.size(), test.size(),
      std::chrono::duration<double>(loaded - start).count(),
      std::chrono::duration<double>(trained - loaded).count());
  PrintHeldOutEvaluations(classifier, test);
  if (!flags.errors.empty()) WriteMisclassifiedCsv(classifier, test, flags.errors);
  classifier.Save(flags.out);
  std::printf("\nwrote %s\n", flags.out.c_str());
}

}  // namespace

void RegisterTrainCommand(CLI::App& app) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* command = app.add_subcommand(
      "train", "Train the HOG + linear SVM classifier (N+1 classes) on a BOP-format dataset");
  AddTrainFlags(command, flags.get());
  command->callback([flags]() { RunTrain(*flags); });
}

}  // namespace meshgrasp::tools
