// Depth segmentation on a ray-cast table-top scene: the support-plane extension, and Algorithm 1
// where a scene matters (black holes, topk, seeds, workspace reuse). The rules of Algorithm 1 on
// hand-made images are in depth_segmentation_test.cpp.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "perception/core/random.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {
namespace {

// ---------------------------------------------------------------------------------------------
// A table-top scene ray cast by a 640 x 480 pinhole camera (f = 475 px): a 1.0 x 0.7 m table
// top at z = 0 in W, the floor at z = -0.72 around it, three objects standing on the table.
// Pixels whose first hit is farther than kMaxRangeM read 0, as a real sensor's out-of-range.

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kMaxRangeM = 3.0;
constexpr double kFloorZ = -0.72;
constexpr double kTableHalfX = 0.5;
constexpr double kTableHalfY = 0.35;

// Ground-truth labels of the first hit along each pixel's ray.
enum Label : int { kNothing = 0, kTable = 1, kFloor = 2, kFirstObject = 3 };

struct Box {  // axis-aligned in its own frame, which is yawed about z and stands on z = base_z_m
  Eigen::Vector2d center_W;
  double yaw_rad;
  Eigen::Vector3d size_m;
  double base_z_m = 0.0;
};
struct Cylinder {  // vertical, standing on z = base_z_m
  Eigen::Vector2d center_W;
  double radius_m;
  double height_m;
  double base_z_m = 0.0;
};

struct Scene {
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;  // labelled after the boxes
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

CameraIntrinsics SceneIntrinsics() {
  CameraIntrinsics intrinsics;
  intrinsics.width_px = kWidth;
  intrinsics.height_px = kHeight;
  intrinsics.fx_px = intrinsics.fy_px = 475.0;
  intrinsics.cx_px = 319.5;
  intrinsics.cy_px = 239.5;
  return intrinsics;
}

// Camera at p_WC looking at target_W, image x to the right of the view, image y down.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& target_W) {
  const Eigen::Vector3d z = (target_W - p_WC).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x, y, z;
  X_WC.translation() = p_WC;
  return X_WC;
}

// The three objects side by side, about 0.2 m apart, seen obliquely from 0.6 m above the table
// (the optical axis 36 degrees below horizontal). They are 16 cm tall, so the band within
// plane_distance_m (8 mm) of the table that the extension removes with the table is about 3% of
// each object's pixels, well inside the 5% that the coverage checks below allow.
Scene ThreeObjectScene() {
  Scene scene;
  scene.boxes.push_back({{-0.22, 0.05}, 0.35, {0.08, 0.08, 0.16}});
  scene.boxes.push_back({{0.22, 0.0}, -0.5, {0.10, 0.06, 0.16}});
  scene.cylinders.push_back({{0.0, 0.12}, 0.045, 0.16});
  scene.X_WC = LookAt({0.0, -0.75, 0.6}, {0.0, 0.05, 0.05});
  return scene;
}

// Ray (origin o, direction d, depth along the optical axis = parameter t since d_C.z = 1) against
// the slab box [lo, hi]; returns the entry t or +inf.
double RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi) {
  double t_near = 0.0;
  double t_far = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(d[axis]) < 1e-12) {
      if (o[axis] < lo[axis] || o[axis] > hi[axis]) return t_far;
      continue;
    }
    double t0 = (lo[axis] - o[axis]) / d[axis];
    double t1 = (hi[axis] - o[axis]) / d[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return std::numeric_limits<double>::infinity();
  }
  return t_near;
}

double RayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Cylinder& cylinder) {
  double best = std::numeric_limits<double>::infinity();
  const double top_z = cylinder.base_z_m + cylinder.height_m;
  const Eigen::Vector2d oc = o.head<2>() - cylinder.center_W;
  const Eigen::Vector2d dxy = d.head<2>();
  const double a = dxy.squaredNorm();
  const double b = 2.0 * oc.dot(dxy);
  const double c = oc.squaredNorm() - cylinder.radius_m * cylinder.radius_m;
  const double discriminant = b * b - 4 * a * c;
  if (a > 0.0 && discriminant >= 0.0) {
    const double t = (-b - std::sqrt(discriminant)) / (2 * a);  // the near side
    const double z = o.z() + t * d.z();
    if (t > 0.0 && z >= cylinder.base_z_m && z <= top_z) best = t;
  }
  if (d.z() < 0.0) {  // the top cap, seen from above
    const double t = (top_z - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    if (t > 0.0 && (p.head<2>() - cylinder.center_W).norm() <= cylinder.radius_m) {
      best = std::min(best, t);
    }
  }
  return best;
}

struct Rendered {
  RgbdFrame frame;
  std::vector<int> labels;  // Label, or kFirstObject + object index
};

Rendered RenderScene(const Scene& scene) {
  Rendered out;
  out.frame.intrinsics = SceneIntrinsics();
  out.frame.depth_m.assign(kWidth * kHeight, 0.0f);
  out.labels.assign(kWidth * kHeight, kNothing);
  const Eigen::Vector3d o = scene.X_WC.translation();
  const Eigen::Matrix3d R_WC = scene.X_WC.linear();
  const CameraIntrinsics& k = out.frame.intrinsics;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3d d = R_WC * k.BackProject(u, v, 1.0);
      double best = std::numeric_limits<double>::infinity();
      int label = kNothing;
      const auto consider = [&](double t, int what) {
        if (t > 0.0 && t < best) {
          best = t;
          label = what;
        }
      };
      if (d.z() < 0.0) {
        const double t_table = -o.z() / d.z();
        const Eigen::Vector3d p = o + t_table * d;
        if (std::abs(p.x()) <= kTableHalfX && std::abs(p.y()) <= kTableHalfY) {
          consider(t_table, kTable);
        } else {
          consider((kFloorZ - o.z()) / d.z(), kFloor);
        }
      }
      int object = kFirstObject;
      for (const Box& box : scene.boxes) {
        // Into the box frame B: p_B = R_BW (p_W - c).
        const Eigen::Matrix3d R_BW =
            Eigen::AngleAxisd(-box.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d o_B =
            R_BW * (o - Eigen::Vector3d(box.center_W.x(), box.center_W.y(), box.base_z_m));
        const Eigen::Vector3d d_B = R_BW * d;
        const Eigen::Vector3d half(box.size_m.x() / 2, box.size_m.y() / 2, 0.0);
        consider(RayBox(o_B, d_B, -half, half + Eigen::Vector3d(0, 0, box.size_m.z())), object++);
      }
      for (const Cylinder& cylinder : scene.cylinders) {
        consider(RayCylinder(o, d, cylinder), object++);
      }
      if (best <= kMaxRangeM) {
        out.frame.depth_m[v * kWidth + u] = static_cast<float>(best);
        out.labels[v * kWidth + u] = label;
      }
    }
  }
  return out;
}

// Zeroes a disc of pixels (a sensor dropout) and returns how many it zeroed.
int PunchHole(Rendered* rendered, int u0, int v0, int radius_px) {
  int count = 0;
  for (int v = v0 - radius_px; v <= v0 + radius_px; ++v) {
    for (int u = u0 - radius_px; u <= u0 + radius_px; ++u) {
      if ((u - u0) * (u - u0) + (v - v0) * (v - v0) > radius_px * radius_px) continue;
      rendered->frame.depth_m[v * kWidth + u] = 0.0f;
      ++count;
    }
  }
  return count;
}

int CountLabel(const Rendered& rendered, int label) {
  return static_cast<int>(std::count(rendered.labels.begin(), rendered.labels.end(), label));
}

int Overlap(const Segment& segment, const Rendered& rendered, int label) {
  int count = 0;
  for (size_t i = 0; i < rendered.labels.size(); ++i) {
    count += segment.mask[i] && rendered.labels[i] == label;
  }
  return count;
}

