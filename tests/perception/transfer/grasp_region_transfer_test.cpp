#include "perception/transfer/grasp_region_transfer.h"

#include <gtest/gtest.h>

#include "perception/core/error.h"
#include "perception/model/mesh_primitives.h"

namespace meshgrasp {
namespace {

TEST(JaccardTest, HandComputedCases) {
  // 10x10 and 10x10 overlapping in a 5x10 strip: 50 / (100 + 100 - 50) = 1/3.
  EXPECT_NEAR(Jaccard({0, 0, 10, 10}, {5, 0, 10, 10}), 1.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(Jaccard({3, 4, 7, 9}, {3, 4, 7, 9}), 1.0);
  EXPECT_DOUBLE_EQ(Jaccard({0, 0, 10, 10}, {10, 10, 5, 5}), 0.0);  // touching corners
  // Nested: 4x4 inside 8x8 -> 16 / 64.
  EXPECT_DOUBLE_EQ(Jaccard({2, 2, 4, 4}, {0, 0, 8, 8}), 0.25);
  EXPECT_DOUBLE_EQ(Jaccard({}, {0, 0, 8, 8}), 0.0);
}

TEST(JaccardTest, MaskBoundingRect) {
  std::vector<std::uint16_t> mask(20 * 10, 0);
  mask[3 * 20 + 4] = 2;
  mask[7 * 20 + 11] = 2;
  const PixelRect rect = MaskBoundingRect(mask, 20, 10, 2);
  EXPECT_EQ(rect.x, 4);
  EXPECT_EQ(rect.y, 3);
  EXPECT_EQ(rect.w, 8);
  EXPECT_EQ(rect.h, 5);
  EXPECT_TRUE(MaskBoundingRect(mask, 20, 10, 5).Empty());
}

// A 640 x 480 frame (f = 500 px) that sees a fronto-parallel plane at 0.5 m: 1 px per mm.
RgbdFrame PlaneAtHalfAMetre() {
  RgbdFrame frame;
  frame.intrinsics.fx_px = frame.intrinsics.fy_px = 500.0;
  frame.intrinsics.cx_px = 319.5;
  frame.intrinsics.cy_px = 239.5;
  frame.depth_m.assign(640 * 480, 0.5f);
  return frame;
}

// A fronto-parallel plane at 0.5 m whose "region" is the square x, y in [0, 0.05] m: under the
// true pose the predicted rectangle is that square's projection, fx * 0.05 / 0.5 = 50 px wide.
TEST(GraspRegionTransferTest, RectangleOfTheSceneNearTheTransferredRegion) {
  const RgbdFrame frame = PlaneAtHalfAMetre();
  RegionSamples region;
  region.name = "square";
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) region.points_O.emplace_back(0.001 * i, 0.001 * j, 0.0);
  }
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.translation() = Eigen::Vector3d(0, 0, 0.5);
  RegionTransferOptions options;
  options.d_m = 0.002;
  const auto transferred = TransferGraspRegions({region}, X_CO, frame, {}, options);
  ASSERT_EQ(transferred.size(), 1u);
  EXPECT_FALSE(transferred[0].hidden);
  const PixelRect& rect = transferred[0].rect;
  // Pixels within 2 mm (2 px at 0.5 m) of the square: columns 320-2 .. 369+2 (+-1 rounding).
  EXPECT_NEAR(rect.x, 318, 1);
  EXPECT_NEAR(rect.w, 54, 2);
  EXPECT_NEAR(rect.y, 238, 1);
  EXPECT_NEAR(rect.h, 54, 2);
  EXPECT_GT(Jaccard(rect, ProjectedBoundingRect(transferred[0].points_C, frame.intrinsics)), 0.85);

  // Moved 30 cm away from the camera: no scene point is near, so it is hidden, and the plane in
  // front of it hides every sample: no rectangle (nothing projected that the camera cannot see).
  X_CO.translation().z() = 0.8;
  const auto hidden = TransferGraspRegions({region}, X_CO, frame, {}, options);
  EXPECT_TRUE(hidden[0].hidden);
  EXPECT_TRUE(hidden[0].rect.Empty());

