// The rules of Algorithm 1 (the paper's version, no support plane) on hand-made images; the
// table-top scene and the support-plane extension are in depth_segmentation_scene_test.cpp.
#include "perception/segmentation/depth_segmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

struct Image {
  RgbdFrame frame;
  explicit Image(int width, int height) {
    frame.intrinsics.width_px = width;
    frame.intrinsics.height_px = height;
    frame.intrinsics.fx_px = frame.intrinsics.fy_px = 50.0;
    frame.intrinsics.cx_px = (width - 1) / 2.0;
    frame.intrinsics.cy_px = (height - 1) / 2.0;
    frame.depth_m.assign(static_cast<size_t>(width) * height, 0.0f);
  }
  // Fills columns [u0, u1] x rows [v0, v1] (inclusive).
  void Fill(int u0, int u1, int v0, int v1, float z) {
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) frame.depth_m[v * frame.width() + u] = z;
    }
  }
  size_t At(int u, int v) const { return static_cast<size_t>(v) * frame.width() + u; }
};

SegmentationOptions PaperOptions() {
  SegmentationOptions options;
  options.remove_support_plane = false;
  return options;
}

// Two U shapes nested in each other's openings on a black background. A small region (16 px,
// at 1.9 m) and black points lie inside both hulls: the small region joins the segment of
// closest Distance (B at 2.0 m), the black points the nearest one (A at 1.0 m), and points in no
// hull stay unassigned.
TEST(DepthSegmentationRulesTest, MergingFollowsTheDistanceRule) {
  Image image(80, 60);
  // A: a U open at the top, cols 2..77, rows 2..57, opening cols 12..67 x rows 2..47.
  image.Fill(2, 11, 2, 57, 1.0f);
  image.Fill(68, 77, 2, 57, 1.0f);
  image.Fill(12, 67, 48, 57, 1.0f);
  // B: a U inside A's opening, cols 20..59, rows 10..42, opening cols 28..51 x rows 10..34.
  image.Fill(20, 27, 10, 42, 2.0f);
  image.Fill(52, 59, 10, 42, 2.0f);
  image.Fill(28, 51, 35, 42, 2.0f);
  // A small region inside B's opening.
  image.Fill(36, 39, 20, 23, 1.9f);

  const SegmentationResult result = SegmentDepth(image.frame, PaperOptions());
  ASSERT_EQ(result.segments.size(), 2u);
  const Segment& a = result.segments[0];
  const Segment& b = result.segments[1];
  EXPECT_EQ(a.region_pixel_count, 3 * 560);
  EXPECT_EQ(b.region_pixel_count, 2 * 8 * 33 + 24 * 8);
  EXPECT_DOUBLE_EQ(a.distance_m, 1.0);
  EXPECT_NEAR(b.distance_m, 2.0, 1e-6);
  EXPECT_EQ(result.depth_regions, 3);
  EXPECT_EQ(result.black_regions, 1);  // the background, connected around the U shapes

  EXPECT_EQ(b.mask[image.At(37, 21)], 1);  // the small region: |1.9 - 2.0| < |1.9 - 1.0|
  EXPECT_EQ(a.mask[image.At(37, 21)], 0);
  EXPECT_EQ(a.mask[image.At(30, 15)], 1);  // black, in both hulls: the nearest segment
  EXPECT_EQ(b.mask[image.At(30, 15)], 0);
  EXPECT_EQ(a.mask[image.At(15, 5)], 1);  // black, in A's hull only
  EXPECT_EQ(a.mask[image.At(40, 0)], 0);  // black, in no hull
  EXPECT_EQ(b.mask[image.At(40, 0)], 0);
  // A's hull is the rectangle cols 2..77 x rows 2..57; B's pixels stay B's.
  EXPECT_EQ(a.pixel_count, 76 * 56 - b.pixel_count);
  EXPECT_EQ(b.pixel_count, b.region_pixel_count + 16);  // B and its small region only
  EXPECT_EQ(a.x, 2);
  EXPECT_EQ(a.y, 2);
  EXPECT_EQ(a.w, 76);
  EXPECT_EQ(a.h, 56);
  EXPECT_EQ(a.hull.size(), 4u);
  EXPECT_EQ(result.unassigned_pixels, 80 * 60 - 76 * 56);
}

