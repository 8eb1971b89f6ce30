#include "perception/classification/classifier_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// HOG as Dalal and Triggs: 16 px blocks of 2 x 2 cells of 8 px, 8 px block stride, 9 bins:
// (64/8 - 1)^2 = 49 blocks x 36 = 1764 features per crop.
cv::HOGDescriptor MakeHog() {
  return cv::HOGDescriptor(cv::Size(kCropSize, kCropSize), cv::Size(16, 16), cv::Size(8, 8),
                           cv::Size(8, 8), 9);
}

// The same cells and blocks on the 32 x 32 context crops: 3 x 3 blocks x 36 = 324 features.
cv::HOGDescriptor MakeContextHog() {
  return cv::HOGDescriptor(cv::Size(kContextSize, kContextSize), cv::Size(16, 16), cv::Size(8, 8),
                           cv::Size(8, 8), 9);
}

cv::Mat HogOf(const cv::HOGDescriptor& hog, const std::vector<std::uint8_t>& crop) {
  const int side = hog.winSize.width;
  MESHGRASP_DEMAND(crop.size() == static_cast<size_t>(side * side));
  const cv::Mat image(side, side, CV_8UC1, const_cast<std::uint8_t*>(crop.data()));
  std::vector<float> descriptor;
  hog.compute(image, descriptor);
  return cv::Mat(descriptor, true).reshape(1, 1);
}

// Soft bins of a log value: a value between two bin centres splits its unit weight between them
// (linear interpolation), so the features vary smoothly with it. `bins` centres span [low, high]
// in log scale; values outside are clamped to it.
void SoftBin(double value, double low, double high, int bins, int* first, double* share) {
  const double t = std::log(std::clamp(value, low, high) / low) / std::log(high / low) * (bins - 1);
  *first = std::min(static_cast<int>(t), bins - 2);
  *share = 1.0 - (t - *first);
}

void AddSoftBins(double value, double low, double high, int bins, float* f) {
  int first = 0;
  double share = 0.0;
  SoftBin(value, low, high, bins, &first, &share);
  f[first] += share;
  f[first + 1] += 1.0 - share;
}

// The same for two values together, on a bins x bins grid (bilinear).
void AddJointSoftBins(double a, double b, double low, double high, int bins, float* f) {
  int a0 = 0, b0 = 0;
  double as = 0.0, bs = 0.0;
  SoftBin(a, low, high, bins, &a0, &as);
  SoftBin(b, low, high, bins, &b0, &bs);
  f[a0 * bins + b0] += as * bs;
  f[a0 * bins + b0 + 1] += as * (1.0 - bs);
  f[(a0 + 1) * bins + b0] += (1.0 - as) * bs;
  f[(a0 + 1) * bins + b0 + 1] += (1.0 - as) * (1.0 - bs);
}

// The box size: log width, log height, and both together.
constexpr double kSizeMinM = 0.015, kSizeMaxM = 0.45;
constexpr int kSizeBins = 12;  // each of log width and log height
constexpr int kJointBins = 8;  // per axis of (log width, log height) together
constexpr int kSizeFeatures = 2 * kSizeBins + kJointBins * kJointBins;

cv::Mat SizeFeatures(double width_m, double height_m, double weight) {
  cv::Mat row = cv::Mat::zeros(1, kSizeFeatures, CV_32F);
  float* f = row.ptr<float>();
  AddSoftBins(width_m, kSizeMinM, kSizeMaxM, kSizeBins, f);
  AddSoftBins(height_m, kSizeMinM, kSizeMaxM, kSizeBins, f + kSizeBins);
  AddJointSoftBins(width_m, height_m, kSizeMinM, kSizeMaxM, kJointBins, f + 2 * kSizeBins);
  return row * weight;
}

// The extents: log of each of the three, and of the two largest together (the third, the depth
// of the visible surface, is a few mm on a flat face and about a radius on a cylinder).
constexpr double kExtentMinM = 0.005, kExtentMaxM = 0.4;
constexpr int kExtentBins = 12;
constexpr int kExtentFeatures = 3 * kExtentBins + kJointBins * kJointBins;

cv::Mat ExtentFeatures(const std::array<double, 3>& extents, double weight) {
  cv::Mat row = cv::Mat::zeros(1, kExtentFeatures, CV_32F);
  float* f = row.ptr<float>();
  for (int a = 0; a < 3; ++a) {
    AddSoftBins(extents[a], kExtentMinM, kExtentMaxM, kExtentBins, f + a * kExtentBins);
  }
  AddJointSoftBins(extents[0], extents[1], kExtentMinM, kExtentMaxM, kJointBins,
                   f + 3 * kExtentBins);
  return row * weight;
}