  // The paper's rule (Eq. 3, Fig. 4d) reads no scene point: the bounding box of the moved
  // samples' projections, wherever the scene is.
  options.rule = RegionTransferOptions::Rule::kProjection;
  const auto projected = TransferGraspRegions({region}, X_CO, frame, {}, options);
  EXPECT_FALSE(projected[0].hidden);
  EXPECT_NEAR(projected[0].rect.w, 500.0 * 0.05 / 0.8, 2.0);
  EXPECT_EQ(projected[0].supporting_pixels, 0);
  // With normals facing the camera, then turned away from it, no sample faces it: hidden, no
  // rectangle.
  RegionSamples facing = region;
  facing.normals_O.assign(region.points_O.size(), -Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(TransferGraspRegions({facing}, X_CO, frame, {}, options)[0].hidden);
  X_CO.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto away = TransferGraspRegions({facing}, X_CO, frame, {}, options);
  EXPECT_TRUE(away[0].hidden);
  EXPECT_TRUE(away[0].rect.Empty());
}

// Where the region meets the rest of the surface, a scene point goes to whichever is nearer:
// a 5 cm square region beside a 5 cm square of the rest, on one plane at 0.5 m. With d = 4 mm the
// plain rule (no nearest_surface) lets the region claim 4 mm (4 px) of its neighbour; the
// nearest-surface rule stops at the seam.
TEST(GraspRegionTransferTest, NearestSurfaceStopsAtTheSeam) {
  const RgbdFrame frame = PlaneAtHalfAMetre();
  RegionSamples region;
  region.name = "left";
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) {
      region.points_O.emplace_back(0.001 * i, 0.001 * j, 0.0);
      region.normals_O.emplace_back(0.0, 0.0, -1.0);  // towards the camera
      if (i > 0) {
        region.rest_points_O.emplace_back(0.05 + 0.001 * i, 0.001 * j, 0.0);
        region.rest_normals_O.emplace_back(0.0, 0.0, -1.0);
      }
    }
  }
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.translation() = Eigen::Vector3d(0, 0, 0.5);
  RegionTransferOptions options;
  options.d_m = 0.004;
  options.nearest_surface = false;
  const PixelRect paper = TransferGraspRegions({region}, X_CO, frame, {}, options)[0].rect;
  options.nearest_surface = true;
  const PixelRect nearest = TransferGraspRegions({region}, X_CO, frame, {}, options)[0].rect;
  // The region spans columns 320..369 (x = 0..50 mm at 1 px per mm).
  EXPECT_NEAR(paper.x + paper.w - 1, 369 + 4, 1);
  EXPECT_NEAR(nearest.x + nearest.w - 1, 369, 1);
  EXPECT_NEAR(nearest.x, paper.x, 0);  // no rest on the left: both rules reach 4 px past it
}

// The square x, y in [0, 0.05] m of the plane z = 0, sampled every millimetre, facing -z (the
// camera, under a pose that only moves it along z).
RegionSamples FacingSquare() {
  RegionSamples region;
  region.name = "square";
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) {
      region.points_O.emplace_back(0.001 * i, 0.001 * j, 0.0);
      region.normals_O.emplace_back(0.0, 0.0, -1.0);
    }
  }
  return region;
}

