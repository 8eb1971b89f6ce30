// `meshgrasp evaluate`: the perception pipeline scored on a BOP-format dataset (real or
// synthetic), per object, in the bench's JSON shape.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "grasp/grasp_trial.h"
#include "perception/classification/hog_svm_classifier.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/evaluation/dataset_evaluation.h"
#include "tools/bench_report.h"
#include "tools/commands.h"

namespace meshgrasp::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct EvaluateFlags {
  DatasetEvaluationOptions evaluation;
  std::vector<std::string> objects_dirs;
  std::string obj_map, classifier, json_out, methods = "proposed", baseline_start = "upright";
  std::uint64_t seed = 0;
};

// The obj_ids each library object has in the dataset's map.
json ObjIdsOf(const ObjectMap& map, const ObjectModel& model) {
  json ids = json::array();
  for (const auto& [obj_id, mapped] : map) {
    if (mapped == &model) ids.push_back(obj_id);
  }
  return ids;
}

// The per-object entries of the bench's JSON shape (README, "How Table 1 is scored"); jaccard
// is null for an object without grasp regions.
json ClassesJson(const std::vector<ClassSummary>& classes, const ObjectMap& map, bool with_paper) {
  json out = json::array();
  for (const ClassSummary& c : classes) {
    const bool has_regions = !c.model->grasp_regions.empty();
    json pose, strict, jaccard, pose_jaccard;
    const MethodSummary* paper = nullptr;
    for (const MethodSummary& m : c.methods) {
      const char* key = MethodKey(m.method);
      pose[key] = m.pose_success;
      strict[key] = m.strict_pose_success;
      jaccard[key] = has_regions ? json(m.jaccard) : json(nullptr);
      pose_jaccard[key] = has_regions ? json(m.pose_jaccard) : json(nullptr);
      if (m.method == RegistrationMethod::kPaper) paper = &m;
    }
    json entry = {{"name", c.model->name},
                  {"obj_ids", ObjIdsOf(map, *c.model)},
                  {"samples", c.samples},
                  {"classification_accuracy", c.classification_accuracy},
                  {"svm_accuracy", c.classifier_accuracy},
                  {"segmentation_accuracy", c.segmentation_accuracy},
                  {"pose_success", pose},
                  {"strict_pose_success", strict},
                  {"jaccard", jaccard},
                  {"pose_jaccard", pose_jaccard},
                  {"samples_scored", c.samples_scored},
                  {"samples_without_visible_region", c.samples_without_visible_region},
                  {"regions_left_out", c.regions_left_out}};
    if (with_paper && paper != nullptr) {
      entry["paper_pipeline"] = {{"segmentation_accuracy", paper->segmentation_accuracy},
                                 {"classification_accuracy", paper->classification_accuracy}};
    }
    out.push_back(entry);
  }
  return out;
}

std::string Percent(double fraction) {
  char text[16];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
  return text;
}

// One row per object: samples, classification accuracy, then pose success (ADD-S), strict pose
// success and Jaccard per method.
void PrintTable(const std::vector<ClassSummary>& classes,
                const std::vector<RegistrationMethod>& methods) {
  const int width = 16;
  const auto section = [&](const char* title) {
    std::printf(" | %-*s", static_cast<int>(methods.size()) * width - 1, title);
  };
  std::printf("%-10s %7s %9s", "", "", "Classif.");
  section("Pose success (ADD-S)");
  section("Strict pose (5 deg, 1 cm)");
  section("Jaccard (Eq. 4)");
  std::printf("\n%-10s %7s %9s", "object", "samples", "accuracy");
  for (int s = 0; s < 3; ++s) {
    std::printf(" |");
    for (const RegistrationMethod method : methods) std::printf("%*s", width, MethodKey(method));
  }
  std::printf("\n");
  for (const ClassSummary& c : classes) {
    std::printf("%-10s %7d %9s", c.model->name.c_str(), c.samples,
                Percent(c.classification_accuracy).c_str());
    std::printf(" |");
    for (const MethodSummary& m : c.methods) {
      std::printf("%*s", width, Percent(m.pose_success).c_str());
    }
    std::printf(" |");
    for (const MethodSummary& m : c.methods) {
      std::printf("%*s", width, Percent(m.strict_pose_success).c_str());
    }
    std::printf(" |");
    for (const MethodSummary& m : c.methods) {
      if (c.model->grasp_regions.empty()) {
        std::printf("%*s", width, "-");
      } else {
        std::printf("%*.2f", width, m.jaccard);
      }
    }
    std::printf("\n");
  }
}

