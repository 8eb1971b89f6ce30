#include "perception/registration/point_cloud.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "perception/core/error.h"
#include "perception/model/mesh_primitives.h"

namespace meshgrasp {
namespace {

CameraIntrinsics SmallCamera() {
  CameraIntrinsics k;
  k.width_px = 64;
  k.height_px = 48;
  k.fx_px = 60.0;
  k.fy_px = 55.0;
  k.cx_px = 31.5;
  k.cy_px = 23.5;
  return k;
}

// A sphere of `radius_m` about the origin, by revolving a semicircle (bottom pole to top pole).
TriangleMesh Sphere(double radius_m) {
  std::vector<ProfilePoint> profile;
  const int rings = 24;
  for (int i = 0; i <= rings; ++i) {
    const double polar = M_PI * i / rings;
    profile.push_back(
        {(i == 0 || i == rings) ? 0.0 : radius_m * std::sin(polar), -radius_m * std::cos(polar)});
  }
  return RevolveProfile(profile, std::vector<int>(rings, 0), 48).mesh;
}

TEST(PointCloudTest, BackProjectionOfATiltedPlaneMatchesTheAnalyticPoints) {
  // Plane n . p = d in C, tilted 30 deg about x; the depth of pixel (u, v) is where its ray
  // r = ((u - cx) / fx, (v - cy) / fy, 1) meets the plane: z = d / (n . r).
  const Eigen::Vector3d n(0.0, std::sin(M_PI / 6), std::cos(M_PI / 6));
  const double d = 0.7;
  RgbdFrame frame;
  frame.intrinsics = SmallCamera();
  const CameraIntrinsics& k = frame.intrinsics;
  frame.depth_m.assign(k.width_px * k.height_px, 0.0f);
  std::vector<std::uint8_t> mask(frame.depth_m.size(), 1);
  int expected = 0;
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      const Eigen::Vector3d ray((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      const size_t index = static_cast<size_t>(v) * k.width_px + u;
      frame.depth_m[index] = static_cast<float>(d / n.dot(ray));
      if (u < 10) mask[index] = 0;              // masked out
      if (v == 5) frame.depth_m[index] = 0.0f;  // no reading
      if (u >= 10 && v != 5) ++expected;
    }
  }
  const PointCloud cloud = BackProjectDepth(frame, mask);
  ASSERT_EQ(static_cast<int>(cloud.size()), expected);
  EXPECT_FALSE(cloud.HasNormals());
  // Float depth: ~1e-7 relative, so 1e-6 m bounds the plane residual at 0.7-0.9 m.
  for (const Eigen::Vector3d& p : cloud.points) EXPECT_NEAR(n.dot(p), d, 1e-6);
  // The first point is pixel (10, 0) (row-major order).
  const double z0 = d / n.dot(Eigen::Vector3d((10 - k.cx_px) / k.fx_px, -k.cy_px / k.fy_px, 1));
  EXPECT_NEAR(cloud.points[0].x(), (10 - k.cx_px) * z0 / k.fx_px, 1e-6);
  EXPECT_NEAR(cloud.points[0].y(), (0 - k.cy_px) * z0 / k.fy_px, 1e-6);
  EXPECT_NEAR(cloud.points[0].z(), z0, 1e-6);

  // An empty mask takes every pixel with a reading.
  EXPECT_EQ(static_cast<int>(BackProjectDepth(frame, {}).size()), k.width_px * (k.height_px - 1));
  EXPECT_THROW(BackProjectDepth(frame, std::vector<std::uint8_t>(3, 1)), InputError);
}

TEST(PointCloudTest, VoxelGridOfAKnownLatticeHasOneCentroidPerVoxel) {
  // A 10x10x10 lattice at 1 cm pitch, offset half a pitch so no point sits on a voxel face;
  // 2 cm voxels hold 2x2x2 points each, so 125 voxels with centroids on a 2 cm lattice.
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      for (int l = 0; l < 10; ++l) {
        cloud.points.emplace_back(0.005 + 0.01 * i, 0.005 + 0.01 * j, -0.095 + 0.01 * l);
        cloud.normals.emplace_back(0.0, 0.0, 1.0);
      }
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cloud.points.emplace_back(nan, 0.0, 0.0);  // dropped, not a voxel
  cloud.normals.emplace_back(0.0, 0.0, 1.0);
  const PointCloud voxels = VoxelDownsample(cloud, 0.02);
  ASSERT_EQ(voxels.size(), 125u);
  ASSERT_TRUE(voxels.HasNormals());
  for (size_t i = 0; i < voxels.size(); ++i) {
    const Eigen::Vector3d& p = voxels.points[i];
    for (int axis = 0; axis < 3; ++axis) {
      // Centroid of {0.005, 0.015} + 0.02 m steps is 0.01 + 0.02 m steps (z: -0.09 + ...).
      const double offset = axis == 2 ? p[axis] + 0.09 : p[axis] - 0.01;
      EXPECT_NEAR(std::remainder(offset, 0.02), 0.0, 1e-12);
    }
    EXPECT_NEAR(voxels.normals[i].z(), 1.0, 1e-12);
  }
  EXPECT_THROW(VoxelDownsample(cloud, 0.0), InputError);
  EXPECT_THROW(VoxelDownsample(cloud, 1e-9), InputError);  // the key grid would overflow
}

TEST(PointCloudTest, NormalsOfAPlaneFaceTheViewpoint) {
  PointCloud cloud;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) cloud.points.emplace_back(0.003 * i, 0.003 * j, 0.8);
  }
  cloud.points.emplace_back(1.0, 1.0, 0.8);  // isolated: no neighbours, so dropped
  const CloudOptions options;
  const PointCloud with_normals = EstimateNormals(cloud, options);
  ASSERT_EQ(with_normals.size(), cloud.size() - 1);
  ASSERT_TRUE(with_normals.HasNormals());
  // Exactly planar input: the PCA normal is exact up to float rounding.
  for (const Eigen::Vector3d& n : with_normals.normals) EXPECT_GT(-n.z(), 0.99999);