// The depth-jump criterion: |dz| < depth_jump_m + depth_jump_per_m * z, here 0.025 m at 1 m.
TEST(DepthSegmentationRulesTest, DepthJumpSplitsRegions) {
  for (const float step : {0.02f, 0.03f}) {
    Image image(40, 20);
    image.Fill(0, 19, 0, 19, 1.0f);
    image.Fill(20, 39, 0, 19, 1.0f + step);
    const SegmentationResult result = SegmentDepth(image.frame, PaperOptions());
    EXPECT_EQ(result.depth_regions, step < 0.025f ? 1 : 2) << step;
  }
  // The per-metre term: the same 3 cm step at 2 m (threshold 0.035 m) stays connected.
  Image image(40, 20);
  image.Fill(0, 19, 0, 19, 2.0f);
  image.Fill(20, 39, 0, 19, 2.03f);
  EXPECT_EQ(SegmentDepth(image.frame, PaperOptions()).depth_regions, 1);
}

// topk largest, in descending size; regions under min_region_pixels are never main segments.
TEST(DepthSegmentationRulesTest, TopkLargestAndMinRegionSize) {
  Image image(100, 20);
  image.Fill(0, 9, 0, 9, 1.0f);    // 100 px
  image.Fill(20, 39, 0, 9, 1.2f);  // 200 px
  image.Fill(50, 64, 0, 9, 1.4f);  // 150 px
  image.Fill(80, 85, 0, 5, 1.6f);  // 36 px < 50
  SegmentationOptions options = PaperOptions();
  options.topk = 2;
  SegmentationResult result = SegmentDepth(image.frame, options);
  ASSERT_EQ(result.segments.size(), 2u);
  EXPECT_EQ(result.segments[0].region_pixel_count, 200);
  EXPECT_EQ(result.segments[1].region_pixel_count, 150);
  options.topk = 10;
  result = SegmentDepth(image.frame, options);
  ASSERT_EQ(result.segments.size(), 3u);  // the 36 px region is not a main segment
  EXPECT_EQ(result.segments[2].region_pixel_count, 100);
  EXPECT_EQ(result.segments[2].x, 0);
  EXPECT_EQ(result.segments[2].w, 10);
}

TEST(DepthSegmentationRulesTest, AllBlackEmptyAndNanGiveNoSegments) {
  Image black(64, 48);
  for (const bool plane : {true, false}) {
    SegmentationOptions options;
    options.remove_support_plane = plane;
    SegmentationResult result = SegmentDepth(black.frame, options);
    EXPECT_TRUE(result.segments.empty());
    EXPECT_EQ(result.valid_pixels, 0);
    EXPECT_FALSE(result.plane_found);

    Image nan(64, 48);
    std::fill(nan.frame.depth_m.begin(), nan.frame.depth_m.end(),
              std::numeric_limits<float>::quiet_NaN());
    result = SegmentDepth(nan.frame, options);
    EXPECT_TRUE(result.segments.empty());
    EXPECT_EQ(result.valid_pixels, 0);

    RgbdFrame empty;
    empty.intrinsics.width_px = 0;
    empty.intrinsics.height_px = 0;
    EXPECT_TRUE(SegmentDepth(empty, options).segments.empty());
  }
}

// A NaN reading is a black point: a NaN hole inside a segment is merged like a zero one.
TEST(DepthSegmentationRulesTest, NanIsBlack) {
  Image image(40, 40);
  image.Fill(5, 34, 5, 34, 1.0f);
  image.Fill(15, 18, 15, 18, std::numeric_limits<float>::quiet_NaN());
  const SegmentationResult result = SegmentDepth(image.frame, PaperOptions());
  EXPECT_EQ(result.valid_pixels, 30 * 30 - 16);
  ASSERT_EQ(result.segments.size(), 1u);
  EXPECT_EQ(result.segments[0].region_pixel_count, 30 * 30 - 16);
  EXPECT_EQ(result.segments[0].pixel_count, 30 * 30);
  EXPECT_EQ(result.segments[0].mask[image.At(16, 16)], 1);
  EXPECT_DOUBLE_EQ(result.segments[0].distance_m, 1.0);
}

TEST(DepthSegmentationRulesTest, BadInputThrowsNamingTheField) {
  Image image(8, 8);
  const auto expect_field = [&image](SegmentationOptions options, const std::string& field) {
    try {
      SegmentDepth(image.frame, options);
      FAIL() << "no error for " << field;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
  };
  SegmentationOptions options;
  options.topk = 0;
  expect_field(options, "topk");
  options = {};
  options.depth_jump_m = std::numeric_limits<double>::quiet_NaN();
  expect_field(options, "depth_jump_m");
  options = {};
  options.plane_min_fraction = 1.5;
  expect_field(options, "plane_min_fraction");
  options = {};
  options.plane_confidence = 1.0;
  expect_field(options, "plane_confidence");

  image.frame.depth_m.pop_back();
  expect_field({}, "depth_m");
}

}  // namespace
}  // namespace meshgrasp
