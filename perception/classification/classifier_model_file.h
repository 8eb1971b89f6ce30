#pragma once
// The classifier's model file: one YAML file (OpenCV's FileStorage) with the format, the crop
// size, the feature set (use_depth ... use_height, context_margin, size_weight), the classes, and
// each class's linear SVM as its weight vector and offset (format 3). Format 2 held OpenCV's SVM
// objects, whose files also kept every uncompressed support vector; it is still read, and
// converted. Format 3 files written before the extents and the height existed lack use_extents
// and use_height, and do not use them.

#include <string>
#include <vector>

#include "perception/classification/classifier_features.h"
#include "perception/classification/linear_svm.h"

namespace meshgrasp {

/// A trained classifier as a constant value: what its model file holds.
struct ClassifierModel {
  ClassifierFeatures features;
  std::vector<int> class_ids;            ///< 0 (background) first
  std::vector<std::string> class_names;  ///< in class_ids' order
  /// One versus rest, one per class in class_ids' order, each of FeatureRowSize(features).
  std::vector<LinearSvm> svms;
};

/// Writes `model` to `path` in format 3, atomically (perception/core/atomic_file.h). Throws
/// InputError naming the file when it cannot be written.
void WriteClassifierModelFile(const ClassifierModel& model, const std::string& path);

/// Reads a model file of format 3 or 2. Throws InputError naming the file (and the field) for a
/// missing, corrupt or foreign file, another format version, or SVMs that do not fit the
/// file's feature set.
ClassifierModel ReadClassifierModelFile(const std::string& path);

}  // namespace meshgrasp
