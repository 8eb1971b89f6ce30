#include "perception/classification/hog_svm_classifier.h"

#include <algorithm>
#include <map>

#include "perception/core/error.h"

namespace meshgrasp {

void HogSvmOptions::Validate() const {
  features.Validate();
  svm.Validate();
}

HogSvmClassifier::HogSvmClassifier(ClassifierModel model, std::string path)
    : model_(std::move(model)), path_(std::move(path)) {}

HogSvmClassifier HogSvmClassifier::Train(const std::vector<LabelledCrop>& crops,
                                         const std::vector<int>& class_ids,
                                         const std::vector<std::string>& class_names,
                                         const HogSvmOptions& options) {
  options.Validate();
  MESHGRASP_DEMAND(class_ids.size() == class_names.size() && !class_ids.empty());
  ClassifierModel model;
  model.features = options.features;
  model.class_ids = class_ids;
  model.class_names = class_names;
  FeatureMatrix features;
  for (const LabelledCrop& crop : crops) {
    features.AppendRow(ComputeFeatureRow(options.features, crop));
  }
  for (size_t c = 0; c < class_ids.size(); ++c) {
    std::vector<bool> positive(crops.size());
    int positives = 0;
    for (size_t i = 0; i < crops.size(); ++i) {
      positive[i] = crops[i].class_id == class_ids[c];
      positives += positive[i];
    }
    if (positives == 0 || positives == static_cast<int>(crops.size())) {
      throw InputError("", "training data",
                       "class '" + class_names[c] + "' (id " + std::to_string(class_ids[c]) +
                           ") needs positive and negative samples, has " +
                           std::to_string(positives) + " of " + std::to_string(crops.size()));
    }
    model.svms.push_back(TrainLinearSvm(features, positive, options.svm));
  }
  return HogSvmClassifier(std::move(model), "");
}

HogSvmClassifier HogSvmClassifier::Load(const std::string& path) {
  return HogSvmClassifier(ReadClassifierModelFile(path), path);
}

void HogSvmClassifier::Save(const std::string& path) const {
  WriteClassifierModelFile(model_, path);
}

ClassScore HogSvmClassifier::ClassifyCrop(const std::vector<std::uint8_t>& gray,
                                          const std::vector<std::uint8_t>& depth) const {
  LabelledCrop crop;
  crop.gray = gray;
  crop.depth = depth;
  return ClassifyCrop(crop);
}

ClassScore HogSvmClassifier::ClassifyCrop(const LabelledCrop& crop) const {
  return RankCrop(crop).front();
}

std::vector<ClassScore> HogSvmClassifier::RankCrop(const LabelledCrop& crop) const {
  const std::vector<float> row = ComputeFeatureRow(model_.features, crop);
  std::vector<ClassScore> ranked;
  for (size_t c = 0; c < model_.svms.size(); ++c) {
    ranked.push_back({model_.class_ids[c], model_.svms[c].Score(row)});
  }
  // Best first; a tie keeps the class order (the first class wins).
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const ClassScore& a, const ClassScore& b) { return a.score > b.score; });
  return ranked;
}

ClassScore HogSvmClassifier::Classify(const RgbdFrame& frame, const Segment& segment) const {
  return Rank(frame, segment).front();
}

std::vector<ClassScore> HogSvmClassifier::Rank(const RgbdFrame& frame,
                                               const Segment& segment) const {
  return RankCrop(MakeSegmentCrop(frame, segment));
}

ClassifierEvaluation HogSvmClassifier::Evaluate(const std::vector<LabelledCrop>& crops) const {
  const std::vector<int>& ids = model_.class_ids;
  ClassifierEvaluation evaluation;
  std::map<int, size_t> index;
  for (size_t c = 0; c < ids.size(); ++c) {
    index[ids[c]] = c;
    evaluation.classes.push_back({ids[c], model_.class_names[c], 0, 0});
  }
  evaluation.confusion.assign(ids.size(), std::vector<int>(ids.size(), 0));
  int correct = 0;
  for (const LabelledCrop& crop : crops) {
    const auto truth = index.find(crop.class_id);
    if (truth == index.end()) continue;
    const int predicted = ClassifyCrop(crop).class_id;
    ++evaluation.classes[truth->second].samples;
    if (predicted == crop.class_id) {
      ++evaluation.classes[truth->second].correct;
      ++correct;
    }
    ++evaluation.confusion[truth->second][index.at(predicted)];
  }
  evaluation.overall_accuracy = crops.empty() ? 0.0 : static_cast<double>(correct) / crops.size();
  return evaluation;
}

void HogSvmClassifier::CheckClassesMatch(const ObjectLibrary& library) const {
  const std::vector<int>& ids = model_.class_ids;
  for (size_t c = 0; c < ids.size(); ++c) {
    if (ids[c] == 0) continue;
    const ObjectModel* model = library.FindClass(ids[c]);
    if (model == nullptr || model->name != model_.class_names[c]) {
      throw InputError(path_, "class_names",
                       "trained for class " + std::to_string(ids[c]) + " '" +
                           model_.class_names[c] + "', which the loaded objects do not have");
    }
  }
  for (const ObjectModel& model : library.objects()) {
    if (std::find(ids.begin(), ids.end(), model.class_id) == ids.end()) {
      throw InputError(path_, "class_ids",
                       "not trained for object '" + model.name + "' (class " +
                           std::to_string(model.class_id) + ")");
    }
  }
}

}  // namespace meshgrasp
