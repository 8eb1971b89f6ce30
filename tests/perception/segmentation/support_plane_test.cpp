// The support-plane fit on analytic depth images: a plane seen by a pinhole camera, with an
// object in front of part of it and black pixels.
#include "perception/segmentation/support_plane.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

namespace meshgrasp {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

// A table seen from above and in front: n.p + d = 0 with n towards the camera, 1 m from it.
const Eigen::Vector3d kNormal = Eigen::Vector3d(0.0, -0.6, -0.8);
constexpr double kDistanceM = 1.0;

// Every pixel's ray meets the plane (n.r < 0 over the whole image), at z = -d / (n.r).
RgbdFrame PlaneFrame() {
  RgbdFrame frame;
  frame.intrinsics.width_px = kWidth;
  frame.intrinsics.height_px = kHeight;
  frame.intrinsics.fx_px = frame.intrinsics.fy_px = 120.0;
  frame.intrinsics.cx_px = (kWidth - 1) / 2.0;
  frame.intrinsics.cy_px = (kHeight - 1) / 2.0;
  frame.depth_m.resize(static_cast<size_t>(kWidth) * kHeight);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d ray = frame.intrinsics.BackProject(u, v, 1.0);
      frame.depth_m[static_cast<size_t>(v) * kWidth + u] =
          static_cast<float>(-kDistanceM / kNormal.dot(ray));
    }
  }
  return frame;
}

TEST(SupportPlaneTest, RecoversAnAnalyticPlanePastAnObjectAndBlackPixels) {
  RgbdFrame frame = PlaneFrame();
  for (int v = 30; v < 70; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      float& z = frame.depth_m[static_cast<size_t>(v) * kWidth + u];
      if (u < 40) z = 0.0f;                                       // no reading
      if (u >= 60 && u < 100) z = 0.6f;                           // an object in front
      if (u == 120) z = std::numeric_limits<float>::quiet_NaN();  // a NaN reading is black
    }
  }
  SegmentationOptions options;
  std::vector<Eigen::Vector3f> scratch;
  Eigen::Vector4d plane;
  ASSERT_TRUE(internal::FitSupportPlane(frame, options, &scratch, &plane));
  // Noise-free depth stored as float: exact up to float rounding (about 1e-7 m at 1 m).
  EXPECT_GT(plane.head<3>().dot(kNormal), 1.0 - 1e-9);
  EXPECT_NEAR(plane[3], kDistanceM, 1e-5);
}

TEST(SupportPlaneTest, SameSeedSamePlaneAndScratchHoldsNoState) {
  const RgbdFrame frame = PlaneFrame();
  SegmentationOptions options;
  std::vector<Eigen::Vector3f> scratch;
  Eigen::Vector4d a, b;
  ASSERT_TRUE(internal::FitSupportPlane(frame, options, &scratch, &a));
  std::vector<Eigen::Vector3f> fresh;
  ASSERT_TRUE(internal::FitSupportPlane(frame, options, &fresh, &b));
  EXPECT_EQ(a, b);
  ASSERT_TRUE(internal::FitSupportPlane(frame, options, &scratch, &b));
  EXPECT_EQ(a, b);
}

TEST(SupportPlaneTest, NoPlaneWithoutReadings) {
  RgbdFrame frame = PlaneFrame();
  std::fill(frame.depth_m.begin(), frame.depth_m.end(), 0.0f);
  std::vector<Eigen::Vector3f> scratch;
  Eigen::Vector4d plane;
  EXPECT_FALSE(internal::FitSupportPlane(frame, SegmentationOptions(), &scratch, &plane));
}

TEST(SupportPlaneTest, CleanDepthTurnsNonReadingsIntoBlack) {
  EXPECT_EQ(internal::CleanDepth(1.5f), 1.5f);
  EXPECT_EQ(internal::CleanDepth(0.0f), 0.0f);
  EXPECT_EQ(internal::CleanDepth(-1.0f), 0.0f);
  EXPECT_EQ(internal::CleanDepth(std::numeric_limits<float>::quiet_NaN()), 0.0f);
  EXPECT_EQ(internal::CleanDepth(std::numeric_limits<float>::infinity()), 0.0f);
}

}  // namespace
}  // namespace meshgrasp
