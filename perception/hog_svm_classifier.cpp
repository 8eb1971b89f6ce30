#include "perception/hog_svm_classifier.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <opencv2/objdetect.hpp>
#include <set>

#include "perception/error.h"
#include "perception/random.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "meshgrasp-hog-svm-1";

// HOG as Dalal and Triggs: 16 px blocks of 2 x 2 cells of 8 px, 8 px block stride, 9 bins:
// (64/8 - 1)^2 = 49 blocks x 36 = 1764 features per crop.
cv::HOGDescriptor MakeHog() {
  return cv::HOGDescriptor(cv::Size(kCropSize, kCropSize), cv::Size(16, 16), cv::Size(8, 8),
                           cv::Size(8, 8), 9);
}

cv::Mat HogOf(const cv::HOGDescriptor& hog, const std::vector<std::uint8_t>& crop) {
  MESHGRASP_DEMAND(crop.size() == static_cast<size_t>(kCropSize * kCropSize));
  const cv::Mat image(kCropSize, kCropSize, CV_8UC1, const_cast<std::uint8_t*>(crop.data()));
  std::vector<float> descriptor;
  hog.compute(image, descriptor);
  return cv::Mat(descriptor, true).reshape(1, 1);
}

// One feature row: HOG of the grey crop, followed by HOG of the depth crop when used.
cv::Mat HogFeatures(const cv::HOGDescriptor& hog, bool use_depth,
                    const std::vector<std::uint8_t>& gray, const std::vector<std::uint8_t>& depth) {
  if (!use_depth) return HogOf(hog, gray);
  if (depth.empty()) {
    throw InputError("", "depth crop", "this classifier uses depth crops, and a crop has none");
  }
  cv::Mat row;
  cv::hconcat(HogOf(hog, gray), HogOf(hog, depth), row);
  return row;
}

}  // namespace

struct HogSvmClassifier::Impl {
  cv::HOGDescriptor hog = MakeHog();
  std::vector<cv::Ptr<cv::ml::SVM>> svms;  // one per class, same order as class_ids_
};

HogSvmClassifier::HogSvmClassifier() : impl_(std::make_unique<Impl>()) {}
HogSvmClassifier::HogSvmClassifier(HogSvmClassifier&&) noexcept = default;
HogSvmClassifier& HogSvmClassifier::operator=(HogSvmClassifier&&) noexcept = default;
HogSvmClassifier::~HogSvmClassifier() = default;

std::vector<std::uint8_t> CropSegment(const RgbdFrame& frame, int x, int y, int w, int h) {
  const int width = frame.width(), height = frame.height();
  const cv::Rect box = cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
  MESHGRASP_DEMAND(box.area() > 0);
  const cv::Mat rgb(height, width, CV_8UC3, const_cast<std::uint8_t*>(frame.color_rgb.data()));
  cv::Mat gray;
  cv::cvtColor(rgb(box), gray, cv::COLOR_RGB2GRAY);
  cv::Mat resized;
  const bool shrink = box.width > kCropSize || box.height > kCropSize;
  cv::resize(gray, resized, cv::Size(kCropSize, kCropSize), 0, 0,
             shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return std::vector<std::uint8_t>(resized.data, resized.data + resized.total());
}

std::vector<std::uint8_t> CropSegmentDepth(const RgbdFrame& frame, int x, int y, int w, int h,
                                           double reference_m) {
  const int width = frame.width(), height = frame.height();
  const cv::Rect box = cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
  MESHGRASP_DEMAND(box.area() > 0);
  cv::Mat relief(box.height, box.width, CV_8UC1);
  for (int v = 0; v < box.height; ++v) {
    for (int u = 0; u < box.width; ++u) {
      const float z = frame.Depth(box.x + u, box.y + v);
      relief.at<std::uint8_t>(v, u) =
          z > 0.0f ? static_cast<std::uint8_t>(std::clamp(128.0 + (reference_m - z) * 1270.0, 1.0, 255.0))
                   : 0;
    }
  }
  cv::Mat resized;
  // Nearest neighbour: averaging would blend missing depth (0) into the relief.
  cv::resize(relief, resized, cv::Size(kCropSize, kCropSize), 0, 0, cv::INTER_NEAREST);
  return std::vector<std::uint8_t>(resized.data, resized.data + resized.total());
}

void HogSvmOptions::Validate() const {
  if (!(c > 0.0)) throw InputError("", "HogSvmOptions.c", "must be positive");
  if (max_iterations < 1) throw InputError("", "HogSvmOptions.max_iterations", "at least 1");
  if (!(epsilon > 0.0)) throw InputError("", "HogSvmOptions.epsilon", "must be positive");
}

HogSvmClassifier HogSvmClassifier::Train(const std::vector<LabelledCrop>& crops,
                                         const std::vector<int>& class_ids,
                                         const std::vector<std::string>& class_names,
                                         const HogSvmOptions& options) {
  options.Validate();
  MESHGRASP_DEMAND(class_ids.size() == class_names.size() && !class_ids.empty());
  HogSvmClassifier classifier;
  classifier.class_ids_ = class_ids;
  classifier.class_names_ = class_names;
  classifier.use_depth_ = options.use_depth;
  cv::Mat features(static_cast<int>(crops.size()), 0, CV_32F);
  std::vector<cv::Mat> rows;
  rows.reserve(crops.size());
  for (const LabelledCrop& crop : crops) {
    rows.push_back(HogFeatures(classifier.impl_->hog, options.use_depth, crop.gray, crop.depth));
  }
  cv::vconcat(rows, features);
  for (size_t c = 0; c < class_ids.size(); ++c) {
    cv::Mat labels(static_cast<int>(crops.size()), 1, CV_32S);
    int positives = 0;
    for (size_t i = 0; i < crops.size(); ++i) {
      const bool positive = crops[i].class_id == class_ids[c];
      labels.at<int>(static_cast<int>(i)) = positive ? 1 : -1;
      positives += positive;
    }
    if (positives == 0 || positives == static_cast<int>(crops.size())) {
      throw InputError("", "training data",
                       "class '" + class_names[c] + "' (id " + std::to_string(class_ids[c]) +
                           ") needs positive and negative samples, has " +
                           std::to_string(positives) + " of " + std::to_string(crops.size()));
    }
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::LINEAR);
    svm->setC(options.c);
    svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                          options.max_iterations, options.epsilon));
    svm->train(features, cv::ml::ROW_SAMPLE, labels);
    classifier.impl_->svms.push_back(svm);
  }
  return classifier;
}

