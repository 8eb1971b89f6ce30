#include "perception/segmentation/colour_holes.h"

#include <gtest/gtest.h>

#include <string>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// A 60 x 40 frame, 0.5 m away, fx 100: a red object (a segment of 20 x 20 px with depth, rows
// 10..29, columns 10..29) on a green table with depth. Beside the object, without depth: a red
// strip touching it (columns 30..33, its handle in the projector's shadow), then a green strip
// (34..39, the table in that shadow); a red patch far from it (columns 50..55) and a black one
// touching the strip's far side are not joined to the object by red pixels.
class ColourHolesTest : public ::testing::Test {
 protected:
  ColourHolesTest() {
    frame_.intrinsics.width_px = 60;
    frame_.intrinsics.height_px = 40;
    frame_.intrinsics.fx_px = frame_.intrinsics.fy_px = 100.0;
    frame_.intrinsics.cx_px = 29.5;
    frame_.intrinsics.cy_px = 19.5;
    frame_.depth_m.assign(60 * 40, 0.6f);
    frame_.color_rgb.assign(60 * 40 * 3, 0);
    segment_.mask.assign(60 * 40, 0);
    for (int v = 0; v < 40; ++v) {
      for (int u = 0; u < 60; ++u) {
        const bool object = u >= 10 && u < 30 && v >= 10 && v < 30;
        const bool red_gap = (u >= 30 && u < 34 && v >= 10 && v < 30) || (u >= 50 && u < 56);
        const bool green_gap = u >= 34 && u < 40 && v >= 10 && v < 30;
        // Shading: the object's red is 150..209 in its rows, the gaps' within it.
        const std::uint8_t red = static_cast<std::uint8_t>(150 + 3 * (v % 20));
        Set(u, v, object || red_gap ? red : 20, object || red_gap ? 30 : 160, 30);
        if (object) {
          segment_.mask[v * 60 + u] = 1;
          frame_.depth_m[v * 60 + u] = 0.5f;
        }
        if (red_gap || green_gap) frame_.depth_m[v * 60 + u] = 0.0f;
      }
    }
    segment_.pixel_count = 400;
    segment_.x = segment_.y = 10;
    segment_.w = segment_.h = 20;
    segment_.distance_m = 0.5;
  }
  void Set(int u, int v, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    std::uint8_t* rgb = &frame_.color_rgb[3 * (v * 60 + u)];
    rgb[0] = r, rgb[1] = g, rgb[2] = b;
  }
  std::uint8_t Label(int u, int v) const { return holes_[v * 60 + u]; }

  RgbdFrame frame_;
  Segment segment_;
  std::vector<std::uint8_t> holes_;
};

TEST_F(ColourHolesTest, TheObjectsColourJoinedToTheSegmentIsTheObjects) {
  ColourHoleOptions options;
  options.reach_m = 0.15;  // 30 px at 0.5 m: every gap here is within reach
  holes_ = ColourSupportedHoles(frame_, segment_, options);
  ASSERT_EQ(holes_.size(), frame_.depth_m.size());
  for (int v = 10; v < 30; ++v) {
    for (int u = 30; u < 34; ++u) EXPECT_EQ(Label(u, v), kObjectHole) << u << "," << v;
    // The table in the shadow: background, but not within 2 px of the object's gap.
    EXPECT_EQ(Label(34, v), 0) << v;
    EXPECT_EQ(Label(35, v), 0) << v;
    for (int u = 36; u < 40; ++u) EXPECT_EQ(Label(u, v), kBackgroundHole) << u << "," << v;
  }
  // Pixels with depth and the segment's own say nothing; the far red patch is not joined to it.
  EXPECT_EQ(Label(20, 20), 0);
  EXPECT_EQ(Label(5, 5), 0);
  EXPECT_EQ(Label(52, 20), 0);
}

TEST_F(ColourHolesTest, AGapOutOfReachIsNotTheObjects) {
  ColourHoleOptions options;
  options.reach_m = 0.01;  // 2 px at 0.5 m
  holes_ = ColourSupportedHoles(frame_, segment_, options);
  ASSERT_FALSE(holes_.empty());
  EXPECT_EQ(Label(30, 20), kObjectHole);
  EXPECT_EQ(Label(31, 20), kObjectHole);
  EXPECT_EQ(Label(32, 20), 0);
  EXPECT_EQ(Label(33, 20), 0);
}

TEST_F(ColourHolesTest, MoreGapThanObjectSaysNothing) {
  ColourHoleOptions options;
  options.reach_m = 0.15;
  options.max_share = 0.1;  // 40 px; the red gap has 80
  holes_ = ColourSupportedHoles(frame_, segment_, options);
  ASSERT_EQ(holes_.size(), frame_.depth_m.size());
  for (std::uint8_t label : holes_) ASSERT_EQ(label, 0);
}

TEST_F(ColourHolesTest, WithoutAColourImageOrASegmentNothingIsSaid) {
  RgbdFrame grey = frame_;
  grey.color_rgb.clear();
  EXPECT_TRUE(ColourSupportedHoles(grey, segment_).empty());
  Segment empty = segment_;
  empty.mask.assign(empty.mask.size(), 0);
  EXPECT_TRUE(ColourSupportedHoles(frame_, empty).empty());
}

TEST(ColourHoleOptionsTest, InvalidValuesNameTheField) {
  const auto field = [](ColourHoleOptions options) {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  ColourHoleOptions options;
  EXPECT_EQ(field(options), "");
  options.reach_m = 0.0;
  EXPECT_NE(field(options).find("reach_m"), std::string::npos);
  options = {};
  options.bins_per_channel = 1;
  EXPECT_NE(field(options).find("bins_per_channel"), std::string::npos);
  options = {};
  options.min_object_share = 1.0;
  EXPECT_NE(field(options).find("min_object_share"), std::string::npos);
  options = {};
  options.min_ratio = -1.0;
  EXPECT_NE(field(options).find("min_ratio"), std::string::npos);
  options = {};
  options.max_share = 0.0;
  EXPECT_NE(field(options).find("max_share"), std::string::npos);
}

}  // namespace
}  // namespace meshgrasp
