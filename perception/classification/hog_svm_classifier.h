#pragma once
// The paper's Classifier_obj (sections 4 and 5.1): HOG features (Dalal and Triggs 2005) of a
// segment's bounding box resized to 64 x 64, and N+1 linear SVMs one-versus-rest, the indoor
// background being class 0. OpenCV's HOGDescriptor and ml::SVM inside the .cpp.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "perception/classification/segment_classifier.h"
#include "perception/model/object_library.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {

/// A 64 x 64 grey crop (row-major, 4096 bytes) with its class (0 = background), the same box of
/// the depth image (see CropSegmentDepth; empty when the data has none), and the box's metric size
/// (see SegmentBoxSize; 0 when unknown).
struct LabelledCrop {
  std::vector<std::uint8_t> gray;
  std::vector<std::uint8_t> depth;
  /// The box widened by kContextMargin on every side, grey and relief, 32 x 32 (see
  /// CropSegmentContext; empty when not made).
  std::vector<std::uint8_t> context_gray;
  std::vector<std::uint8_t> context_depth;
  double width_m = 0.0;   ///< the segment's bounding box at its Distance, horizontally (m)
  double height_m = 0.0;  ///< ... and vertically (m)
  /// The segment's 3D extents: the spreads of its back-projected points along their principal
  /// axes, largest first (m; see SegmentExtents), when its mask was known (`extents_known`).
  std::array<double, 3> extents_m{0.0, 0.0, 0.0};
  bool extents_known = false;
  /// The segment's height above the support plane (Segment::top_height_m); NaN when no plane was
  /// found (the height features are then all 0).
  double top_height_m = std::numeric_limits<double>::quiet_NaN();
  /// The box touches the image's edge: the segment may be part of an object cut by the frame.
  bool at_border = false;
  int class_id = 0;
  /// For an object's crop: the object's index in its image's ground truth (scene_gt.json) and the
  /// share of the object's visible pixels the segment holds; -1 and 0 when not known or
  /// background. Per-object evaluation takes each object's crop of largest share.
  int object_index = -1;
  double object_share = 0.0;
  int image = -1;     ///< the image within its scene, when known
  std::string scene;  ///< which scene it came from, for splitting by scene
  std::string name;   ///< the crop's name within its scene (crops.json key), for reports
};

inline constexpr int kCropSize = 64;     ///< the paper's 64 x 64 ("according to experiments")
inline constexpr int kContextSize = 32;  ///< the context crops' side (px)
/// The context crop's margin on each side, as a share of the box's larger side: a fragment of an
/// object (a bottle's cap, a cup's rim) is told by what surrounds it.
inline constexpr double kContextMargin = 0.5;

/// The crop the classifier sees for a segment: its bounding box in the colour image, grey,
/// resized to 64 x 64 (area interpolation when shrinking).
std::vector<std::uint8_t> CropSegment(const RgbdFrame& frame, int x, int y, int w, int h);

/// The same box of the depth image as a 64 x 64 8-bit image of relief around `reference_m` (the
/// segment's Distance): 128 at the reference, brighter when nearer, 1.27 grey levels per mm over
/// +-10 cm, 0 where there is no depth. HOG of it sees the shape, whatever the colours and light.
std::vector<std::uint8_t> CropSegmentDepth(const RgbdFrame& frame, int x, int y, int w, int h,
                                           double reference_m);

/// The metric size of a segment's bounding box: its pixel size at the segment's Distance through
/// the pinhole (w * Distance / fx, h * Distance / fy). An object's size hardly depends on the
/// view, unlike its pixel size, and tells a teapot from a can or a distractor.
struct BoxSize {
  double width_m = 0.0;
  double height_m = 0.0;
};
BoxSize SegmentBoxSize(const CameraIntrinsics& intrinsics, int w_px, int h_px, double distance_m);

/// The context crops of a box: the box widened by kContextMargin * max(w, h) on every side
/// (clipped to the image), grey and relief as CropSegment and CropSegmentDepth, 32 x 32.
void CropSegmentContext(const RgbdFrame& frame, int x, int y, int w, int h, double reference_m,
                        std::vector<std::uint8_t>* gray, std::vector<std::uint8_t>* depth);

/// Everything the classifier sees of a segment with box (x, y, w, h) and Distance `distance_m`:
/// the grey, relief and context crops and the box's metric size; class 0, no scene.
LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, int x, int y, int w, int h, double distance_m);