  // Seen from behind the plane, the normals flip.
  const PointCloud from_behind = EstimateNormals(cloud, options, Eigen::Vector3d(0, 0, 2));
  for (const Eigen::Vector3d& n : from_behind.normals) EXPECT_GT(n.z(), 0.99999);
}

TEST(PointCloudTest, NormalsOfASphereAreRadialAndFaceTheViewpoint) {
  // Fibonacci points on a 5 cm sphere 0.6 m in front of the camera (~4 mm spacing).
  const Eigen::Vector3d center(0.02, -0.01, 0.6);
  const double radius = 0.05;
  PointCloud cloud;
  const int count = 2000;
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double azimuth = M_PI * (3.0 - std::sqrt(5.0)) * i;
    const double r = std::sqrt(1.0 - z * z);
    cloud.points.push_back(
        center + radius * Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), z));
  }
  const PointCloud with_normals = EstimateNormals(cloud, CloudOptions());
  ASSERT_EQ(with_normals.size(), cloud.size());
  for (size_t i = 0; i < with_normals.size(); ++i) {
    const Eigen::Vector3d& p = with_normals.points[i];
    const Eigen::Vector3d& n = with_normals.normals[i];
    const Eigen::Vector3d radial = (p - center).normalized();
    // A 15 mm neighbourhood on a 50 mm sphere: the PCA normal of a spherical cap is radial by
    // symmetry; point-sampling irregularity tilts it by well under 2 deg (cos > 0.999).
    EXPECT_GT(std::abs(n.dot(radial)), 0.999);
    EXPECT_GE(n.dot(-p), 0.0);  // towards the camera at the origin
    EXPECT_NEAR(n.norm(), 1.0, 1e-9);
  }
}

TEST(PointCloudTest, ModelCloudNormalsPointOutOfASphere) {
  const CloudOptions options;
  const PointCloud model = SampleModelCloud(Sphere(0.05), options, 20000, 3);
  ASSERT_TRUE(model.HasNormals());
  // Surface area 0.0314 m^2 at 5 mm voxels: roughly area / voxel^2 = 1257 voxels (more where
  // the surface cuts voxels obliquely).
  EXPECT_GT(model.size(), 900u);
  EXPECT_LT(model.size(), 2500u);
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d radial = model.points[i].normalized();
    EXPECT_GT(model.normals[i].dot(radial), 0.99) << i;  // outward, and radial within 8 deg
  }
  // Same seed, same cloud.
  const PointCloud again = SampleModelCloud(Sphere(0.05), options, 20000, 3);
  ASSERT_EQ(again.size(), model.size());
  EXPECT_EQ(again.points[17], model.points[17]);
}