// The height above the support plane: its log, and it with the longest extent together. Unknown
// (no plane): all 0.
constexpr double kHeightMinM = 0.01, kHeightMaxM = 0.4;
constexpr int kHeightBins = 12;
constexpr int kHeightFeatures = kHeightBins + kJointBins * kJointBins;

cv::Mat HeightFeatures(double top_height_m, double longest_extent_m, double weight) {
  cv::Mat row = cv::Mat::zeros(1, kHeightFeatures, CV_32F);
  if (!std::isfinite(top_height_m)) return row;
  float* f = row.ptr<float>();
  AddSoftBins(top_height_m, kHeightMinM, kHeightMaxM, kHeightBins, f);
  AddJointSoftBins(top_height_m, longest_extent_m, kHeightMinM, kHeightMaxM, kJointBins,
                   f + kHeightBins);
  return row * weight;
}

}  // namespace

ClassifierFeatures ClassifierFeatures::Paper() {
  ClassifierFeatures features;
  features.depth = features.size = features.context = features.extents = features.height = false;
  return features;
}

std::string ClassifierFeatures::Describe() const {
  std::string text = "hog-grey";
  for (const auto& [on, name] : {std::pair<bool, const char*>{depth, "depth"},
                                 {context, "context"},
                                 {size, "size"},
                                 {extents, "extents"},
                                 {height, "height"}}) {
    if (on) text += std::string("+") + name;
  }
  return text;
}

void ClassifierFeatures::Validate() const {
  if (!(size_weight > 0.0)) {
    throw InputError("", "ClassifierFeatures.size_weight",
                     "must be positive, got " + std::to_string(size_weight));
  }
}

bool ClassifierFeatures::operator==(const ClassifierFeatures& other) const {
  return depth == other.depth && size == other.size && context == other.context &&
         extents == other.extents && height == other.height && size_weight == other.size_weight;
}

const std::array<ClassifierFeatureField, 5>& ClassifierFeatureFields() {
  static const std::array<ClassifierFeatureField, 5> fields{{
      {"use_depth", &ClassifierFeatures::depth, false},
      {"use_size", &ClassifierFeatures::size, false},
      {"use_context", &ClassifierFeatures::context, false},
      {"use_extents", &ClassifierFeatures::extents, true},
      {"use_height", &ClassifierFeatures::height, true},
  }};
  return fields;
}

int FeatureRowSize(const ClassifierFeatures& features) {
  const int channels = features.depth ? 2 : 1;
  return static_cast<int>(MakeHog().getDescriptorSize()) * channels +
         (features.context ? static_cast<int>(MakeContextHog().getDescriptorSize()) * channels
                           : 0) +
         (features.size ? kSizeFeatures : 0) + (features.extents ? kExtentFeatures : 0) +
         (features.height ? kHeightFeatures : 0);
}

std::vector<float> ComputeFeatureRow(const ClassifierFeatures& features, const LabelledCrop& crop) {
  const cv::HOGDescriptor hog = MakeHog(), context_hog = MakeContextHog();
  std::vector<cv::Mat> parts{HogOf(hog, crop.gray)};
  if (features.depth) {
    if (crop.depth.empty()) {
      throw InputError("", "depth crop", "this classifier uses depth crops, and a crop has none");
    }
    parts.push_back(HogOf(hog, crop.depth));
  }
  if (features.context) {
    if (crop.context_gray.empty() || (features.depth && crop.context_depth.empty())) {
      throw InputError("", "context crop",
                       "this classifier uses context crops (MakeSegmentCrop), and a crop has none");
    }
    parts.push_back(HogOf(context_hog, crop.context_gray));
    if (features.depth) parts.push_back(HogOf(context_hog, crop.context_depth));
  }
  const double width_m = crop.width_m, height_m = crop.height_m;
  if (features.size) {
    if (!(width_m > 0.0 && height_m > 0.0)) {
      throw InputError("", "box size",
                       "this classifier uses the segment's metric size, and a crop has none");
    }
    parts.push_back(SizeFeatures(width_m, height_m, features.size_weight));
  }
  if (features.extents) {
    if (!crop.extents_known) {
      throw InputError("", "segment extents",
                       "this classifier uses the segment's 3D extents, and a crop has no segment "
                       "mask to measure them (a dataset of an older datagen, without crops_mask/: "
                       "generate it again, or train with --no-extents)");
    }
    parts.push_back(ExtentFeatures(crop.extents_m, features.size_weight));
  }
  if (features.height) {
    parts.push_back(HeightFeatures(crop.top_height_m, crop.extents_m[0], features.size_weight));
  }
  cv::Mat row;
  cv::hconcat(parts, row);
  MESHGRASP_DEMAND(row.type() == CV_32F && row.rows == 1 && row.isContinuous());
  return std::vector<float>(row.ptr<float>(), row.ptr<float>() + row.cols);
}

}  // namespace meshgrasp
