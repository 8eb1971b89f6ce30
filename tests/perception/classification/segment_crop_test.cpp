// The crops the classifier sees of a segment (segment_crop.h), on hand-made frames.
#include "perception/classification/segment_crop.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// A 160 x 120 frame: a grey-50 background at 0.8 m, and a bright (200) box at 0.7 m in columns
// 60..89 and rows 40..79.
RgbdFrame BoxFrame() {
  RgbdFrame frame;
  frame.intrinsics = {160, 120, 100.0, 120.0, 80.0, 60.0};
  frame.color_rgb.assign(160 * 120 * 3, 50);
  frame.depth_m.assign(160 * 120, 0.8f);
  for (int v = 40; v < 80; ++v) {
    for (int u = 60; u < 90; ++u) {
      frame.depth_m[v * 160 + u] = 0.7f;
      for (int k = 0; k < 3; ++k) frame.color_rgb[(v * 160 + u) * 3 + k] = 200;
    }
  }
  return frame;
}

Segment BoxSegment() {
  Segment segment;
  segment.x = 60, segment.y = 40, segment.w = 30, segment.h = 40, segment.distance_m = 0.7;
  segment.mask.assign(160 * 120, 0);
  for (int v = 40; v < 80; ++v) {
    for (int u = 60; u < 90; ++u) segment.mask[v * 160 + u] = 1;
  }
  segment.pixel_count = 30 * 40;
  segment.top_height_m = 0.12;
  return segment;
}

// The box's metric size is its pixel size at the Distance; the crops show the box, its context
// the background around it, its relief grey 128 at the Distance.
TEST(SegmentCropTest, CropOfABoxInAFrame) {
  const RgbdFrame frame = BoxFrame();
  const LabelledCrop crop = MakeSegmentCrop(frame, 60, 40, 30, 40, 0.7);
  EXPECT_FALSE(crop.extents_known);                    // no mask: no extents
  EXPECT_NEAR(crop.width_m, 30 * 0.7 / 100.0, 1e-12);  // w * Distance / fx
  EXPECT_NEAR(crop.height_m, 40 * 0.7 / 120.0, 1e-12);
  EXPECT_EQ(crop.gray.size(), 64u * 64u);
  EXPECT_EQ(crop.context_gray.size(), static_cast<size_t>(kContextSize * kContextSize));
  EXPECT_EQ(crop.context_depth.size(), static_cast<size_t>(kContextSize * kContextSize));
  EXPECT_EQ(crop.gray[32 * 64 + 32], 200);                 // inside the box: the bright object
  EXPECT_EQ(crop.context_gray[1 * kContextSize + 1], 50);  // the margin: the background
  EXPECT_EQ(crop.depth[32 * 64 + 32], 128);                // at the Distance: grey 128
  EXPECT_FALSE(crop.at_border);
  EXPECT_TRUE(MakeSegmentCrop(frame, 0, 40, 30, 40, 0.7).at_border);
  EXPECT_TRUE(MakeSegmentCrop(frame, 130, 80, 30, 40, 0.7).at_border);  // ends at the edge
}

// Relief: 128 at the reference, 1.27 grey levels per mm nearer (brighter) or farther, clamped to
// 1..255, and 0 where there is no depth.
TEST(SegmentCropTest, ReliefAroundTheReference) {
  RgbdFrame frame;
  frame.intrinsics = {4, 1, 100.0, 100.0, 2.0, 0.5};
  frame.color_rgb.assign(4 * 3, 0);
  frame.depth_m = {0.69f, 0.71f, 0.0f, 0.5f};
  const std::vector<std::uint8_t> relief = CropSegmentDepth(frame, 0, 0, 4, 1, 0.7);
  ASSERT_EQ(relief.size(), static_cast<size_t>(kCropSize * kCropSize));
  // Nearest-neighbour resizing: column c of the crop shows pixel c * 4 / 64.
  EXPECT_NEAR(relief[0], 128 + 12.7, 1.0);   // 10 mm nearer
  EXPECT_NEAR(relief[16], 128 - 12.7, 1.0);  // 10 mm farther
  EXPECT_EQ(relief[32], 0);                  // no depth
  EXPECT_EQ(relief[48], 255);                // 20 cm nearer: clamped
}

