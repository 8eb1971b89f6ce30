// The shared scoring rules on hand-made inputs: an object's segment by coverage of its visible
// pixels with a purity gate, and Jaccard averaged over the regions the truth shows.
#include "perception/evaluation/detection_scoring.h"

#include <gtest/gtest.h>

namespace meshgrasp {
namespace {

// A 10 x 1 frame with depth everywhere but pixel 9.
RgbdFrame Strip() {
  RgbdFrame frame;
  frame.intrinsics.width_px = 10;
  frame.intrinsics.height_px = 1;
  frame.depth_m.assign(10, 1.0f);
  frame.depth_m[9] = 0.0f;
  frame.color_rgb.assign(30, 0);
  return frame;
}

Segment SegmentOf(int begin, int end) {
  Segment segment;
  segment.mask.assign(10, 0);
  for (int i = begin; i < end; ++i) segment.mask[i] = 1;
  segment.pixel_count = end - begin;
  return segment;
}

TEST(DetectionScoringTest, TheObjectsSegmentHoldsMostOfItsVisiblePixels) {
  const RgbdFrame frame = Strip();
  SegmentationResult segmentation;
  segmentation.segments = {SegmentOf(0, 3), SegmentOf(3, 10)};
  // The object covers pixels 2..9: one in the first segment, six read ones in the second (pixel
  // 9 has no depth and does not count).
  std::vector<std::uint16_t> labels(10, 0);
  for (int i = 2; i < 10; ++i) labels[i] = 255;
  ObjectSegment found = FindObjectSegment(segmentation, frame, labels, 255, 0.5);
  EXPECT_EQ(found.segment, 1);
  EXPECT_EQ(found.pixels, 7);
  EXPECT_NEAR(found.purity, 6.0 / 7.0, 1e-12);
  EXPECT_TRUE(found.segmented);
  // Under the purity gate it is found but not segmented.
  found = FindObjectSegment(segmentation, frame, labels, 255, 0.9);
  EXPECT_EQ(found.segment, 1);
  EXPECT_FALSE(found.segmented);
  // An object no segment holds.
  EXPECT_EQ(
      FindObjectSegment(segmentation, frame, std::vector<std::uint16_t>(10, 0), 255, 0.5).segment,
      -1);
}

TEST(DetectionScoringTest, HiddenTruthRegionsAreLeftOutOfTheMean) {
  std::vector<TransferredRegion> predicted(3);
  predicted[0].rect = {0, 0, 10, 10};
  predicted[1].rect = {0, 0, 10, 10};
  predicted[2].rect = {0, 0, 10, 10};
  std::vector<TruthRegion> truth(3);
  truth[0].rect = {0, 0, 10, 10};  // J = 1
  truth[1].rect = {5, 0, 10, 10};  // J = 50 / 150
  truth[2].hidden = true;          // left out
  const std::vector<RegionScore> scores = ScoreRegions(predicted, truth);
  ASSERT_EQ(scores.size(), 3u);
  EXPECT_DOUBLE_EQ(scores[0].jaccard, 1.0);
  EXPECT_NEAR(scores[1].jaccard, 1.0 / 3.0, 1e-12);
  EXPECT_TRUE(scores[2].truth_hidden);
  EXPECT_NEAR(MeanJaccard(scores), (1.0 + 1.0 / 3.0) / 2.0, 1e-12);
  EXPECT_EQ(MeanJaccard({scores[2]}), 0.0);
}

}  // namespace
}  // namespace meshgrasp