// The segment holding most of the object's pixels, or -1.
int SegmentOf(const SegmentationResult& result, const Rendered& rendered, int label) {
  int best = -1;
  int best_overlap = 0;
  for (size_t s = 0; s < result.segments.size(); ++s) {
    const int overlap = Overlap(result.segments[s], rendered, label);
    if (overlap > best_overlap) {
      best = static_cast<int>(s);
      best_overlap = overlap;
    }
  }
  return best;
}

// Centroid of an object's pixels (convex silhouettes, so the centroid lies on the object).
Eigen::Vector2i Centroid(const Rendered& rendered, int label) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (int i = 0; i < kWidth * kHeight; ++i) {
    if (rendered.labels[i] != label) continue;
    sum += Eigen::Vector2d(i % kWidth, i / kWidth);
    ++count;
  }
  sum /= count;
  return {static_cast<int>(std::lround(sum.x())), static_cast<int>(std::lround(sum.y()))};
}

constexpr int kObjects = 3;

TEST(DepthSegmentationSceneTest, SceneIsWhatTheTestsAssume) {
  const Rendered rendered = RenderScene(ThreeObjectScene());
  for (int object = 0; object < kObjects; ++object) {
    EXPECT_GT(CountLabel(rendered, kFirstObject + object), 2000) << object;
  }
  EXPECT_GT(CountLabel(rendered, kTable), 100000);
  EXPECT_GT(CountLabel(rendered, kFloor), 5000);    // beside the table: tests the below-plane rule
  EXPECT_GT(CountLabel(rendered, kNothing), 1000);  // out of range at the top: a black region
}

// With the extension, each object is its own main segment; the floor seen past the table's edge
// is removed as below the plane, so topk = 3 returns exactly the three objects.
TEST(DepthSegmentationSceneTest, PlaneRemovalSeparatesObjectsOnATable) {
  const Rendered rendered = RenderScene(ThreeObjectScene());
  SegmentationOptions options;
  options.topk = 3;
  const SegmentationResult result = SegmentDepth(rendered.frame, options);

  ASSERT_TRUE(result.plane_found);
  // The table's plane in C from the scene: normal +z_W, through the origin of W.
  const Eigen::Isometry3d X_CW = ThreeObjectScene().X_WC.inverse();
  const Eigen::Vector3d n_C = X_CW.linear() * Eigen::Vector3d::UnitZ();
  const double d = -n_C.dot(X_CW.translation());
  EXPECT_GT(result.plane.head<3>().dot(n_C), 1.0 - 1e-6);  // noise-free: exact up to rounding
  EXPECT_NEAR(result.plane[3], d, 1e-4);
  EXPECT_GE(result.plane_pixels, CountLabel(rendered, kTable));
  EXPECT_GE(result.below_plane_pixels, CountLabel(rendered, kFloor));

  ASSERT_EQ(result.segments.size(), 3u);
  std::vector<int> seen;
  for (int object = 0; object < kObjects; ++object) {
    const int label = kFirstObject + object;
    const int s = SegmentOf(result, rendered, label);
    ASSERT_GE(s, 0) << object;
    seen.push_back(s);
    const Segment& segment = result.segments[s];
    // 95%: the 8 mm band at the foot removed with the table is below 5%.
    EXPECT_GE(Overlap(segment, rendered, label), 0.95 * CountLabel(rendered, label)) << object;
    for (int other = 0; other < kObjects; ++other) {
      if (other == object) continue;
      EXPECT_EQ(Overlap(segment, rendered, kFirstObject + other), 0) << object << " " << other;
    }
    EXPECT_EQ(Overlap(segment, rendered, kFloor), 0);
    // Every object is 16 cm tall, and its top is in view.
    EXPECT_NEAR(segment.top_height_m, 0.16, 0.003) << object;
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::unique(seen.begin(), seen.end()), seen.end()) << "two objects in one segment";
  for (size_t s = 1; s < result.segments.size(); ++s) {
    EXPECT_GE(result.segments[s - 1].region_pixel_count, result.segments[s].region_pixel_count);
  }
}

