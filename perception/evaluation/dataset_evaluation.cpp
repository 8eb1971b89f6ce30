#include "perception/evaluation/dataset_evaluation.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/core/stopwatch.h"
#include "perception/frame/bop_dataset.h"

namespace meshgrasp {
namespace {

using nlohmann::json;

// An image of the split: its scene (index into the opened scenes) and number.
struct ImageRef {
  size_t scene = 0;
  int image = 0;
};

// The frame's segmentation by one pipeline's options, made when first asked for.
struct PipelineView {
  DetectorOptions options;
  std::optional<SegmentationResult> segmentation;

  const SegmentationResult& Segmentation(const RgbdFrame& frame) {
    if (!segmentation) segmentation = SegmentDepth(frame, options.segmentation);
    return *segmentation;
  }
};

bool Runs(const std::vector<RegistrationMethod>& methods, RegistrationMethod method) {
  return std::find(methods.begin(), methods.end(), method) != methods.end();
}

// The paper's pipeline on the sample, apart from the main one: its own segmentation and segment,
// the classifier's answer (no verification), its registration of the sample's true model.
SampleMethodResult DetectAsPaper(const RgbdFrame& frame, const std::vector<std::uint16_t>& labels,
                                 const ObjectModel& model, const SegmentClassifier* classifier,
                                 const DatasetEvaluationOptions& options, ModelDatabase* database,
                                 PipelineView* paper, Detection* detection) {
  SampleMethodResult result;
  result.method = RegistrationMethod::kPaper;
  const auto start = std::chrono::steady_clock::now();
  const SegmentationResult& segmentation = paper->Segmentation(frame);
  const ObjectSegment found =
      FindObjectSegment(segmentation, frame, labels, 1, options.min_object_fraction);
  result.segmented = found.segmented;
  if (!found.segmented) return result;
  const Segment& segment = segmentation.segments[found.segment];
  if (classifier != nullptr) {
    const std::vector<ClassScore> ranking = classifier->Rank(frame, segment);
    MESHGRASP_DEMAND(!ranking.empty());
    result.predicted_class = ranking.front().class_id;
  } else {
    result.predicted_class = model.class_id;
  }
  result.classified = result.predicted_class == model.class_id;
  const SegmentCloud cloud = MakeSegmentCloud(frame, segment, paper->options);
  *detection = DetectInSegment(frame, segmentation, found.segment, cloud, database->Get(model),
                               RegistrationMethod::kPaper, paper->options);
  result.register_ms = MillisecondsSince(start);
  return result;
}

// One sample: its segment, its class, every method's registration, scored.
void EvaluateSample(const RgbdFrame& frame, const BopObject& truth, const ObjectLibrary& library,
                    const SegmentClassifier* classifier, const DatasetEvaluationOptions& options,
                    ModelDatabase* database, PipelineView* main, PipelineView* paper,
                    EvaluationSample* sample) {
  const ObjectModel& model = *sample->model;
  std::vector<std::uint16_t> labels(truth.visible_mask.size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = truth.visible_mask[i] != 0;
  const PreparedModel& prepared = database->Get(model);
  const std::vector<TruthRegion> regions =
      TruthRegionsFromPose(prepared, truth.X_CO, frame, truth.visible_mask, main->options.transfer,
                           options.min_truth_pixels);
  sample->regions = static_cast<int>(regions.size());
  for (const TruthRegion& r : regions) sample->visible_regions += !r.hidden;

  const DetectorOptions& detector = main->options;
  const SegmentationResult& segmentation = main->Segmentation(frame);
  sample->segment = FindObjectSegment(segmentation, frame, labels, 1, options.min_object_fraction);
  SegmentCloud cloud;
  if (sample->segment.segmented) {
    const Segment& segment = segmentation.segments[sample->segment.segment];
    cloud = MakeSegmentCloud(frame, segment, detector);
    if (classifier != nullptr) {
      const std::vector<ClassScore> ranking = classifier->Rank(frame, segment);
      MESHGRASP_DEMAND(!ranking.empty());
      sample->classifier_correct = ranking.front().class_id == model.class_id;
      sample->predicted_class =
          DecideClass(ranking, frame, segmentation, cloud, library, database, detector).class_id;
    } else {
      sample->predicted_class = model.class_id;
      sample->classifier_correct = true;
    }
    sample->classified = sample->predicted_class == model.class_id;
  }

  // The proposed method first, the others on the segment it registered to (joined with the
  // split-off parts it joined), so that every method sees the same points; kPaper apart.
  std::vector<RegistrationMethod> order;
  if (Runs(options.methods, RegistrationMethod::kProposed)) {
    order.push_back(RegistrationMethod::kProposed);
  }
  for (const RegistrationMethod method : options.methods) {
    if (method != RegistrationMethod::kProposed) order.push_back(method);
  }
  SegmentCloud joined;
  const SegmentCloud* shared = &cloud;
  std::vector<SampleMethodResult> results;
  for (const RegistrationMethod method : order) {
    SampleMethodResult result;
    result.method = method;
    Detection detection;
    if (method == RegistrationMethod::kPaper) {
      result =
          DetectAsPaper(frame, labels, model, classifier, options, database, paper, &detection);
    } else if (sample->segment.segmented) {
      result.segmented = true;
      result.predicted_class = sample->predicted_class;
      result.classified = sample->classified;
      DetectionTiming timing;
      std::vector<int> merged;
      detection = DetectInSegment(frame, segmentation, sample->segment.segment, *shared, prepared,
                                  method, detector, &timing, &merged);
      result.register_ms = timing.register_ms;
      if (method == RegistrationMethod::kProposed && !merged.empty()) {
        joined = MakeSegmentCloud(
            frame, JoinSegments(segmentation, sample->segment.segment, merged), detector);
        shared = &joined;
      }
    }
    if (result.segmented) {
      result.registration = detection.registration;
      result.score = ScoreDetection(detection, prepared, truth.X_CO, regions);
      result.jaccard = result.classified ? result.score.pose_jaccard : 0.0;
    }
    results.push_back(std::move(result));
  }
  // The pipeline's pose check before a classified class stands (DetectWithClassifier), on the
  // proposed registration of the decided class to its segment: when it fails, the segment is
  // background for every method that takes this class.
  const auto proposed = std::find_if(results.begin(), results.end(), [](const auto& result) {
    return result.method == RegistrationMethod::kProposed;
  });
  if (classifier != nullptr && sample->classified && proposed != results.end()) {
    sample->pose_check =
        CheckRegisteredPose(frame, prepared, cloud, proposed->registration, detector);
    if (!sample->pose_check.passed) {
      sample->predicted_class = 0;
      sample->classified = false;
      for (SampleMethodResult& result : results) {
        if (result.method == RegistrationMethod::kPaper) continue;
        result.predicted_class = 0;
        result.classified = false;
        result.jaccard = 0.0;
      }
    }
  }
  for (const RegistrationMethod method : options.methods) {  // back in the options' order
    for (SampleMethodResult& result : results) {
      if (result.method == method) sample->methods.push_back(std::move(result));
    }
  }
}

}  // namespace

ObjectMap DefaultObjectMap(const ObjectLibrary& library) {
  ObjectMap map;
  for (const ObjectModel& model : library.objects()) map[model.class_id] = &model;
  return map;
}

ObjectMap ReadObjectMap(const std::string& path, const ObjectLibrary& library) {
  const json file = ReadJsonFile(path);
  const JsonObjectReader reader(path, file);
  ObjectMap map;
  for (const auto& [key, value] : file.items()) {
    const int obj_id = ParseBopKey(path, key, "an obj_id (a number)");
    const std::string name = reader.String(key);
    const ObjectModel* model = library.Find(name);
    if (model == nullptr) {
      std::string known;
      for (const ObjectModel& m : library.objects()) known += (known.empty() ? "" : ", ") + m.name;
      reader.Fail(key, "unknown object '" + name + "' (the library has " + known + ")");
    }
    map[obj_id] = model;
  }
  return map;
}

void DatasetEvaluationOptions::Validate() const {
  if (data.empty()) throw InputError("", "DatasetEvaluationOptions.data", "a dataset is needed");
  if (methods.empty()) {
    throw InputError("", "DatasetEvaluationOptions.methods", "must name a method");
  }
  for (const RegistrationMethod method : methods) {
    if (std::count(methods.begin(), methods.end(), method) > 1) {
      throw InputError("", "DatasetEvaluationOptions.methods",
                       std::string("lists '") + ToString(method) + "' twice");
    }
  }
  if (max_images < 0) {
    throw InputError("", "DatasetEvaluationOptions.max_images",
                     "must be >= 0, got " + std::to_string(max_images));
  }
  if (min_visible_pixels < 1) {
    throw InputError("", "DatasetEvaluationOptions.min_visible_pixels", "must be >= 1");
  }
  if (!(min_object_fraction > 0.0 && min_object_fraction <= 1.0)) {
    throw InputError("", "DatasetEvaluationOptions.min_object_fraction", "must be in (0, 1]");
  }
  if (min_truth_pixels < 1) {
    throw InputError("", "DatasetEvaluationOptions.min_truth_pixels", "must be >= 1");
  }
  detector.Validate();
}

DatasetEvaluation EvaluateDataset(const DatasetEvaluationOptions& options,
                                  const ObjectLibrary& library, const ObjectMap& object_map,
                                  const SegmentClassifier* classifier,
                                  const EvaluationProgress& progress) {
  options.Validate();
  for (const std::string& name : options.objects) library.Get(name, "--object");
  const auto start = std::chrono::steady_clock::now();
  DatasetEvaluation out;
  out.split = FindBopSplit(options.data, options.split);
  const std::pair<int, int> size = BopImageSize(options.data);
  std::vector<BopScene> scenes;
  std::vector<ImageRef> images;
  for (const std::string& dir : ListBopScenes(options.data, out.split)) {
    scenes.emplace_back(dir, size);
    for (const int image : scenes.back().images()) images.push_back({scenes.size() - 1, image});
  }
  out.scenes = static_cast<int>(scenes.size());
  out.images_total = static_cast<int>(images.size());
  if (options.max_images > 0 && options.max_images < out.images_total) {
    std::vector<ImageRef> spread;
    for (int i = 0; i < options.max_images; ++i) {
      spread.push_back(images[static_cast<size_t>(i) * images.size() / options.max_images]);
    }
    images = std::move(spread);
  }
  ModelDatabase database(options.detector);
  for (size_t k = 0; k < images.size(); ++k) {
    const BopImage image = scenes[images[k].scene].ReadImage(images[k].image);
    PipelineView main{options.detector, std::nullopt};
    PipelineView paper{PaperPipelineOptions(options.detector), std::nullopt};
    for (const BopObject& truth : image.objects) {
      ++out.gt_objects;
      const auto mapped = object_map.find(truth.obj_id);
      if (mapped == object_map.end() || mapped->second == nullptr) {
        ++out.unmapped;
        continue;
      }
      const ObjectModel* model = mapped->second;
      if (!options.objects.empty() && std::find(options.objects.begin(), options.objects.end(),
                                                model->name) == options.objects.end()) {
        ++out.not_selected;
        continue;
      }
      if (truth.visible_pixels < options.min_visible_pixels) {
        ++out.barely_visible;
        continue;
      }
      EvaluationSample sample;
      sample.scene = image.scene;
      sample.image = image.image;
      sample.gt_index = truth.index;
      sample.obj_id = truth.obj_id;
      sample.model = model;
      sample.visible_pixels = truth.visible_pixels;
      EvaluateSample(image.frame, truth, library, classifier, options, &database, &main, &paper,
                     &sample);
      out.samples.push_back(std::move(sample));
    }
    ++out.images;
    if (progress) progress(static_cast<int>(k + 1), static_cast<int>(images.size()));
  }
  out.seconds = MillisecondsSince(start) / 1000.0;
  return out;
}

std::vector<ClassSummary> SummariseByClass(const DatasetEvaluation& evaluation,
                                           const ObjectLibrary& library,
                                           const std::vector<RegistrationMethod>& methods) {
  const auto share = [](double count, int of) { return of > 0 ? count / of : 0.0; };
  std::vector<ClassSummary> classes;
  for (const ObjectModel& model : library.objects()) {
    ClassSummary summary;
    summary.model = &model;
    int classified = 0, classifier_correct = 0, segmented = 0;
    std::vector<MethodSummary> sums(methods.size());
    for (size_t m = 0; m < methods.size(); ++m) sums[m].method = methods[m];
    for (const EvaluationSample& sample : evaluation.samples) {
      if (sample.model != &model) continue;
      ++summary.samples;
      classified += sample.classified;
      classifier_correct += sample.classifier_correct;
      segmented += sample.segment.segmented;
      const bool has_region = sample.visible_regions > 0;
      if (has_region) {
        ++summary.samples_scored;
        summary.regions_left_out += sample.regions - sample.visible_regions;
      } else {
        ++summary.samples_without_visible_region;
      }
      for (const SampleMethodResult& result : sample.methods) {
        const size_t m = std::find(methods.begin(), methods.end(), result.method) - methods.begin();
        if (m == methods.size()) continue;
        sums[m].pose_success += result.score.pose_success;
        sums[m].strict_pose_success += result.score.strict_pose_success;
        sums[m].segmentation_accuracy += result.segmented;
        sums[m].classification_accuracy += result.classified;
        if (has_region) {
          sums[m].jaccard += result.jaccard;
          sums[m].pose_jaccard += result.score.pose_jaccard;
        }
      }
    }
    if (summary.samples == 0) continue;
    const int n = summary.samples;
    summary.classification_accuracy = share(classified, n);
    summary.classifier_accuracy = share(classifier_correct, n);
    summary.segmentation_accuracy = share(segmented, n);
    for (MethodSummary& s : sums) {
      s.pose_success = share(s.pose_success, n);
      s.strict_pose_success = share(s.strict_pose_success, n);
      s.segmentation_accuracy = share(s.segmentation_accuracy, n);
      s.classification_accuracy = share(s.classification_accuracy, n);
      s.jaccard = share(s.jaccard, summary.samples_scored);
      s.pose_jaccard = share(s.pose_jaccard, summary.samples_scored);
    }
    summary.methods = std::move(sums);
    classes.push_back(std::move(summary));
  }
  return classes;
}

}  // namespace meshgrasp