ClassScore HogSvmClassifier::ClassifyCrop(const std::vector<std::uint8_t>& gray,
                                          const std::vector<std::uint8_t>& depth) const {
  const cv::Mat features = HogFeatures(impl_->hog, use_depth_, gray, depth);
  ClassScore best{class_ids_.front(), -1e300};
  for (size_t c = 0; c < impl_->svms.size(); ++c) {
    cv::Mat raw;
    impl_->svms[c]->predict(features, raw, cv::ml::StatModel::RAW_OUTPUT);
    // OpenCV's raw output is the signed distance with the sign flipped for the class labelled
    // first in training order; recover "positive = this class" from the predicted label.
    cv::Mat label;
    impl_->svms[c]->predict(features, label);
    const double distance = std::abs(raw.at<float>(0));
    const double score = label.at<float>(0) > 0 ? distance : -distance;
    if (score > best.score) best = {class_ids_[c], score};
  }
  return best;
}

ClassScore HogSvmClassifier::Classify(const RgbdFrame& frame, const Segment& segment) const {
  return ClassifyCrop(
      CropSegment(frame, segment.x, segment.y, segment.w, segment.h),
      use_depth_ ? CropSegmentDepth(frame, segment.x, segment.y, segment.w, segment.h,
                                    segment.distance_m)
                 : std::vector<std::uint8_t>{});
}