void RunEvaluate(EvaluateFlags* flags) {
  // Everything that can be refused is checked before the first image.
  DatasetEvaluationOptions& options = flags->evaluation;
  options.methods = grasp::ParseTrialMethods(flags->methods, "--methods");
  options.detector.baseline_start = ParseBaselineStart(flags->baseline_start, "--baseline-start");
  options.detector.seed = flags->seed;
  options.detector.ransac.seed = flags->seed;
  options.detector.segmentation.seed = flags->seed;
  options.Validate();
  if (!flags->json_out.empty() && !fs::path(flags->json_out).parent_path().empty() &&
      !fs::is_directory(fs::path(flags->json_out).parent_path())) {
    throw InputError(flags->json_out, "--json", "the output's directory does not exist");
  }
  const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
  for (const std::string& name : options.objects) library.Get(name, "--object");
  const ObjectMap map =
      flags->obj_map.empty() ? DefaultObjectMap(library) : ReadObjectMap(flags->obj_map, library);
  std::unique_ptr<HogSvmClassifier> svm;
  if (!flags->classifier.empty()) {
    svm = std::make_unique<HogSvmClassifier>(HogSvmClassifier::Load(flags->classifier));
    svm->CheckClassesMatch(library);
    const bool paper = std::find(options.methods.begin(), options.methods.end(),
                                 RegistrationMethod::kPaper) != options.methods.end();
    if (paper && svm->features().Describe() != ClassifierFeatures::Paper().Describe()) {
      throw InputError(flags->classifier, "features",
                       "the paper's pipeline classifies with HOG of the grey crop only, this "
                       "classifier sees " +
                           svm->features().Describe() +
                           " (train it with --grey-only, or leave paper out of --methods)");
    }
  }

  ProgressReporter progress("images");
  const DatasetEvaluation evaluation =
      EvaluateDataset(options, library, map, svm.get(),
                      [&progress](int done, int total) { progress.Update(done, total); });
  const std::vector<ClassSummary> classes = SummariseByClass(evaluation, library, options.methods);

  json objects = json::array();
  for (const std::string& name : options.objects) objects.push_back(name);
  const json config = {
      {"data", options.data},
      {"split", evaluation.split},
      {"methods", TrialMethodKeys(options.methods)},
      {"classes", svm != nullptr ? json{{"source", "classifier"}, {"path", flags->classifier}}
                                 : json{{"source", "given"}}},
      {"obj_map", flags->obj_map.empty() ? json("class ids") : json(flags->obj_map)},
      {"objects", objects},
      {"max_images", options.max_images},
      {"seed", flags->seed},
      {"baseline_start", ToString(options.detector.baseline_start)},
      {"min_visible_pixels", options.min_visible_pixels},
      {"min_object_fraction", options.min_object_fraction},
      {"min_truth_pixels", options.min_truth_pixels},
      {"matching", "the main segment holding most of the object's visible pixels with depth"}};
  const bool paper = std::find(options.methods.begin(), options.methods.end(),
                               RegistrationMethod::kPaper) != options.methods.end();
  const json out = {{"config", config},
                    {"classes", ClassesJson(classes, map, paper)},
                    {"dataset",
                     {{"scenes", evaluation.scenes},
                      {"images", evaluation.images},
                      {"images_total", evaluation.images_total},
                      {"gt_objects", evaluation.gt_objects},
                      {"samples", evaluation.samples.size()},
                      {"skipped",
                       {{"unmapped", evaluation.unmapped},
                        {"not_selected", evaluation.not_selected},
                        {"barely_visible", evaluation.barely_visible}}}}},
                    {"seconds", evaluation.seconds}};

  std::printf(
      "meshgrasp evaluate: %s/%s, %d of %d images in %d scenes; %zu samples of %d ground-truth "
      "objects (skipped: %d unmapped, %d not selected, %d under %d visible pixels); classes %s\n\n",
      options.data.c_str(), evaluation.split.c_str(), evaluation.images, evaluation.images_total,
      evaluation.scenes, evaluation.samples.size(), evaluation.gt_objects, evaluation.unmapped,
      evaluation.not_selected, evaluation.barely_visible, options.min_visible_pixels,
      svm != nullptr ? "from the classifier" : "given");
  PrintTable(classes, options.methods);
  std::printf(
      "\nA sample is a ground-truth object with a visible mask; its segment holds most of its "
      "visible pixels.\nPose figures register its true model (registration alone); Jaccard is 0 "
      "when misclassified, against the true pose's rectangles.\n%.1f s (%.2f images/s)\n",
      evaluation.seconds, evaluation.seconds > 0 ? evaluation.images / evaluation.seconds : 0.0);
  if (!flags->json_out.empty()) WriteTextFileAtomically(flags->json_out, out.dump(2) + "\n");
}

}  // namespace

