#pragma once
// What the classifier sees of a segment (the paper's section 4: the segment's bounding box,
// resized to 64 x 64), and what this project adds: the same box of the depth image as relief, a
// context crop around the box, the box's metric size, the segment's 3D extents and its height
// above the support plane. Training (training_crops.h) and Classify make them the same way.
// Frames and units: pixels (u right, v down), depth in metres (see camera.h).

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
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

}  // namespace meshgrasp