/// The 3D extents of a segment: its pixels in box (x, y, w, h) where `box_mask` (w * h, row-major,
/// non-zero = in) is set, back-projected with the frame's depth; the 2nd-to-98th percentile spread
/// of those points along each principal axis of their covariance, largest first. Unlike the box
/// size, the longest extent hardly shortens when an object is seen obliquely: a can is 122 mm
/// long, a bottle's body without its neck longer, a distractor cylinder at most 100 mm. All 0 for
/// fewer than 10 points with depth.
std::array<double, 3> SegmentExtents(const RgbdFrame& frame,
                                     const std::vector<std::uint8_t>& box_mask, int x, int y, int w,
                                     int h);

/// The segment's mask within its box (w * h, row-major, 1 = in), cut from its image-sized mask in
/// an image `image_width` pixels wide: what SegmentExtents reads and datagen writes (crops_mask/).
std::vector<std::uint8_t> SegmentBoxMask(const Segment& segment, int image_width);

/// MakeSegmentCrop of the segment's box, with its extents from its mask and its height above the
/// support plane: what Classify sees.
LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, const Segment& segment);

struct HogSvmOptions {
  /// false: HOG of the grey colour crop only, as in the paper. true (default): HOG of the grey
  /// crop and of the depth crop, concatenated; measured side by side in the issue note.
  bool use_depth = true;
  /// true (default): the box's metric size (SegmentBoxSize) appended as soft bins of log width,
  /// log height and both together, so that a linear SVM can pick a band of sizes per class.
  bool use_size = true;
  /// true (default): HOG of the context crops (grey, and relief when use_depth) appended.
  bool use_context = true;
  /// true (default): the segment's 3D extents (SegmentExtents) appended as soft bins of the log of
  /// each and of the two largest together, weighted as the size. Held out on 600 scenes this took
  /// the bottle's whole segments from 93.1% to 99.4%: a bottle's body split from its neck has the
  /// can's diameter, and only its length tells them apart.
  bool use_extents = true;
  /// true (default): the segment's height above the support plane (top_height_m) appended as soft
  /// bins of its log, alone and together with the longest extent. A can standing seen from above
  /// shows a disc and a little side, as a short distractor cylinder does; it stands 122 mm tall,
  /// a distractor at most 100 mm.
  bool use_height = true;
  /// Scale of the size features against HOG's (every 16 px HOG block has unit norm), > 0.
  /// Held out on 600 scenes: 1 gives 93.7%, 4 and 8 93.9%.
  double size_weight = 4.0;
  /// true: each SVM weights its positives and negatives so both sides count equally.
  bool balance_classes = false;
  double c = 0.1;  ///< SVM soft-margin weight (linear kernel)
  int max_iterations = 2000;
  double epsilon = 1e-4;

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
  /// samples.
  static HogSvmClassifier Train(const std::vector<LabelledCrop>& crops,
                                const std::vector<int>& class_ids,
                                const std::vector<std::string>& class_names,
                                const HogSvmOptions& options = {});

  /// Loads a model file written by Save. Throws InputError naming the file (and the field) for a
  /// missing, corrupt or foreign file.
  static HogSvmClassifier Load(const std::string& path);
  /// Writes the model (classes, HOG parameters, each SVM as its weight vector and offset: a few
  /// hundred KB) to one YAML file, atomically. Load also reads the previous format, which held
  /// OpenCV's SVM objects (and every support vector: about 220 MB).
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

  const std::vector<int>& class_ids() const { return class_ids_; }
  const std::vector<std::string>& class_names() const { return class_names_; }
  const std::string& path() const { return path_; }
  bool uses_depth() const { return use_depth_; }
  bool uses_size() const { return use_size_; }
  bool uses_context() const { return use_context_; }
  bool uses_extents() const { return use_extents_; }
  bool uses_height() const { return use_height_; }

  HogSvmClassifier(HogSvmClassifier&&) noexcept;
  HogSvmClassifier& operator=(HogSvmClassifier&&) noexcept;
  ~HogSvmClassifier() override;

 private:
  HogSvmClassifier();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> class_ids_;
  std::vector<std::string> class_names_;
  std::string path_;
  bool use_depth_ = false;
  bool use_size_ = false;
  bool use_context_ = false;
  bool use_extents_ = false;
  bool use_height_ = false;
  double size_weight_ = 1.0;
};

/// Splits crops by scene: a seeded draw puts about `test_fraction` of the scenes (never fewer
/// than one when there are two or more) in the test part; no scene is in both.
void SplitByScene(const std::vector<LabelledCrop>& crops, double test_fraction, std::uint64_t seed,
                  std::vector<LabelledCrop>* train, std::vector<LabelledCrop>* test);

}  // namespace meshgrasp
