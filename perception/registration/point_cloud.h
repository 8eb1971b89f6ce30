#pragma once
// Point clouds as plain Eigen values: back-projection of a depth segment, voxel down-sampling and
// normals by radius search (PCL inside the .cpp), and surface samples of a model.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/model/triangle_mesh.h"

namespace meshgrasp {

/// Points with optional unit normals (same length as `points`, or empty).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  bool HasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  size_t size() const { return points.size(); }
};

/// True where point `i` is finite and, if the cloud has normals, its normal is finite too.
bool IsFinitePoint(const PointCloud& cloud, size_t i);

struct CloudOptions {
  double voxel_size_m = 0.005;     ///< voxel grid leaf (5 mm, as the Open3D comparison used)
  double normal_radius_m = 0.015;  ///< neighbourhood radius for normals (the paper's `radius`)
  int min_normal_neighbours = 5;   ///< points with fewer neighbours are dropped (no stable normal)
  /// SampleModelCloud averages the two faces of a wall thinner than a voxel apart
  /// (VoxelDownsample's split_sides). One average sits inside the surface the camera sees, and a
  /// cup (4 mm wall) rode 2-10 mm high on its axis; apart, within 2 mm. Off by default: on the
  /// free-space check's 12 cup views it found the handle's turn in 9, not 11 (DEVELOPERS.md).
  bool model_split_sides = false;

  /// Throws InputError naming the field.
  void Validate() const;
};

/// Back-projects the pixels of `mask` (row-major, non-zero = in the segment; empty = every pixel)
/// with depth > 0 into the camera frame C.
PointCloud BackProjectDepth(const RgbdFrame& frame, const std::vector<std::uint8_t>& mask);

/// The centroid of a cloud's points and the largest distance of a point from it (zero for an
/// empty cloud): the bounding sphere about the centroid.
struct CentroidSphere {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};
CentroidSphere ComputeCentroidSphere(const PointCloud& cloud);

/// Voxel-grid down-sampling (centroid per voxel).
/// With `split_sides` (a cloud with normals), the points of a voxel are averaged apart by which
/// way their normals point (the axis the normal leans along most, and its sign): the two faces of
/// a wall thinner than a voxel then stay two surfaces instead of one between them.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m, bool split_sides = false);

/// Estimates unit normals by PCA over neighbours within `radius_m`, oriented towards `viewpoint`
/// (the camera origin for a scene cloud; for a model, outwards is taken from the mesh instead).
/// Points with too few neighbours or a non-finite normal are dropped, so every returned normal is
/// finite: PCL's point-to-plane ICP fails on NaN normals.
PointCloud EstimateNormals(const PointCloud& cloud, const CloudOptions& options,
                           const Eigen::Vector3d& viewpoint = Eigen::Vector3d::Zero());

/// A model cloud: `count` area-uniform surface samples (seeded) with the mesh's outward normals,
/// then down-sampled to the voxel size, normals re-estimated and oriented outwards.
PointCloud SampleModelCloud(const TriangleMesh& mesh, const CloudOptions& options, int count,
                            std::uint64_t seed);

}  // namespace meshgrasp