// A region the sensor returned no readings for (a grazing or thin surface) has no supporting
// scene points, so it is hidden; its rectangle then bounds its samples that nothing is seen in
// front of: the 5 cm square at 0.5 m without readings, its left half behind a surface at 0.4 m.
TEST(GraspRegionTransferTest, HiddenRegionKeepsItsVisibleProjection) {
  RgbdFrame frame = PlaneAtHalfAMetre();
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      float& z = frame.depth_m[static_cast<size_t>(v) * 640 + u];
      if (u >= 300 && u < 345 && v >= 230 && v < 300)
        z = 0.4f;  // in front: hides
      else if (u >= 315 && u < 375 && v >= 235 && v < 295)
        z = 0.0f;  // no reading
    }
  }
  const RegionSamples region = FacingSquare();
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.translation() = Eigen::Vector3d(0, 0, 0.5);
  RegionTransferOptions options;
  const TransferredRegion visible = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_TRUE(visible.hidden);
  // Columns 320..369 project the square; 320..344 are hidden behind the nearer surface.
  EXPECT_NEAR(visible.rect.x, 345, 1);
  EXPECT_NEAR(visible.rect.x + visible.rect.w - 1, 370, 1);
  EXPECT_NEAR(visible.rect.y, 240, 1);
  EXPECT_NEAR(visible.rect.h, 51, 1);
  options.visible_fallback = false;  // no rectangle for a hidden region
  const TransferredRegion none = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_TRUE(none.hidden);
  EXPECT_TRUE(none.rect.Empty());
  options.occlusion_m = 0.0;
  EXPECT_THROW(TransferGraspRegions({region}, X_CO, frame, {}, options), InputError);
}

// A supported region whose right half the sensor returned no readings for (a shadow band): those
// pixels join its rectangle under its projection, so it spans the whole square again.
TEST(GraspRegionTransferTest, UnreadPixelsUnderTheRegionJoinItsRectangle) {
  RgbdFrame frame = PlaneAtHalfAMetre();
  for (int v = 0; v < 480; ++v) {
    for (int u = 345; u < 400; ++u) frame.depth_m[static_cast<size_t>(v) * 640 + u] = 0.0f;
  }
  const RegionSamples region = FacingSquare();
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.translation() = Eigen::Vector3d(0, 0, 0.5);
  RegionTransferOptions options;
  options.unread_pixels_join = false;
  const TransferredRegion read = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_FALSE(read.hidden);
  EXPECT_NEAR(read.rect.x + read.rect.w - 1, 344, 1);  // the readings stop at column 344
  options.unread_pixels_join = true;
  const TransferredRegion joined = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_FALSE(joined.hidden);
  EXPECT_NEAR(joined.rect.x + joined.rect.w - 1, 370, 1);  // the square's projection ends at 370
  EXPECT_EQ(joined.rect.x, read.rect.x);
  EXPECT_EQ(joined.supporting_pixels, read.supporting_pixels);
}

// A region the posed model itself hides does not claim scene points: the model's wall (rest, 4 mm
// in front of the scene's, a pose error) covers the left half of a region 5 mm behind it, as a
// cup's back wall covers its handle's lower root. The scene points there lie 1 mm from the region
// and 4 mm from the wall, so nearest_surface alone lets the region claim them.
TEST(GraspRegionTransferTest, RegionHiddenByTheModelItselfClaimsNothing) {
  const RgbdFrame frame = PlaneAtHalfAMetre();
  RegionSamples region;
  region.name = "behind";
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) {
      region.points_O.emplace_back(0.001 * i, 0.001 * j, 0.001);
      region.normals_O.emplace_back(0.0, 0.0, -1.0);
      if (i <= 25) {
        region.rest_points_O.emplace_back(0.001 * i, 0.001 * j, -0.004);
        region.rest_normals_O.emplace_back(0.0, 0.0, -1.0);
      }
    }
  }
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.translation() = Eigen::Vector3d(0, 0, 0.5);
  RegionTransferOptions options;
  options.self_occlusion = false;
  const TransferredRegion all = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_NEAR(all.rect.x, 320 - 3, 1);  // the whole square (d = 4 mm: 3-4 px of margin)
  options.self_occlusion = true;
  const TransferredRegion seen = TransferGraspRegions({region}, X_CO, frame, {}, options)[0];
  EXPECT_FALSE(seen.hidden);
  // Columns 320..345 are behind the wall; the claims start at its edge (3 x 3 splats: +1).
  EXPECT_NEAR(seen.rect.x, 346 - 3, 2);
  EXPECT_EQ(seen.rect.x + seen.rect.w, all.rect.x + all.rect.w);
  options.self_occlusion_m = 0.0;
  EXPECT_THROW(TransferGraspRegions({region}, X_CO, frame, {}, options), InputError);
}