// The segment's mask cut to its box, and the crop of a segment: its extents from that mask and
// its height above the plane.
TEST(SegmentCropTest, SegmentCropHasExtentsAndHeight) {
  const RgbdFrame frame = BoxFrame();
  Segment segment = BoxSegment();
  segment.mask[40 * 160 + 60] = 0;  // one corner pixel out
  const std::vector<std::uint8_t> box_mask = SegmentBoxMask(segment, frame.width());
  ASSERT_EQ(box_mask.size(), 30u * 40u);
  EXPECT_EQ(box_mask[0], 0);
  EXPECT_EQ(box_mask[1], 1);
  EXPECT_EQ(box_mask[30 * 40 - 1], 1);
  const LabelledCrop crop = MakeSegmentCrop(frame, segment);
  ASSERT_TRUE(crop.extents_known);
  EXPECT_DOUBLE_EQ(crop.top_height_m, 0.12);
  // A flat 0.21 m x 0.233 m rectangle facing the camera: the 2nd-98th percentile spreads.
  EXPECT_NEAR(crop.extents_m[0], 39.0 / 40.0 * 40 * 0.7 / 120.0, 0.01);
  EXPECT_NEAR(crop.extents_m[1], 29.0 / 30.0 * 30 * 0.7 / 100.0, 0.01);
  EXPECT_NEAR(crop.extents_m[2], 0.0, 1e-6);
  // The segment form is the box form plus the mask's extents and the height.
  const LabelledCrop box = MakeSegmentCrop(frame, 60, 40, 30, 40, 0.7);
  EXPECT_EQ(crop.gray, box.gray);
  EXPECT_EQ(crop.depth, box.depth);
  EXPECT_EQ(crop.context_gray, box.context_gray);
}

// The extents of a rod seen obliquely: its box shrinks with the view, its longest extent does
// not; the pixels outside the mask (the background behind it) do not count.
TEST(SegmentCropTest, ExtentsOfAnObliqueRod) {
  RgbdFrame frame;
  frame.intrinsics = {320, 240, 300.0, 300.0, 160.0, 120.0};
  frame.color_rgb.assign(320 * 240 * 3, 50);
  frame.depth_m.assign(320 * 240, 1.5f);
  std::vector<std::uint8_t> mask(320 * 240, 0);
  // A 0.2 m rod along the unit direction (cos 60, 0, sin 60) from (0, 0, 0.7), 1 cm thick, its
  // depth rising along it: 0.1 m across the image, 0.173 m away from the camera.
  const Eigen::Vector3d start(-0.05, 0.0, 0.7), direction(0.5, 0.0, std::sqrt(3.0) / 2.0);
  for (int k = 0; k <= 400; ++k) {
    const Eigen::Vector3d p = start + direction * (0.2 * k / 400.0);
    const Eigen::Vector2d pixel = frame.intrinsics.Project(p);
    const int u0 = static_cast<int>(std::lround(pixel.x()));
    for (int dv = -1; dv <= 1; ++dv) {
      const int v = static_cast<int>(std::lround(pixel.y())) + dv;
      mask[v * 320 + u0] = 1;
      frame.depth_m[v * 320 + u0] = static_cast<float>(p.z());
    }
  }
  int x0 = 320, y0 = 240, x1 = 0, y1 = 0;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      if (!mask[v * 320 + u]) continue;
      x0 = std::min(x0, u), y0 = std::min(y0, v), x1 = std::max(x1, u), y1 = std::max(y1, v);
    }
  }
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<std::uint8_t> box_mask(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) box_mask[v * w + u] = mask[(y0 + v) * 320 + x0 + u];
  }
  const std::array<double, 3> extents = SegmentExtents(frame, box_mask, x0, y0, w, h);
  EXPECT_NEAR(extents[0], 0.2, 0.015);  // the rod's length, less the 2% tails
  EXPECT_LT(extents[1], 0.01);
  const BoxSize box = SegmentBoxSize(frame.intrinsics, w, h, 0.7 + 0.1 * std::sqrt(3.0) / 2.0);
  EXPECT_LT(box.width_m, 0.12);  // the box sees it foreshortened
  // Too few points: unknown (all zero).
  const std::vector<std::uint8_t> one(1, 1);
  const std::array<double, 3> none = SegmentExtents(frame, one, x0, y0, 1, 1);
  EXPECT_EQ(none[0], 0.0);
}

}  // namespace
}  // namespace meshgrasp
