#include "perception/classification/classifier_model_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "perception/classification/linear_svm_internal.h"
#include "perception/classification/segment_crop.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormatPrefix = "meshgrasp-hog-svm-";
constexpr const char* kFormat = "meshgrasp-hog-svm-3";           // weight vectors and offsets
constexpr const char* kFormatOpenCvSvm = "meshgrasp-hog-svm-2";  // OpenCV's SVM objects

// True for format 2 (OpenCV's SVMs), false for format 3; anything else is refused.
bool ReadFormat(const cv::FileStorage& storage, const std::string& path) {
  std::string format;
  storage["format"] >> format;
  const bool opencv_svms = format == kFormatOpenCvSvm;
  if (format.rfind(kFormatPrefix, 0) == 0 && format != kFormat && !opencv_svms) {
    throw InputError(path, "format",
                     "a meshgrasp HOG+SVM model of another version ('" + format +
                         "', this build reads '" + std::string(kFormat) + "'); train it again");
  }
  if (format != kFormat && !opencv_svms) {
    throw InputError(path, "format", "not a meshgrasp HOG+SVM model (format '" + format + "')");
  }
  return opencv_svms;
}

ClassifierFeatures ReadFeatures(const cv::FileStorage& storage, const std::string& path) {
  int crop_size = 0;
  storage["crop_size"] >> crop_size;
  if (crop_size != kCropSize) throw InputError(path, "crop_size", "expected 64");
  ClassifierFeatures features;
  for (const ClassifierFeatureField& field : ClassifierFeatureFields()) {
    const cv::FileNode node = storage[field.name];
    if (node.empty() && field.absent_means_off) {
      features.*field.flag = false;
      continue;
    }
    if (!node.isInt()) {
      throw InputError(path, field.name,
                       field.absent_means_off ? "not an integer" : "missing or not an integer");
    }
    features.*field.flag = static_cast<int>(node) != 0;
  }
  const cv::FileNode margin = storage["context_margin"];
  if (!margin.isReal() || static_cast<double>(margin) != kContextMargin) {
    throw InputError(path, "context_margin",
                     "missing, or not this build's " + std::to_string(kContextMargin));
  }
  const cv::FileNode size_weight = storage["size_weight"];
  if (!size_weight.isReal() || !(static_cast<double>(size_weight) > 0.0)) {
    throw InputError(path, "size_weight", "missing or not a positive number");
  }
  features.size_weight = static_cast<double>(size_weight);
  return features;
}

// Class `field` ("svm_K") of a file: an OpenCV SVM (format 2) converted, or a weight vector of
// `features` floats and its offset (format 3).
LinearSvm ReadSvm(const cv::FileNode& node, const std::string& path, const std::string& field,
                  int features, bool opencv_svm) {
  if (node.empty()) throw InputError(path, field, "missing");
  if (opencv_svm) {
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->read(node);
    if (!svm->isTrained() || svm->getVarCount() != features ||
        svm->getKernelType() != cv::ml::SVM::LINEAR) {
      throw InputError(path, field, "not a trained linear SVM of HOG features");
    }
    return internal::ToLinearSvm(*svm);
  }
  cv::Mat weights;
  try {
    node["weights"] >> weights;
  } catch (const cv::Exception& error) {
    throw InputError(path, field + ".weights", std::string("unreadable: ") + error.what());
  }
  if (weights.rows != 1 || weights.cols != features || weights.type() != CV_32F ||
      !cv::checkRange(weights)) {
    throw InputError(path, field + ".weights",
                     "missing, or not " + std::to_string(features) + " finite floats");
  }
  const cv::FileNode rho = node["rho"];
  if (!rho.isReal() || !std::isfinite(static_cast<double>(rho))) {
    throw InputError(path, field + ".rho", "missing or not a finite number");
  }
  LinearSvm svm;
  svm.weights.assign(weights.ptr<float>(), weights.ptr<float>() + weights.cols);
  svm.rho = static_cast<double>(rho);
  return svm;
}

}  // namespace

void WriteClassifierModelFile(const ClassifierModel& model, const std::string& path) {
  MESHGRASP_DEMAND(model.class_ids.size() == model.class_names.size() &&
                   model.svms.size() == model.class_ids.size());
  // The temporary ends in .yml: FileStorage picks its format by the name.
  WriteFileAtomically(
      path,
      [&](const std::string& temporary) {
        try {
          cv::FileStorage storage(temporary, cv::FileStorage::WRITE);
          if (!storage.isOpened()) throw InputError(path, "", "cannot be opened for writing");
          storage << "format" << kFormat;
          storage << "crop_size" << kCropSize;
          for (const ClassifierFeatureField& field : ClassifierFeatureFields()) {
            storage << field.name << static_cast<int>(model.features.*field.flag);
          }
          storage << "context_margin" << kContextMargin;
          storage << "size_weight" << model.features.size_weight;
          storage << "class_ids" << model.class_ids;
          storage << "class_names" << model.class_names;
          for (size_t c = 0; c < model.svms.size(); ++c) {
            const LinearSvm& svm = model.svms[c];
            storage << ("svm_" + std::to_string(c)) << "{";
            storage << "weights"
                    << cv::Mat(1, static_cast<int>(svm.weights.size()), CV_32F,
                               const_cast<float*>(svm.weights.data()));
            storage << "rho" << svm.rho;
            storage << "}";
          }
          storage.release();
        } catch (const cv::Exception& error) {
          throw InputError(path, "", std::string("cannot be written: ") + error.what());
        }
      },
      ".yml");
}

namespace {

// A classifier file is YAML text. OpenCV's YAML parser (4.6) loops forever on some files with NUL
// bytes in them (found by fuzz_classifier_file), so control characters are refused before it
// reads the file.
void CheckIsText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the classifier file");
  std::streamoff offset = 0;
  for (char c; in.get(c); ++offset) {
    const unsigned char byte = static_cast<unsigned char>(c);
    if (byte < 0x20 && byte != '\t' && byte != '\n' && byte != '\r') {
      throw InputError(path, "",
                       "not a classifier file: byte " + std::to_string(offset) +
                           " is a control character (" + std::to_string(byte) +
                           "), and a classifier file is YAML text");
    }
  }
}

}  // namespace

ClassifierModel ReadClassifierModelFile(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "", "classifier file does not exist");
  CheckIsText(path);
  try {
    cv::FileStorage storage(path, cv::FileStorage::READ);
    if (!storage.isOpened()) throw InputError(path, "", "not a readable classifier file");
    const bool opencv_svms = ReadFormat(storage, path);
    ClassifierModel model;
    model.features = ReadFeatures(storage, path);
    storage["class_ids"] >> model.class_ids;
    storage["class_names"] >> model.class_names;
    if (model.class_ids.empty() || model.class_ids.size() != model.class_names.size()) {
      throw InputError(path, "class_ids", "missing, or not matching class_names");
    }
    const int features = FeatureRowSize(model.features);
    for (size_t c = 0; c < model.class_ids.size(); ++c) {
      const std::string field = "svm_" + std::to_string(c);
      model.svms.push_back(ReadSvm(storage[field], path, field, features, opencv_svms));
    }
    return model;
  } catch (const cv::Exception& error) {
    throw InputError(path, "", std::string("corrupt classifier file: ") + error.what());
  }
}

}  // namespace meshgrasp
