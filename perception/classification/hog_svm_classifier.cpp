#include "perception/classification/hog_svm_classifier.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <opencv2/objdetect.hpp>
#include <set>

#include "perception/core/error.h"
#include "perception/core/random.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

// Format 3 stores each linear SVM as its weight vector and offset; format 2 stored OpenCV's SVM
// objects, whose files also kept every uncompressed support vector (about 220 MB for a bench
// classifier). Format 2 is still read (and converted).
constexpr const char* kFormat = "meshgrasp-hog-svm-3";
constexpr const char* kFormatOpenCvSvm = "meshgrasp-hog-svm-2";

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

struct FeatureKind {
  bool use_depth = false;
  bool use_size = false;
  bool use_context = false;
  bool use_extents = false;
  bool use_height = false;
  double size_weight = 1.0;
};

int FeatureCount(const FeatureKind& kind) {
  const int channels = kind.use_depth ? 2 : 1;
  return static_cast<int>(MakeHog().getDescriptorSize()) * channels +
         (kind.use_context ? static_cast<int>(MakeContextHog().getDescriptorSize()) * channels
                           : 0) +
         (kind.use_size ? kSizeFeatures : 0) + (kind.use_extents ? kExtentFeatures : 0) +
         (kind.use_height ? kHeightFeatures : 0);
}

// One feature row: HOG of the grey crop, then, when used, HOG of the depth crop, HOG of the
// context crops, the size bins, the extents' bins and the height's bins.
cv::Mat Features(const cv::HOGDescriptor& hog, const cv::HOGDescriptor& context_hog,
                 const FeatureKind& kind, const LabelledCrop& crop) {
  std::vector<cv::Mat> parts{HogOf(hog, crop.gray)};
  if (kind.use_depth) {
    if (crop.depth.empty()) {
      throw InputError("", "depth crop", "this classifier uses depth crops, and a crop has none");
    }
    parts.push_back(HogOf(hog, crop.depth));
  }
  if (kind.use_context) {
    if (crop.context_gray.empty() || (kind.use_depth && crop.context_depth.empty())) {
      throw InputError("", "context crop",
                       "this classifier uses context crops (MakeSegmentCrop), and a crop has none");
    }
    parts.push_back(HogOf(context_hog, crop.context_gray));
    if (kind.use_depth) parts.push_back(HogOf(context_hog, crop.context_depth));
  }
  const double width_m = crop.width_m, height_m = crop.height_m;
  if (kind.use_size) {
    if (!(width_m > 0.0 && height_m > 0.0)) {
      throw InputError("", "box size",
                       "this classifier uses the segment's metric size, and a crop has none");
    }
    parts.push_back(SizeFeatures(width_m, height_m, kind.size_weight));
  }
  if (kind.use_extents) {
    if (!crop.extents_known) {
      throw InputError("", "segment extents",
                       "this classifier uses the segment's 3D extents, and a crop has no segment "
                       "mask to measure them (a dataset of an older datagen, without crops_mask/: "
                       "generate it again, or train with --no-extents)");
    }
    parts.push_back(ExtentFeatures(crop.extents_m, kind.size_weight));
  }
  if (kind.use_height) {
    parts.push_back(HeightFeatures(crop.top_height_m, crop.extents_m[0], kind.size_weight));
  }
  cv::Mat row;
  cv::hconcat(parts, row);
  return row;
}

// A trained linear SVM as its decision function: score = weights . x - rho, positive on the
// class's side.
struct LinearSvm {
  cv::Mat weights;  // 1 x features, CV_32F
  double rho = 0.0;
};

