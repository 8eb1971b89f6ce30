#pragma once
// The classifier's feature set, and the feature row it gives a crop. The paper's Classifier_obj
// (sections 4 and 5.1) sees HOG (Dalal and Triggs 2005) of the grey 64 x 64 crop only; this
// project adds, each switchable: HOG of the depth relief, HOG of the context crops, the box's
// metric size, the segment's 3D extents and its height above the support plane. One
// ClassifierFeatures value says which a model uses: the training options, the trained model, its
// file and the tools' --grey-only all hold it. OpenCV's HOGDescriptor stays inside the .cpp.

#include <array>
#include <string>
#include <vector>

#include "perception/classification/segment_crop.h"

namespace meshgrasp {

struct ClassifierFeatures {
  /// HOG of the depth relief crop (CropSegmentDepth) beside the grey crop's: it sees the shape,
  /// whatever the colours and light.
  bool depth = true;
  /// The box's metric size (SegmentBoxSize) as soft bins of log width, log height and both
  /// together, so that a linear SVM can pick a band of sizes per class.
  bool size = true;
  /// HOG of the context crops (CropSegmentContext): grey, and relief when `depth`.
  bool context = true;
  /// The segment's 3D extents (SegmentExtents) as soft bins of the log of each and of the two
  /// largest together, weighted as the size: a bottle's body split from its neck has the can's
  /// diameter, and only its length tells them apart.
  bool extents = true;
  /// The segment's height above the support plane (LabelledCrop::top_height_m) as soft bins of
  /// its log, alone and together with the longest extent: a can standing seen from above shows a
  /// disc and a little side, as a short distractor cylinder does; it stands 122 mm tall, a
  /// distractor at most 100 mm.
  bool height = true;
  /// Scale of the size, extent and height bins against HOG's (every 16 px HOG block has unit
  /// norm), > 0.
  double size_weight = 4.0;

  /// The paper's features: HOG of the grey crop only (every flag off).
  static ClassifierFeatures Paper();

  /// "hog-grey" followed by "+depth", "+context", "+size", "+extents", "+height" for each flag
  /// on, in the feature row's order.
  std::string Describe() const;
  /// Throws InputError naming the field for a size_weight that is not positive.
  void Validate() const;

  bool operator==(const ClassifierFeatures& other) const;
  bool operator!=(const ClassifierFeatures& other) const { return !(*this == other); }
};

/// A flag of ClassifierFeatures as the model file names it.
struct ClassifierFeatureField {
  const char* name;  ///< the model file's field, "use_depth"
  bool ClassifierFeatures::*flag;
  /// The flag came after the file's format: files written before it lack the field and do not
  /// use the feature (use_extents, use_height).
  bool absent_means_off;
};

/// Every flag with its model-file field, in the order the file lists them.
const std::array<ClassifierFeatureField, 5>& ClassifierFeatureFields();

/// The length of the feature row of `features` (HOG: 1764 per 64 x 64 crop, 324 per context crop).
int FeatureRowSize(const ClassifierFeatures& features);

/// The feature row of a crop: HOG of the grey crop, then, for the flags on, HOG of the depth crop,
/// HOG of the context crops, the size bins, the extents' bins and the height's bins
/// (FeatureRowSize values). Throws InputError (field "depth crop", "context crop", "box size" or
/// "segment extents") for a crop that lacks what the features need.
std::vector<float> ComputeFeatureRow(const ClassifierFeatures& features, const LabelledCrop& crop);

}  // namespace meshgrasp
