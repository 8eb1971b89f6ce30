#include "perception/registration/point_cloud.h"

#include <pcl/features/normal_3d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/kd_tree_pcl_internal.h"
#include "perception/registration/pcl_conversion_internal.h"

namespace meshgrasp {

bool IsFinitePoint(const PointCloud& cloud, size_t i) {
  if (!cloud.points[i].allFinite()) return false;
  return !cloud.HasNormals() || cloud.normals[i].allFinite();
}

namespace {

void RequireNormalsConsistent(const PointCloud& cloud, const char* function) {
  if (!cloud.normals.empty() && cloud.normals.size() != cloud.points.size()) {
    throw InputError("", "PointCloud.normals",
                     std::string(function) + ": " + std::to_string(cloud.normals.size()) +
                         " normals for " + std::to_string(cloud.points.size()) + " points");
  }
}

// 21 bits per axis: +-2^20 voxels, i.e. +-5.2 km at 5 mm; far beyond any depth camera's range.
constexpr std::int64_t kVoxelAxisBits = 21;
constexpr std::int64_t kVoxelAxisHalfRange = std::int64_t{1} << (kVoxelAxisBits - 1);

// Estimates a PCA normal per point over its radius neighbourhood (PCL's computePointNormal, the
// estimator inside pcl::NormalEstimation). The neighbourhood search is done here rather than by
// NormalEstimation::compute so that its size can be checked against min_normal_neighbours without
// a second search, and with PointKdTree rather than FLANN (see kd_tree.h). Each
// normal is oriented to agree with `reference_normals[i]` where given, else towards `viewpoint`
// (PCL's flipNormalTowardsViewpoint).
PointCloud EstimateNormalsImpl(const PointCloud& cloud, const CloudOptions& options,
                               const Eigen::Vector3d& viewpoint,
                               const std::vector<Eigen::Vector3d>* reference_normals) {
  options.Validate();
  RequireNormalsConsistent(cloud, "EstimateNormals");
  PointCloud out;
  std::vector<int> kept;
  // Only positions matter here; normals the input carries are replaced.
  PointCloud positions;
  positions.points = cloud.points;
  const internal::PclCloud::Ptr pcl_cloud = internal::ToPclFinite(positions, &kept);
  if (pcl_cloud->empty()) return out;
  PointKdTree tree;
  internal::BuildPointKdTree(*pcl_cloud, nullptr, &tree);

  out.points.reserve(kept.size());
  out.normals.reserve(kept.size());
  pcl::Indices neighbours;
  Eigen::Vector4f plane;
  float curvature = 0.0f;
  const float vx = static_cast<float>(viewpoint.x());
  const float vy = static_cast<float>(viewpoint.y());
  const float vz = static_cast<float>(viewpoint.z());
  for (size_t j = 0; j < pcl_cloud->size(); ++j) {
    const internal::PclPoint& p = (*pcl_cloud)[j];
    const int count =
        tree.Radius(p.getVector3fMap(), options.normal_radius_m, &neighbours, nullptr);
    if (count < options.min_normal_neighbours) continue;
    if (!pcl::computePointNormal(*pcl_cloud, neighbours, plane, curvature)) continue;
    Eigen::Vector3d n(plane[0], plane[1], plane[2]);
    if (!n.allFinite() || n.squaredNorm() < 0.5) continue;  // PCA gives unit vectors or NaN
    const int i = kept[j];
    if (reference_normals != nullptr) {
      if (n.dot((*reference_normals)[i]) < 0.0) n = -n;
    } else {
      pcl::flipNormalTowardsViewpoint(p, vx, vy, vz, n);
    }
    out.points.push_back(cloud.points[i]);
    out.normals.push_back(n.normalized());
  }
  return out;
}

}  // namespace

void CloudOptions::Validate() const {
  if (!(std::isfinite(voxel_size_m) && voxel_size_m > 0.0)) {
    throw InputError("", "CloudOptions.voxel_size_m",
                     "must be positive and finite, got " + std::to_string(voxel_size_m));
  }
  if (!(std::isfinite(normal_radius_m) && normal_radius_m > 0.0)) {
    throw InputError("", "CloudOptions.normal_radius_m",
                     "must be positive and finite, got " + std::to_string(normal_radius_m));
  }
  // A plane through fewer than 3 points is undefined.
  if (min_normal_neighbours < 3) {
    throw InputError("", "CloudOptions.min_normal_neighbours",
                     "must be at least 3, got " + std::to_string(min_normal_neighbours));
  }
}

PointCloud BackProjectDepth(const RgbdFrame& frame, const std::vector<std::uint8_t>& mask) {
  const int width = frame.width();
  const int height = frame.height();
  if (width <= 0 || height <= 0) {
    throw InputError(
        "", "RgbdFrame.intrinsics",
        "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (frame.depth_m.size() != pixels) {
    throw InputError("", "RgbdFrame.depth_m",
                     "has " + std::to_string(frame.depth_m.size()) + " values for " +
                         std::to_string(width) + "x" + std::to_string(height) + " pixels");
  }
  if (!mask.empty() && mask.size() != pixels) {
    throw InputError(
        "", "mask",
        "has " + std::to_string(mask.size()) + " values for " + std::to_string(pixels) + " pixels");
  }
  const CameraIntrinsics& k = frame.intrinsics;
  PointCloud cloud;
  for (int v = 0; v < height; ++v) {
    const size_t row = static_cast<size_t>(v) * static_cast<size_t>(width);
    for (int u = 0; u < width; ++u) {
      const size_t index = row + static_cast<size_t>(u);
      if (!mask.empty() && mask[index] == 0) continue;
      const float z = frame.depth_m[index];
      if (!IsValidDepth(z)) continue;
      cloud.points.push_back(k.BackProject(u, v, z));
    }
  }
  return cloud;
}

CentroidSphere ComputeCentroidSphere(const PointCloud& cloud) {
  CentroidSphere sphere;
  if (cloud.points.empty()) return sphere;
  for (const Eigen::Vector3d& p : cloud.points) sphere.centroid += p;
  sphere.centroid /= static_cast<double>(cloud.points.size());
  for (const Eigen::Vector3d& p : cloud.points) {
    sphere.radius_m = std::max(sphere.radius_m, (p - sphere.centroid).norm());
  }
  return sphere;
}

// An exact centroid per voxel by sorting packed voxel keys, rather than pcl::VoxelGrid: the same
// method (PCL also sorts leaf indices and averages) in double, without the conversions to and
// from PCL's float points. The grid is anchored at the frame origin, not at the cloud's minimum
// corner as in PCL, so a point's voxel does not depend on the rest of the cloud. Normals, where
// present, are averaged and renormalised.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m, bool split_sides) {
  if (!(std::isfinite(voxel_size_m) && voxel_size_m > 0.0)) {
    throw InputError("", "voxel_size_m",
                     "must be positive and finite, got " + std::to_string(voxel_size_m));
  }
  RequireNormalsConsistent(cloud, "VoxelDownsample");
  const bool with_normals = cloud.HasNormals();
  if (split_sides && !with_normals) {
    throw InputError("", "normals", "VoxelDownsample: split_sides needs normals");
  }
  const double inverse_size = 1.0 / voxel_size_m;
  // (voxel, side, point): side is 0 unless split_sides, else 2 x the normal's dominant axis plus
  // its sign.
  std::vector<std::tuple<std::uint64_t, int, int>> keyed;
  keyed.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinitePoint(cloud, i)) continue;
    const Eigen::Vector3d cell = (cloud.points[i] * inverse_size).array().floor();
    std::uint64_t key = 0;
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(cell[axis]) >= static_cast<double>(kVoxelAxisHalfRange)) {
        throw InputError("", "voxel_size_m",
                         "too small for the cloud's extent: " + std::to_string(voxel_size_m) +
                             " m voxels overflow the grid at point " + std::to_string(i));
      }
      const auto biased =
          static_cast<std::uint64_t>(static_cast<std::int64_t>(cell[axis]) + kVoxelAxisHalfRange);
      key = (key << kVoxelAxisBits) | biased;
    }
    int side = 0;
    if (split_sides) {
      Eigen::Index axis = 0;
      cloud.normals[i].cwiseAbs().maxCoeff(&axis);
      side = 2 * static_cast<int>(axis) + (cloud.normals[i][axis] < 0.0);
    }
    keyed.emplace_back(key, side, static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());

  PointCloud out;
  const auto same_cell = [&keyed](size_t a, size_t b) {
    return std::get<0>(keyed[a]) == std::get<0>(keyed[b]) &&
           std::get<1>(keyed[a]) == std::get<1>(keyed[b]);
  };
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin;
    Eigen::Vector3d point_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    for (; end < keyed.size() && same_cell(begin, end); ++end) {
      point_sum += cloud.points[std::get<2>(keyed[end])];
      if (with_normals) normal_sum += cloud.normals[std::get<2>(keyed[end])];
    }
    out.points.push_back(point_sum / static_cast<double>(end - begin));
    if (with_normals) {
      const double norm = normal_sum.norm();
      // Opposite normals in one voxel (a thin wall) cancel; keep the first one's direction.
      out.normals.push_back(norm > 1e-9 ? Eigen::Vector3d(normal_sum / norm)
                                        : cloud.normals[std::get<2>(keyed[begin])]);
    }
    begin = end;
  }
  return out;
}