// The decision function of a trained linear OpenCV SVM, oriented so that a positive score is the
// label +1 (this class). OpenCV's raw output is sum(alpha_k sv_k . x) - rho with its sign tied
// to the order it met the labels in; the orientation is read from its own prediction of a point
// far on the positive side of the hyperplane, and the magnitude checked against its raw output.
LinearSvm ToLinear(const cv::ml::SVM& svm) {
  const cv::Mat support = svm.getSupportVectors();  // compressed: one row for a linear SVM
  cv::Mat alpha, index;
  const double rho = svm.getDecisionFunction(0, alpha, index);
  alpha.convertTo(alpha, CV_64F);
  cv::Mat w = cv::Mat::zeros(1, support.cols, CV_64F);
  for (int k = 0; k < static_cast<int>(index.total()); ++k) {
    cv::Mat row;
    support.row(index.at<int>(k)).convertTo(row, CV_64F);
    w += alpha.at<double>(k) * row;
  }
  const double norm_squared = w.dot(w);
  MESHGRASP_DEMAND(norm_squared > 0.0);
  cv::Mat probe;
  w.convertTo(probe, CV_32F);
  probe *=
      static_cast<float>(2.0 * (std::abs(rho) + 1.0) / norm_squared);  // w.x - rho >= |rho| + 2
  cv::Mat raw, label;
  svm.predict(probe, raw, cv::ml::StatModel::RAW_OUTPUT);
  svm.predict(probe, label);
  cv::Mat probe64;
  probe.convertTo(probe64, CV_64F);
  const double mine = w.dot(probe64) - rho;
  MESHGRASP_DEMAND(std::abs(std::abs(mine) - std::abs(raw.at<float>(0))) <=
                   1e-3 * (1.0 + std::abs(mine)));
  const double orientation = label.at<float>(0) > 0 ? 1.0 : -1.0;
  LinearSvm linear;
  cv::Mat oriented = orientation * w;
  oriented.convertTo(linear.weights, CV_32F);
  linear.rho = orientation * rho;
  return linear;
}

}  // namespace

struct HogSvmClassifier::Impl {
  cv::HOGDescriptor hog = MakeHog();
  cv::HOGDescriptor context_hog = MakeContextHog();
  std::vector<LinearSvm> svms;  // one per class, same order as class_ids_
};

HogSvmClassifier::HogSvmClassifier() : impl_(std::make_unique<Impl>()) {}
HogSvmClassifier::HogSvmClassifier(HogSvmClassifier&&) noexcept = default;
HogSvmClassifier& HogSvmClassifier::operator=(HogSvmClassifier&&) noexcept = default;
HogSvmClassifier::~HogSvmClassifier() = default;

BoxSize SegmentBoxSize(const CameraIntrinsics& intrinsics, int w_px, int h_px, double distance_m) {
  return {w_px * distance_m / intrinsics.fx_px, h_px * distance_m / intrinsics.fy_px};
}

std::vector<std::uint8_t> CropSegment(const RgbdFrame& frame, int x, int y, int w, int h) {
  const int width = frame.width(), height = frame.height();
  const cv::Rect box =
      cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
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
  const cv::Rect box =
      cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
  MESHGRASP_DEMAND(box.area() > 0);
  cv::Mat relief(box.height, box.width, CV_8UC1);
  for (int v = 0; v < box.height; ++v) {
    for (int u = 0; u < box.width; ++u) {
      const float z = frame.Depth(box.x + u, box.y + v);
      relief.at<std::uint8_t>(v, u) = z > 0.0f
                                          ? static_cast<std::uint8_t>(std::clamp(
                                                128.0 + (reference_m - z) * 1270.0, 1.0, 255.0))
                                          : 0;
    }
  }
  cv::Mat resized;
  // Nearest neighbour: averaging would blend missing depth (0) into the relief.
  cv::resize(relief, resized, cv::Size(kCropSize, kCropSize), 0, 0, cv::INTER_NEAREST);
  return std::vector<std::uint8_t>(resized.data, resized.data + resized.total());
}

void CropSegmentContext(const RgbdFrame& frame, int x, int y, int w, int h, double reference_m,
                        std::vector<std::uint8_t>* gray, std::vector<std::uint8_t>* depth) {
  const int margin = static_cast<int>(std::lround(kContextMargin * std::max(w, h)));
  const cv::Rect box =
      cv::Rect(x - margin, y - margin, std::max(1, w) + 2 * margin, std::max(1, h) + 2 * margin) &
      cv::Rect(0, 0, frame.width(), frame.height());
  const auto shrink = [](const std::vector<std::uint8_t>& crop, int interpolation) {
    const cv::Mat image(kCropSize, kCropSize, CV_8UC1, const_cast<std::uint8_t*>(crop.data()));
    cv::Mat small;
    cv::resize(image, small, cv::Size(kContextSize, kContextSize), 0, 0, interpolation);
    return std::vector<std::uint8_t>(small.data, small.data + small.total());
  };
  // Through the 64 x 64 crops, so the context is made exactly as the crops are.
  *gray = shrink(CropSegment(frame, box.x, box.y, box.width, box.height), cv::INTER_AREA);
  *depth = shrink(CropSegmentDepth(frame, box.x, box.y, box.width, box.height, reference_m),
                  cv::INTER_NEAREST);
}

LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, int x, int y, int w, int h,
                             double distance_m) {
  LabelledCrop crop;
  crop.gray = CropSegment(frame, x, y, w, h);
  crop.depth = CropSegmentDepth(frame, x, y, w, h, distance_m);
  CropSegmentContext(frame, x, y, w, h, distance_m, &crop.context_gray, &crop.context_depth);
  const BoxSize size = SegmentBoxSize(frame.intrinsics, w, h, distance_m);
  crop.width_m = size.width_m;
  crop.height_m = size.height_m;
  crop.at_border = x <= 0 || y <= 0 || x + w >= frame.width() || y + h >= frame.height();
  return crop;
}

std::array<double, 3> SegmentExtents(const RgbdFrame& frame,
                                     const std::vector<std::uint8_t>& box_mask, int x, int y, int w,
                                     int h) {
  MESHGRASP_DEMAND(w >= 1 && h >= 1 && box_mask.size() == static_cast<size_t>(w) * h);
  MESHGRASP_DEMAND(x >= 0 && y >= 0 && x + w <= frame.width() && y + h <= frame.height());
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!box_mask[static_cast<size_t>(v) * w + u]) continue;
      const float z = frame.Depth(x + u, y + v);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      points.push_back(frame.intrinsics.BackProject(x + u, y + v, z));
      sum += points.back();
    }
  }
  if (points.size() < 10) return {0.0, 0.0, 0.0};
  const Eigen::Vector3d mean = sum / static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  std::array<double, 3> extents{};
  std::vector<double> along(points.size());
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d axis = solver.eigenvectors().col(2 - a);  // largest eigenvalue first
    for (size_t i = 0; i < points.size(); ++i) along[i] = axis.dot(points[i]);
    const size_t low = static_cast<size_t>(0.02 * (points.size() - 1));
    const size_t high = static_cast<size_t>(0.98 * (points.size() - 1));
    std::nth_element(along.begin(), along.begin() + low, along.end());
    const double lo = along[low];
    std::nth_element(along.begin(), along.begin() + high, along.end());
    extents[a] = along[high] - lo;
  }
  std::sort(extents.begin(), extents.end(), std::greater<double>());
  return extents;
}

std::vector<std::uint8_t> SegmentBoxMask(const Segment& segment, int image_width) {
  std::vector<std::uint8_t> box_mask(static_cast<size_t>(segment.w) * segment.h);
  for (int v = 0; v < segment.h; ++v) {
    for (int u = 0; u < segment.w; ++u) {
      box_mask[static_cast<size_t>(v) * segment.w + u] =
          segment.mask[static_cast<size_t>(segment.y + v) * image_width + segment.x + u] != 0;
    }
  }
  return box_mask;
}

LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, const Segment& segment) {
  MESHGRASP_DEMAND(segment.mask.size() == static_cast<size_t>(frame.width()) * frame.height());
  LabelledCrop crop =
      MakeSegmentCrop(frame, segment.x, segment.y, segment.w, segment.h, segment.distance_m);
  crop.extents_m = SegmentExtents(frame, SegmentBoxMask(segment, frame.width()), segment.x,
                                  segment.y, segment.w, segment.h);
  crop.extents_known = true;
  crop.top_height_m = segment.top_height_m;
  return crop;
}

