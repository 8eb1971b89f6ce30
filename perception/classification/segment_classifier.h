#pragma once
// What the detection pipeline asks of a classifier: the class of one segment of a frame, and
// every class it scores, best first. The HOG + linear SVM (hog_svm_classifier.h) is one; the
// pipeline depends on this interface only.

#include <vector>

#include "perception/frame/camera.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {

/// A class with the classifier's score for it (its decision value; larger is surer).
struct ClassScore {
  int class_id = 0;  ///< 0 = background
  double score = 0.0;
};

class SegmentClassifier {
 public:
  virtual ~SegmentClassifier() = default;
  virtual ClassScore Classify(const RgbdFrame& frame, const Segment& segment) const = 0;
  /// Every class the classifier scores, best first (the front is Classify's answer). The default
  /// knows only that answer.
  virtual std::vector<ClassScore> Rank(const RgbdFrame& frame, const Segment& segment) const {
    return {Classify(frame, segment)};
  }
};

}  // namespace meshgrasp