PointCloud EstimateNormals(const PointCloud& cloud, const CloudOptions& options,
                           const Eigen::Vector3d& viewpoint) {
  return EstimateNormalsImpl(cloud, options, viewpoint, nullptr);
}

PointCloud SampleModelCloud(const TriangleMesh& mesh, const CloudOptions& options, int count,
                            std::uint64_t seed) {
  options.Validate();
  if (count <= 0) {
    throw InputError("", "count", "must be positive, got " + std::to_string(count));
  }
  const std::vector<SurfaceSample> samples = SampleSurfaceUniform(mesh, count, seed);
  PointCloud dense;
  dense.points.reserve(samples.size());
  dense.normals.reserve(samples.size());
  for (const SurfaceSample& sample : samples) {
    dense.points.push_back(sample.p_O);
    dense.normals.push_back(sample.n_O);
  }
  // The averaged mesh normals of each voxel say which way is out; the normals themselves are
  // re-estimated by the same PCA as a scene's, so that model and scene FPFH features agree. With
  // model_split_sides the faces of a wall thinner than a voxel are averaged apart.
  const PointCloud voxels = VoxelDownsample(dense, options.voxel_size_m, options.model_split_sides);
  return EstimateNormalsImpl(voxels, options, Eigen::Vector3d::Zero(), &voxels.normals);
}

}  // namespace meshgrasp