void HogSvmOptions::Validate() const {
  if (!(c > 0.0)) throw InputError("", "HogSvmOptions.c", "must be positive");
  if (max_iterations < 1) throw InputError("", "HogSvmOptions.max_iterations", "at least 1");
  if (!(epsilon > 0.0)) throw InputError("", "HogSvmOptions.epsilon", "must be positive");
  if (!(size_weight > 0.0)) {
    throw InputError("", "HogSvmOptions.size_weight",
                     "must be positive, got " + std::to_string(size_weight));
  }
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
  classifier.use_size_ = options.use_size;
  classifier.use_context_ = options.use_context;
  classifier.use_extents_ = options.use_extents;
  classifier.use_height_ = options.use_height;
  classifier.size_weight_ = options.size_weight;
  const FeatureKind kind{options.use_depth,   options.use_size,   options.use_context,
                         options.use_extents, options.use_height, options.size_weight};
  cv::Mat features;
  std::vector<cv::Mat> rows;
  rows.reserve(crops.size());
  for (const LabelledCrop& crop : crops) {
    rows.push_back(Features(classifier.impl_->hog, classifier.impl_->context_hog, kind, crop));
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
    if (options.balance_classes) {
      // Weights in the order of the sorted labels (-1, +1): each side's total weight is equal.
      const int negatives = static_cast<int>(crops.size()) - positives;
      cv::Mat weights = (cv::Mat_<double>(2, 1) << 0.5 * crops.size() / negatives,
                         0.5 * crops.size() / positives);
      svm->setClassWeights(weights);
    }
    svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                          options.max_iterations, options.epsilon));
    svm->train(features, cv::ml::ROW_SAMPLE, labels);
    classifier.impl_->svms.push_back(ToLinear(*svm));
  }
  return classifier;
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
  const FeatureKind kind{use_depth_,   use_size_,   use_context_,
                         use_extents_, use_height_, size_weight_};
  const cv::Mat features = Features(impl_->hog, impl_->context_hog, kind, crop);
  std::vector<ClassScore> ranked;
  cv::Mat x;
  features.convertTo(x, CV_32F);
  for (size_t c = 0; c < impl_->svms.size(); ++c) {
    const LinearSvm& svm = impl_->svms[c];
    const double score = svm.weights.dot(x) - svm.rho;
    ranked.push_back({class_ids_[c], score});
  }
  // Best first; a tie keeps the class order (the first class wins, as before).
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