// The paper's version: an object standing on the table touches it at equal depth along its
// foot, so region growing joins table and objects into one DCR, the largest main segment, and
// the objects are not separated. This is the expected failure the extension exists for.
TEST(DepthSegmentationSceneTest, WithoutPlaneRemovalTableAndObjectsAreOneRegion) {
  const Rendered rendered = RenderScene(ThreeObjectScene());
  SegmentationOptions options;
  options.remove_support_plane = false;
  const SegmentationResult result = SegmentDepth(rendered.frame, options);
  EXPECT_FALSE(result.plane_found);
  EXPECT_TRUE(result.plane_mask.empty());
  ASSERT_FALSE(result.segments.empty());
  for (const Segment& segment : result.segments) EXPECT_TRUE(std::isnan(segment.top_height_m));
  const Segment& largest = result.segments[0];
  int table_and_objects = CountLabel(rendered, kTable);
  for (int object = 0; object < kObjects; ++object) {
    const int label = kFirstObject + object;
    table_and_objects += CountLabel(rendered, label);
    EXPECT_GE(Overlap(largest, rendered, label), 0.99 * CountLabel(rendered, label)) << object;
  }
  // The DCR itself (before merging) holds them: 99% allows for the few silhouette pixels of the
  // cylinder, seen at grazing incidence, that break off into small regions (merged back later).
  EXPECT_GE(largest.region_pixel_count, 0.99 * table_and_objects);
  EXPECT_EQ(Overlap(largest, rendered, kFloor), 0);  // the table edge is a depth jump
}

// Black holes: one inside an object is merged into that object (the paper's BCR rule); one on
// the open table lies in no object's hull and stays unassigned.
TEST(DepthSegmentationSceneTest, BlackHoleInsideAnObjectJoinsIt) {
  Rendered rendered = RenderScene(ThreeObjectScene());
  const int box = kFirstObject;  // the first box
  const Eigen::Vector2i c = Centroid(rendered, box);
  constexpr int kRadius = 6;
  for (int v = c.y() - kRadius; v <= c.y() + kRadius; ++v) {
    for (int u = c.x() - kRadius; u <= c.x() + kRadius; ++u) {
      ASSERT_EQ(rendered.labels[v * kWidth + u], box) << "hole must lie inside the box";
    }
  }
  PunchHole(&rendered, c.x(), c.y(), kRadius);
  // On the table in front of the middle object, well away from every silhouette.
  const int table_u = 320, table_v = 390;
  ASSERT_EQ(rendered.labels[table_v * kWidth + table_u], kTable);
  PunchHole(&rendered, table_u, table_v, 5);

  SegmentationOptions options;
  const SegmentationResult result = SegmentDepth(rendered.frame, options);
  const int s = SegmentOf(result, rendered, box);
  ASSERT_GE(s, 0);
  for (int v = c.y() - kRadius; v <= c.y() + kRadius; ++v) {
    for (int u = c.x() - kRadius; u <= c.x() + kRadius; ++u) {
      EXPECT_EQ(result.segments[s].mask[v * kWidth + u], 1) << u << "," << v;
    }
  }
  for (const Segment& segment : result.segments) {
    EXPECT_EQ(segment.mask[table_v * kWidth + table_u], 0);
  }
  EXPECT_GT(result.unassigned_pixels, 0);
}