ClassifierEvaluation HogSvmClassifier::Evaluate(const std::vector<LabelledCrop>& crops) const {
  ClassifierEvaluation evaluation;
  std::map<int, size_t> index;
  for (size_t c = 0; c < class_ids_.size(); ++c) {
    index[class_ids_[c]] = c;
    evaluation.classes.push_back({class_ids_[c], class_names_[c], 0, 0});
  }
  evaluation.confusion.assign(class_ids_.size(), std::vector<int>(class_ids_.size(), 0));
  int correct = 0;
  for (const LabelledCrop& crop : crops) {
    const auto truth = index.find(crop.class_id);
    if (truth == index.end()) continue;
    const int predicted = ClassifyCrop(crop.gray, crop.depth).class_id;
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

void HogSvmClassifier::Save(const std::string& path) const {
  const std::string temporary = path + ".tmp.yml";
  {
    cv::FileStorage storage(temporary, cv::FileStorage::WRITE);
    if (!storage.isOpened()) throw InputError(path, "", "cannot be opened for writing");
    storage << "format" << kFormat;
    storage << "crop_size" << kCropSize;
    storage << "use_depth" << static_cast<int>(use_depth_);
    storage << "class_ids" << class_ids_;
    storage << "class_names" << class_names_;
    for (size_t c = 0; c < impl_->svms.size(); ++c) {
      storage << ("svm_" + std::to_string(c)) << "{";
      impl_->svms[c]->write(storage);
      storage << "}";
    }
  }
  fs::rename(temporary, path);
}

HogSvmClassifier HogSvmClassifier::Load(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "", "classifier file does not exist");
  HogSvmClassifier classifier;
  classifier.path_ = path;
  try {
    cv::FileStorage storage(path, cv::FileStorage::READ);
    if (!storage.isOpened()) throw InputError(path, "", "not a readable classifier file");
    std::string format;
    storage["format"] >> format;
    if (format != kFormat) {
      throw InputError(path, "format", "not a meshgrasp HOG+SVM model (format '" + format + "')");
    }
    int crop_size = 0;
    storage["crop_size"] >> crop_size;
    if (crop_size != kCropSize) throw InputError(path, "crop_size", "expected 64");
    int use_depth = 0;
    storage["use_depth"] >> use_depth;
    classifier.use_depth_ = use_depth != 0;
    storage["class_ids"] >> classifier.class_ids_;
    storage["class_names"] >> classifier.class_names_;
    if (classifier.class_ids_.empty() ||
        classifier.class_ids_.size() != classifier.class_names_.size()) {
      throw InputError(path, "class_ids", "missing, or not matching class_names");
    }
    for (size_t c = 0; c < classifier.class_ids_.size(); ++c) {
      const cv::FileNode node = storage["svm_" + std::to_string(c)];
      if (node.empty()) throw InputError(path, "svm_" + std::to_string(c), "missing");
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->read(node);
      const int features = static_cast<int>(MakeHog().getDescriptorSize()) * (classifier.use_depth_ ? 2 : 1);
      if (!svm->isTrained() || svm->getVarCount() != features) {
        throw InputError(path, "svm_" + std::to_string(c), "not a trained SVM of HOG features");
      }
      classifier.impl_->svms.push_back(svm);
    }
  } catch (const cv::Exception& error) {
    throw InputError(path, "", std::string("corrupt classifier file: ") + error.what());
  }
  return classifier;
}

void HogSvmClassifier::CheckClassesMatch(const ObjectLibrary& library) const {
  for (size_t c = 0; c < class_ids_.size(); ++c) {
    if (class_ids_[c] == 0) continue;
    const ObjectModel* model = library.FindClass(class_ids_[c]);
    if (model == nullptr || model->name != class_names_[c]) {
      throw InputError(path_, "class_names",
                       "trained for class " + std::to_string(class_ids_[c]) + " '" +
                           class_names_[c] + "', which the loaded objects do not have");
    }
  }
  for (const ObjectModel& model : library.objects()) {
    if (std::find(class_ids_.begin(), class_ids_.end(), model.class_id) == class_ids_.end()) {
      throw InputError(path_, "class_ids",
                       "not trained for object '" + model.name + "' (class " +
                           std::to_string(model.class_id) + ")");
    }
  }
}

void SplitByScene(const std::vector<LabelledCrop>& crops, double test_fraction, std::uint64_t seed,
                  std::vector<LabelledCrop>* train, std::vector<LabelledCrop>* test) {
  if (!(test_fraction > 0.0 && test_fraction < 1.0)) {
    throw InputError("", "--test-fraction", "must be in (0, 1), got " + std::to_string(test_fraction));
  }
  std::set<std::string> scene_set;
  for (const LabelledCrop& crop : crops) scene_set.insert(crop.scene);
  std::vector<std::string> scenes(scene_set.begin(), scene_set.end());
  // A seeded shuffle (Fisher-Yates with the project's generator), then the first part is test.
  Random random(seed);
  for (size_t i = scenes.size(); i > 1; --i) std::swap(scenes[i - 1], scenes[random.Index(static_cast<int>(i))]);
  size_t test_count = static_cast<size_t>(std::lround(test_fraction * scenes.size()));
  if (scenes.size() >= 2) test_count = std::clamp<size_t>(test_count, 1, scenes.size() - 1);
  const std::set<std::string> test_scenes(scenes.begin(), scenes.begin() + test_count);
  for (const LabelledCrop& crop : crops) {
    (test_scenes.count(crop.scene) ? test : train)->push_back(crop);
  }
}

}  // namespace meshgrasp