void HogSvmClassifier::Save(const std::string& path) const {
  const std::string temporary = path + ".tmp.yml";
  {
    cv::FileStorage storage(temporary, cv::FileStorage::WRITE);
    if (!storage.isOpened()) throw InputError(path, "", "cannot be opened for writing");
    storage << "format" << kFormat;
    storage << "crop_size" << kCropSize;
    storage << "use_depth" << static_cast<int>(use_depth_);
    storage << "use_size" << static_cast<int>(use_size_);
    storage << "use_context" << static_cast<int>(use_context_);
    storage << "use_extents" << static_cast<int>(use_extents_);
    storage << "use_height" << static_cast<int>(use_height_);
    storage << "context_margin" << kContextMargin;
    storage << "size_weight" << size_weight_;
    storage << "class_ids" << class_ids_;
    storage << "class_names" << class_names_;
    for (size_t c = 0; c < impl_->svms.size(); ++c) {
      storage << ("svm_" + std::to_string(c)) << "{";
      storage << "weights" << impl_->svms[c].weights;
      storage << "rho" << impl_->svms[c].rho;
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
    const bool opencv_svms = format == kFormatOpenCvSvm;
    if (format.rfind("meshgrasp-hog-svm-", 0) == 0 && format != kFormat && !opencv_svms) {
      throw InputError(path, "format",
                       "a meshgrasp HOG+SVM model of another version ('" + format +
                           "', this build "
                           "reads '" +
                           std::string(kFormat) + "'); train it again");
    }
    if (format != kFormat && !opencv_svms) {
      throw InputError(path, "format", "not a meshgrasp HOG+SVM model (format '" + format + "')");
    }
    int crop_size = 0;
    storage["crop_size"] >> crop_size;
    if (crop_size != kCropSize) throw InputError(path, "crop_size", "expected 64");
    int use_depth = 0;
    storage["use_depth"] >> use_depth;
    classifier.use_depth_ = use_depth != 0;
    const cv::FileNode use_size = storage["use_size"];
    if (!use_size.isInt()) throw InputError(path, "use_size", "missing or not an integer");
    classifier.use_size_ = static_cast<int>(use_size) != 0;
    const cv::FileNode use_context = storage["use_context"];
    if (!use_context.isInt()) throw InputError(path, "use_context", "missing or not an integer");
    classifier.use_context_ = static_cast<int>(use_context) != 0;
    // Files written before the extents and the height existed lack their fields: they do not
    // use them.
    const auto optional_flag = [&](const char* field) {
      const cv::FileNode node = storage[field];
      if (node.empty()) return false;
      if (!node.isInt()) throw InputError(path, field, "not an integer");
      return static_cast<int>(node) != 0;
    };
    classifier.use_extents_ = optional_flag("use_extents");
    classifier.use_height_ = optional_flag("use_height");
    const cv::FileNode margin = storage["context_margin"];
    if (!margin.isReal() || static_cast<double>(margin) != kContextMargin) {
      throw InputError(path, "context_margin",
                       "missing, or not this build's " + std::to_string(kContextMargin));
    }
    const cv::FileNode size_weight = storage["size_weight"];
    if (!size_weight.isReal() || !(static_cast<double>(size_weight) > 0.0)) {
      throw InputError(path, "size_weight", "missing or not a positive number");
    }
    classifier.size_weight_ = static_cast<double>(size_weight);
    storage["class_ids"] >> classifier.class_ids_;
    storage["class_names"] >> classifier.class_names_;
    if (classifier.class_ids_.empty() ||
        classifier.class_ids_.size() != classifier.class_names_.size()) {
      throw InputError(path, "class_ids", "missing, or not matching class_names");
    }
    for (size_t c = 0; c < classifier.class_ids_.size(); ++c) {
      const std::string field = "svm_" + std::to_string(c);
      const cv::FileNode node = storage[field];
      if (node.empty()) throw InputError(path, field, "missing");
      const int features =
          FeatureCount({classifier.use_depth_, classifier.use_size_, classifier.use_context_,
                        classifier.use_extents_, classifier.use_height_, classifier.size_weight_});
      if (opencv_svms) {
        cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
        svm->read(node);
        if (!svm->isTrained() || svm->getVarCount() != features ||
            svm->getKernelType() != cv::ml::SVM::LINEAR) {
          throw InputError(path, field, "not a trained linear SVM of HOG features");
        }
        classifier.impl_->svms.push_back(ToLinear(*svm));
        continue;
      }
      LinearSvm svm;
      try {
        node["weights"] >> svm.weights;
      } catch (const cv::Exception& error) {
        throw InputError(path, field + ".weights", std::string("unreadable: ") + error.what());
      }
      const cv::FileNode rho = node["rho"];
      if (svm.weights.rows != 1 || svm.weights.cols != features || svm.weights.type() != CV_32F ||
          !cv::checkRange(svm.weights)) {
        throw InputError(path, field + ".weights",
                         "missing, or not " + std::to_string(features) + " finite floats");
      }
      if (!rho.isReal() || !std::isfinite(static_cast<double>(rho))) {
        throw InputError(path, field + ".rho", "missing or not a finite number");
      }
      svm.rho = static_cast<double>(rho);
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
    throw InputError("", "--test-fraction",
                     "must be in (0, 1), got " + std::to_string(test_fraction));
  }
  std::set<std::string> scene_set;
  for (const LabelledCrop& crop : crops) scene_set.insert(crop.scene);
  std::vector<std::string> scenes(scene_set.begin(), scene_set.end());
  // A seeded shuffle (Fisher-Yates with the project's generator), then the first part is test.
  Random random(seed);
  for (size_t i = scenes.size(); i > 1; --i)
    std::swap(scenes[i - 1], scenes[random.Index(static_cast<int>(i))]);
  size_t test_count = static_cast<size_t>(std::lround(test_fraction * scenes.size()));
  if (scenes.size() >= 2) test_count = std::clamp<size_t>(test_count, 1, scenes.size() - 1);
  const std::set<std::string> test_scenes(scenes.begin(), scenes.begin() + test_count);
  for (const LabelledCrop& crop : crops) {
    (test_scenes.count(crop.scene) ? test : train)->push_back(crop);
  }
}

}  // namespace meshgrasp