TEST(PointCloudTest, ModelCloudNormalsPointOutOfABox) {
  const Eigen::Vector3d size(0.08, 0.06, 0.10);
  const Eigen::Vector3d center(0.0, 0.0, 0.05);
  const TriangleMesh box = GridBox(size, center, 0.01).mesh;
  const PointCloud model = SampleModelCloud(box, CloudOptions(), 20000, 11);
  ASSERT_TRUE(model.HasNormals());
  int face_points = 0;
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d q = model.points[i] - center;
    const Eigen::Vector3d& n = model.normals[i];
    // Outward everywhere, including at edges and corners where the normal is a blend.
    EXPECT_GT(n.dot(q), 0.0) << i;
    // Away from edges (further than the normal radius from every other face) the normal is
    // the face's own.
    const Eigen::Vector3d to_face = 0.5 * size - q.cwiseAbs();
    int axis = 0;
    const double on_face = to_face.minCoeff(&axis);
    double second = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (a != axis) second = std::min(second, to_face[a]);
    }
    if (on_face < 0.003 && second > 0.016) {
      ++face_points;
      EXPECT_GT(std::abs(n[axis]), 0.999) << i;
    }
  }
  EXPECT_GT(face_points, 100);
}

TEST(PointCloudTest, OptionsValidateNameTheField) {
  CloudOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.normal_radius_m = -1.0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "CloudOptions.normal_radius_m");
  }
  options = CloudOptions();
  options.min_normal_neighbours = 2;
  EXPECT_THROW(options.Validate(), InputError);
  options = CloudOptions();
  options.voxel_size_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(options.Validate(), InputError);
}

// A depth-segment-like cloud through the scene pipeline: a wavy 14 cm patch at 1 mm pitch (like a
// segment at 0.6 m) down-sampled to 5 mm voxels keeps one centroid per occupied voxel, each
// inside its voxel, and every point keeps a unit normal facing the camera at the origin.
TEST(PointCloudTest, SceneCloudOfAWavyPatch) {
  PointCloud cloud;
  for (int i = 0; i < 141; ++i) {
    for (int j = 0; j < 141; ++j) {
      const double x = 0.001 * (i - 70), y = 0.001 * (j - 70);
      cloud.points.emplace_back(x, y, 0.6 + 0.01 * std::sin(40.0 * x) * std::cos(30.0 * y));
    }
  }
  const double voxel = 0.005;
  const PointCloud voxels = VoxelDownsample(cloud, voxel);
  // Voxels anchored at the frame origin, as VoxelDownsample computes them.
  const auto cell = [voxel](const Eigen::Vector3d& p) {
    const Eigen::Vector3d c = (p * (1.0 / voxel)).array().floor();
    return std::make_tuple(std::lround(c.x()), std::lround(c.y()), std::lround(c.z()));
  };
  std::set<std::tuple<long, long, long>> occupied;
  for (const Eigen::Vector3d& p : cloud.points) occupied.insert(cell(p));
  EXPECT_EQ(voxels.size(), occupied.size());
  for (const Eigen::Vector3d& p : voxels.points) {
    EXPECT_TRUE(occupied.count(cell(p))) << p.transpose();
  }
  const PointCloud normals = EstimateNormals(voxels, CloudOptions());
  ASSERT_TRUE(normals.HasNormals());
  // Only points with too few neighbours may be dropped: the patch's corners, at most.
  EXPECT_GE(normals.size(), voxels.size() - 4);
  for (size_t i = 0; i < normals.size(); ++i) {
    EXPECT_NEAR(normals.normals[i].norm(), 1.0, 1e-9);
    EXPECT_GT(normals.normals[i].dot(-normals.points[i]), 0.0);
  }
}

}  // namespace
}  // namespace meshgrasp