// A region partly buried in the rest of the object, as a cup's handle ends sit 1.5 mm inside its
// 4 mm wall (here a stub in a plate), keeps only its exposed samples; a region beside a convex
// edge (a cube's top face, whose samples near the edge lie behind the side faces' tangent planes)
// keeps them all.
TEST(GraspRegionTransferTest, SamplesBuriedInTheObjectAreDropped) {
  LabelledMesh plate = GridBox({0.004, 0.06, 0.06}, {0.0, 0.0, 0.0}, 0.005);     // x in +-2 mm
  LabelledMesh stub = GridBox({0.021, 0.012, 0.012}, {0.011, 0.0, 0.0}, 0.002);  // x 0.5..21.5 mm
  for (int& label : stub.labels) label = 10;
  plate.Append(stub);
  ObjectModel model;
  model.name = "plate_with_stub";
  model.mesh = plate.mesh;
  model.grasp_regions.push_back({"stub", plate.TrianglesWithLabel(10)});
  const std::vector<RegionSamples> stub_samples = SampleGraspRegions(model, 4000, 3);
  ASSERT_EQ(stub_samples.size(), 1u);
  // The buried part: 1.5 mm of the four sides and the inner end, 1/6 of the stub's area.
  for (const Eigen::Vector3d& p : stub_samples[0].points_O) {
    EXPECT_GE(p.x(), 0.0015) << p.transpose();
  }
  EXPECT_NEAR(static_cast<double>(stub_samples[0].points_O.size()), 4000.0 * 5.0 / 6.0, 120.0);
  EXPECT_EQ(stub_samples[0].normals_O.size(), stub_samples[0].points_O.size());

  LabelledMesh cube = GridBox({0.1, 0.1, 0.1}, {0.0, 0.0, 0.0}, 0.01);
  ObjectModel cube_model;
  cube_model.name = "cube";
  cube_model.mesh = cube.mesh;
  cube_model.grasp_regions.push_back({"top", cube.TrianglesWithLabel(5)});
  EXPECT_EQ(SampleGraspRegions(cube_model, 4000, 3)[0].points_O.size(), 4000u);
}

// The truth of a region is its visible pixels in the renderer's masks; under min_visible_pixels
// it is hidden and has no rectangle (nothing is projected in its place).
TEST(GraspRegionTransferTest, GroundTruthIsTheVisiblePixelsOrNothing) {
  const int width = 8, height = 6;
  std::vector<std::uint16_t> region(width * height, 0), instance(width * height, 0);
  for (int v = 1; v < 4; ++v) {
    for (int u = 2; u < 6; ++u) {
      region[v * width + u] = 2;  // region index 1
      instance[v * width + u] = 1;
    }
  }
  instance[1 * width + 2] = 3;  // another object's pixel does not count
  bool hidden = true;
  const PixelRect rect = GroundTruthRegionRect(region, instance, 1, 1, width, 5, &hidden);
  EXPECT_FALSE(hidden);
  EXPECT_EQ(rect.x, 2);
  EXPECT_EQ(rect.y, 1);
  EXPECT_EQ(rect.w, 4);
  EXPECT_EQ(rect.h, 3);
  EXPECT_TRUE(GroundTruthRegionRect(region, instance, 1, 1, width, 12, &hidden).Empty());
  EXPECT_TRUE(hidden) << "11 visible pixels, 12 needed";
  EXPECT_TRUE(GroundTruthRegionRect(region, instance, 1, 0, width, 1, &hidden).Empty());
  EXPECT_TRUE(hidden) << "region 0 has no pixel";
}

}  // namespace
}  // namespace meshgrasp