void RegisterEvaluateCommand(CLI::App& app) {
  auto flags = std::make_shared<EvaluateFlags>();
  DatasetEvaluationOptions& options = flags->evaluation;
  CLI::App* command = app.add_subcommand(
      "evaluate",
      "Score the perception pipeline on a BOP-format dataset (real or synthetic): "
      "classification, pose success and grasp-region Jaccard per object");
  command
      ->add_option("--data", options.data,
                   "BOP dataset directory (SPLIT/SCENE/scene_camera.json, scene_gt.json, rgb/, "
                   "depth/, mask_visib/)")
      ->required();
  command->add_option("--split", options.split,
                      "Split folder: test, val, train or train_pbr (default: the first present "
                      "in that order)");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  command->add_option("--obj-map", flags->obj_map,
                      "JSON {\"OBJ_ID\": \"library object name\", ...} (default: obj_id k is "
                      "the library's class id k, as datagen writes)");
  CLI::Option* classifier =
      command->add_option("--classifier", flags->classifier,
                          "Classifier model file (meshgrasp train); without it each sample's "
                          "class is given");
  CLI::Option* object = command->add_option(
      "--object", options.objects,
      "Only this library object's samples, its class given (as detect --object); repeatable");
  object->excludes(classifier);
  command
      ->add_option("--methods", flags->methods,
                   "Methods scored, comma-separated: proposed, paper, icp-classic, "
                   "icp-withnormals, icp-nonlinear, prerejective (all = the first five)")
      ->capture_default_str();
  command
      ->add_option("--baseline-start", flags->baseline_start,
                   "The ICP baselines' start: upright or centroid (as bench)")
      ->capture_default_str();
  command->add_option("--json", flags->json_out, "Write the table as JSON here (bench's shape)");
  command
      ->add_option("--max-images", options.max_images,
                   "At most this many images, spread evenly over the split (0 = all)")
      ->capture_default_str();
  command
      ->add_option("--min-visible-pixels", options.min_visible_pixels,
                   "A ground-truth object with fewer visible pixels is no sample")
      ->capture_default_str();
  command->add_option("--seed", flags->seed, "Seed of the model sampling, segmentation and RANSAC")
      ->capture_default_str();
  command->callback([flags]() { RunEvaluate(flags.get()); });
}

}  // namespace meshgrasp::tools