// Sensor-like noise (1 mm at 1 m, growing with z^2): the same seed gives the same result, and
// another seed still separates the objects.
TEST(DepthSegmentationSceneTest, DeterministicForASeed) {
  Rendered rendered = RenderScene(ThreeObjectScene());
  Random noise(7);
  for (float& z : rendered.frame.depth_m) {
    if (z > 0.0f) z += static_cast<float>(0.001 * z * z * noise.Normal());
  }
  SegmentationOptions options;
  options.topk = 3;
  const SegmentationResult a = SegmentDepth(rendered.frame, options);
  const SegmentationResult b = SegmentDepth(rendered.frame, options);
  ASSERT_TRUE(a.plane_found);
  EXPECT_EQ(a.plane, b.plane);
  EXPECT_EQ(a.plane_mask, b.plane_mask);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t s = 0; s < a.segments.size(); ++s) {
    EXPECT_EQ(a.segments[s].mask, b.segments[s].mask);
    EXPECT_EQ(a.segments[s].hull, b.segments[s].hull);
    EXPECT_EQ(a.segments[s].distance_m, b.segments[s].distance_m);
  }

  options.seed = 12345;
  const SegmentationResult c = SegmentDepth(rendered.frame, options);
  ASSERT_EQ(c.segments.size(), 3u);
  for (int object = 0; object < kObjects; ++object) {
    const int label = kFirstObject + object;
    const int s = SegmentOf(c, rendered, label);
    ASSERT_GE(s, 0);
    // 90%: with noise a few more foot pixels fall within the plane band.
    EXPECT_GE(Overlap(c.segments[s], rendered, label), 0.90 * CountLabel(rendered, label));
  }
}

// topk = 1, 2, 3 returns the 1, 2, 3 largest main segments, each the same as with topk = 3.
TEST(DepthSegmentationSceneTest, TopkIsHonoured) {
  const Rendered rendered = RenderScene(ThreeObjectScene());
  SegmentationOptions options;
  options.topk = 3;
  const SegmentationResult all = SegmentDepth(rendered.frame, options);
  ASSERT_EQ(all.segments.size(), 3u);
  for (int topk = 1; topk <= 2; ++topk) {
    options.topk = topk;
    const SegmentationResult result = SegmentDepth(rendered.frame, options);
    ASSERT_EQ(static_cast<int>(result.segments.size()), topk);
    for (int s = 0; s < topk; ++s) {
      EXPECT_EQ(result.segments[s].mask, all.segments[s].mask) << topk << " " << s;
    }
  }
}

// Reusing a workspace and a result across frames of different content and options gives what
// fresh calls give.
TEST(DepthSegmentationSceneTest, IntoReusesBuffersWithoutChangingResults) {
  const Rendered scene = RenderScene(ThreeObjectScene());
  RgbdFrame black = scene.frame;
  std::fill(black.depth_m.begin(), black.depth_m.end(), 0.0f);
  SegmentationOptions five;
  SegmentationOptions paper;
  paper.remove_support_plane = false;
  SegmentationOptions two;
  two.topk = 2;
  SegmentationWorkspace workspace;
  SegmentationResult result;
  const std::vector<std::pair<const RgbdFrame*, const SegmentationOptions*>> calls = {
      {&scene.frame, &five},
      {&scene.frame, &paper},
      {&black, &five},
      {&scene.frame, &two},
      {&scene.frame, &five}};
  for (const auto& [frame, options] : calls) {
    SegmentDepthInto(*frame, *options, &workspace, &result);
    const SegmentationResult fresh = SegmentDepth(*frame, *options);
    EXPECT_EQ(result.plane_mask, fresh.plane_mask);
    EXPECT_EQ(result.plane, fresh.plane);
    EXPECT_EQ(result.plane_found, fresh.plane_found);
    EXPECT_EQ(result.unassigned_pixels, fresh.unassigned_pixels);
    EXPECT_EQ(result.depth_regions, fresh.depth_regions);
    ASSERT_EQ(result.segments.size(), fresh.segments.size());
    for (size_t s = 0; s < fresh.segments.size(); ++s) {
      EXPECT_EQ(result.segments[s].mask, fresh.segments[s].mask);
      EXPECT_EQ(result.segments[s].hull, fresh.segments[s].hull);
      EXPECT_EQ(result.segments[s].pixel_count, fresh.segments[s].pixel_count);
      EXPECT_EQ(result.segments[s].x, fresh.segments[s].x);
      EXPECT_EQ(result.segments[s].w, fresh.segments[s].w);
    }
  }
}

