// The pose check (CheckPose): a posed model that the camera sees through, or one far smaller than
// the segment, fails; one on the surface the camera sees, or hidden behind an occluder, passes.
#include "perception/pipeline/pose_check.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// A 160 x 120 camera (f = 150 px) facing a wall at z = 1 m.
RgbdFrame WallFrame(float wall_z) {
  RgbdFrame frame;
  frame.intrinsics.width_px = 160;
  frame.intrinsics.height_px = 120;
  frame.intrinsics.fx_px = frame.intrinsics.fy_px = 150.0;
  frame.intrinsics.cx_px = 79.5;
  frame.intrinsics.cy_px = 59.5;
  frame.depth_m.assign(160 * 120, wall_z);
  return frame;
}

// A 10 x 10 cm square of points in the model's z = 0 plane, its normal along -z (towards a
// camera that looks along +z), 5 mm apart.
PointCloud SquareModel() {
  PointCloud cloud;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      cloud.points.emplace_back(-0.05 + 0.005 * i, -0.05 + 0.005 * j, 0.0);
      cloud.normals.emplace_back(0.0, 0.0, -1.0);
    }
  }
  return cloud;
}

Eigen::Isometry3d At(double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.0, 0.0, z);
  return X;
}

constexpr double kDiameter = 0.1414;

TEST(PoseCheckTest, ModelOnTheSeenSurfacePasses) {
  const RgbdFrame frame = WallFrame(1.0f);
  const PointCloud model = SquareModel();
  const PoseCheck check = CheckPose(frame, model, kDiameter, model, At(1.0), PoseCheckOptions());
  EXPECT_TRUE(check.passed) << check.reason;
  EXPECT_EQ(check.violated, 0);
  EXPECT_EQ(check.supported, static_cast<int>(model.size()));
  EXPECT_TRUE(check.reason.empty());
}

TEST(PoseCheckTest, ModelTheCameraSeesThroughFails) {
  const RgbdFrame frame = WallFrame(1.0f);
  const PointCloud model = SquareModel();
  // 10 cm in front of the wall, where the camera sees the wall: every point is seen through.
  const PoseCheck check = CheckPose(frame, model, kDiameter, model, At(0.9), PoseCheckOptions());
  EXPECT_FALSE(check.passed);
  EXPECT_EQ(check.reason, "seen_through");
  EXPECT_DOUBLE_EQ(check.seen_through, 1.0);
  // Facing away from the camera, the same points say nothing.
  PointCloud away = model;
  for (Eigen::Vector3d& n : away.normals) n = -n;
  EXPECT_TRUE(CheckPose(frame, away, kDiameter, model, At(0.9), PoseCheckOptions()).passed);
  // Off: everything stands.
  PoseCheckOptions off;
  off.enabled = false;
  EXPECT_TRUE(CheckPose(frame, model, kDiameter, model, At(0.9), off).passed);
}

TEST(PoseCheckTest, ModelBehindAnOccluderOrWithoutReadingsPasses) {
  const PointCloud model = SquareModel();
  // The readings are in front of the model (an occluder at 0.5 m): nothing is seen through.
  const PoseCheck occluded =
      CheckPose(WallFrame(0.5f), model, kDiameter, model, At(1.0), PoseCheckOptions());
  EXPECT_TRUE(occluded.passed);
  EXPECT_EQ(occluded.violated + occluded.supported, 0);
  // No readings at all (depth 0): nothing counted, nothing decided.
  EXPECT_TRUE(
      CheckPose(WallFrame(0.0f), model, kDiameter, model, At(1.0), PoseCheckOptions()).passed);
}

TEST(PoseCheckTest, SegmentFarLargerThanTheModelFails) {
  const RgbdFrame frame = WallFrame(1.0f);
  const PointCloud model = SquareModel();
  // A 50 cm line of segment points on the wall, against a 14 cm model.
  PointCloud segment;
  for (int i = 0; i <= 100; ++i) segment.points.emplace_back(-0.25 + 0.005 * i, 0.0, 1.0);
  const PoseCheck check = CheckPose(frame, model, kDiameter, segment, At(1.0), PoseCheckOptions());
  EXPECT_FALSE(check.passed);
  EXPECT_EQ(check.reason, "larger_than_model");
  EXPECT_NEAR(check.segment_extent_m, 0.48, 0.011);  // the 2nd to 98th percentile span
}

TEST(PoseCheckTest, OptionsAreValidated) {
  PoseCheckOptions options;
  options.max_seen_through = 1.5;
  EXPECT_THROW(options.Validate(), InputError);
  options = PoseCheckOptions();
  options.free_space_m = std::nan("");
  EXPECT_THROW(options.Validate(), InputError);
  EXPECT_NO_THROW(PoseCheckOptions().Validate());
}

}  // namespace
}  // namespace meshgrasp
