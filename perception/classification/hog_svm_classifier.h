#pragma once
// The paper's Classifier_obj (sections 4 and 5.1): HOG features (Dalal and Triggs 2005) of a
// segment's bounding box resized to 64 x 64, and N+1 linear SVMs one-versus-rest, the indoor
// background being class 0. The crops are made in segment_crop.h, the feature rows in
// classifier_features.h, the SVMs in linear_svm.h, and the model is read and written by
// classifier_model_file.h.

#include <string>
#include <vector>

#include "perception/classification/classifier_features.h"
#include "perception/classification/classifier_model_file.h"
#include "perception/classification/linear_svm.h"
#include "perception/classification/segment_classifier.h"
#include "perception/classification/segment_crop.h"
#include "perception/model/object_library.h"

namespace meshgrasp {

struct HogSvmOptions {
  /// Which features the SVMs see; the default adds every one of this project's features to the
  /// paper's grey HOG (ClassifierFeatures::Paper() is the paper's).
  ClassifierFeatures features;
  LinearSvmOptions svm;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

struct ClassAccuracy {
  int class_id = 0;
  std::string name;
  int samples = 0;
  int correct = 0;
  double Accuracy() const { return samples > 0 ? static_cast<double>(correct) / samples : 0.0; }
};

struct ClassifierEvaluation {
  std::vector<ClassAccuracy> classes;       ///< in class-id order, background first
  std::vector<std::vector<int>> confusion;  ///< [true][predicted], same order as `classes`
  double overall_accuracy = 0.0;
};

class HogSvmClassifier : public SegmentClassifier {
 public:
  /// Trains one linear SVM per class (one versus rest) on `crops`. `class_ids` lists the classes
  /// with 0 (background) first, `class_names` their names. Throws InputError when a class has no
  /// samples, or every sample is of that class.
  static HogSvmClassifier Train(const std::vector<LabelledCrop>& crops,
                                const std::vector<int>& class_ids,
                                const std::vector<std::string>& class_names,
                                const HogSvmOptions& options = {});

  /// Loads a model file written by Save (ReadClassifierModelFile: older formats too). Throws
  /// InputError naming the file (and the field) for a missing, corrupt or foreign file.
  static HogSvmClassifier Load(const std::string& path);
  /// Writes the model to one YAML file, atomically (WriteClassifierModelFile).
  void Save(const std::string& path) const;

  /// Refuses (InputError naming the model file) a model trained for other classes than the
  /// library's objects: every class of the model must be in the library under the same id and
  /// name, and every library object must be a class of the model.
  void CheckClassesMatch(const ObjectLibrary& library) const;

  /// The class with the largest SVM decision value, and that value as the score.
  /// Throws InputError for a model that needs what the crop lacks (depth, or the box size: use
  /// the LabelledCrop form for such a model).
  ClassScore ClassifyCrop(const std::vector<std::uint8_t>& gray,
                          const std::vector<std::uint8_t>& depth) const;
  ClassScore ClassifyCrop(const LabelledCrop& crop) const;
  ClassScore Classify(const RgbdFrame& frame, const Segment& segment) const override;
  /// Every class with its SVM decision value, best first.
  std::vector<ClassScore> RankCrop(const LabelledCrop& crop) const;
  std::vector<ClassScore> Rank(const RgbdFrame& frame, const Segment& segment) const override;

  ClassifierEvaluation Evaluate(const std::vector<LabelledCrop>& crops) const;

  const ClassifierModel& model() const { return model_; }
  const ClassifierFeatures& features() const { return model_.features; }
  const std::vector<int>& class_ids() const { return model_.class_ids; }
  const std::vector<std::string>& class_names() const { return model_.class_names; }
  /// The file it was loaded from; empty when trained.
  const std::string& path() const { return path_; }

 private:
  HogSvmClassifier(ClassifierModel model, std::string path);

  ClassifierModel model_;
  std::string path_;
};

}  // namespace meshgrasp