// A plane holding too little of the image is not accepted: nothing is removed.
TEST(DepthSegmentationSceneTest, PlaneNeedsMinFraction) {
  const Rendered rendered = RenderScene(ThreeObjectScene());
  SegmentationOptions options;
  options.plane_min_fraction = 1.0;  // the table holds well under all valid pixels
  const SegmentationResult result = SegmentDepth(rendered.frame, options);
  EXPECT_FALSE(result.plane_found);
  EXPECT_TRUE(result.plane_mask.empty());
  EXPECT_EQ(result.plane_pixels, 0);
}

// A further support surface: a 40 x 30 cm stand, 10 cm high, on the table, a can-sized cylinder
// standing on it, and beside the stand a flat 16 x 16 x 6 cm box on the table with nothing on it.
// The stand's top is removed as a support surface (something stands on it) and the cylinder is a
// segment of its own, measured from the stand; the flat box's top (as large as the smallest
// support surface allowed) stays the box's.
Scene StandScene() {
  Scene scene;
  scene.boxes.push_back({{-0.1, 0.1}, 0.0, {0.40, 0.30, 0.10}});    // the stand
  scene.boxes.push_back({{0.32, -0.05}, 0.2, {0.16, 0.16, 0.06}});  // the flat box
  scene.cylinders.push_back({{-0.12, 0.14}, 0.04, 0.14, 0.10});     // on the stand
  scene.X_WC = LookAt({0.0, -0.75, 0.6}, {0.0, 0.05, 0.05});
  return scene;
}

TEST(DepthSegmentationSceneTest, FurtherSupportSurfaceWithSomethingOnItIsRemoved) {
  const Rendered rendered = RenderScene(StandScene());
  const int stand = kFirstObject, flat_box = kFirstObject + 1, cylinder = kFirstObject + 2;
  SegmentationOptions options;
  options.topk = 4;
  const SegmentationResult result = SegmentDepth(rendered.frame, options);
  ASSERT_TRUE(result.plane_found);
  ASSERT_EQ(result.support_planes.size(), 2u);
  EXPECT_EQ(result.support_planes[0], result.plane);
  // The stand's top: parallel to the table, 10 cm nearer the camera along the normal.
  EXPECT_GT(result.support_planes[1].head<3>().dot(result.plane.head<3>()), 1.0 - 1e-6);
  EXPECT_NEAR(result.plane[3] - result.support_planes[1][3], 0.10, 1e-3);

  const int s_cylinder = SegmentOf(result, rendered, cylinder);
  const int s_box = SegmentOf(result, rendered, flat_box);
  ASSERT_GE(s_cylinder, 0);
  ASSERT_GE(s_box, 0);
  EXPECT_NE(s_cylinder, s_box);
  EXPECT_NE(s_cylinder, SegmentOf(result, rendered, stand));
  const Segment& on_stand = result.segments[s_cylinder];
  EXPECT_GE(Overlap(on_stand, rendered, cylinder), 0.93 * CountLabel(rendered, cylinder));
  EXPECT_EQ(Overlap(on_stand, rendered, stand), 0);
  EXPECT_EQ(on_stand.support_plane, 1);
  EXPECT_NEAR(on_stand.top_height_m, 0.14, 0.003);
  // The flat box keeps its top (most of its pixels): nothing stands on it. 90%: the 8 mm band at
  // the foot of its 6 cm sides goes with the table.
  const Segment& box = result.segments[s_box];
  EXPECT_GE(Overlap(box, rendered, flat_box), 0.90 * CountLabel(rendered, flat_box));
  EXPECT_EQ(box.support_plane, 0);
  EXPECT_NEAR(box.top_height_m, 0.06, 0.003);

  // The dominant plane alone: stand and cylinder are one segment.
  options.further_support_planes = 0;
  const SegmentationResult alone = SegmentDepth(rendered.frame, options);
  EXPECT_EQ(alone.support_planes.size(), 1u);
  EXPECT_EQ(SegmentOf(alone, rendered, cylinder), SegmentOf(alone, rendered, stand));
}

}  // namespace
}  // namespace meshgrasp
