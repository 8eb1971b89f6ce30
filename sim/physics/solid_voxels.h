#pragma once
// Solid voxels of a closed mesh: which cell centres of a regular grid are inside it (winding
// numbers along vertical rays), and how far each outside centre is from the nearest inside one
// (an exact Euclidean distance transform). The convex decomposition judges concavity with them.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim {

class SolidVoxels {
 public:
  /// A grid of cell size `h` (m) over `box` plus one empty layer around it, so that the outside
  /// region wraps the object. `mesh` must outlive the voxels (Inside reads it).
  SolidVoxels(const TriangleMesh& mesh, const AxisAlignedBox& box, double h);

  double h() const { return h_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Array3i& n() const { return n_; }
  long Index(int i, int j, int k) const { return (static_cast<long>(k) * n_[1] + j) * n_[0] + i; }
  bool inside(long index) const { return inside_[index] != 0; }
  /// Squared distance, in cells, from an outside cell centre to the nearest inside one.
  float distance2(long index) const { return distance2_[index]; }
  double Center(int axis, int i) const { return origin_[axis] + (i + 0.5) * h_; }

  /// Blocks of kBlock^3 cells and the largest distance2 of an outside cell in each.
  static constexpr int kBlock = 8;
  float block_distance2(int bi, int bj, int bk) const {
    return block_distance2_[(static_cast<size_t>(bk) * blocks_[1] + bj) * blocks_[0] + bi];
  }

  /// First cell index along `axis` whose centre is >= x (may be out of range).
  int FirstCenterAtOrAbove(int axis, double x) const {
    return static_cast<int>(std::ceil((x - origin_[axis]) / h_ - 0.5));
  }

  /// Winding-number inside test of an arbitrary point (the ray goes up from p).
  bool Inside(const Eigen::Vector3d& p) const;

 private:
  // The rays are nudged off the lattice so they never run exactly through mesh vertices or
  // edges (the generated meshes put many on x = 0 or y = 0), where crossings would be counted
  // twice or missed.
  static constexpr double kRayOffsetX = 3.1e-9;
  static constexpr double kRayOffsetY = 1.7e-9;

  // Whether the vertical line through (x, y) crosses triangle t; its height there and +1 where
  // the surface faces up (the ray leaves the solid going up), -1 where it faces down.
  bool Crossing(int t, double x, double y, double* z, int* sign) const;
  void BinTriangles();
  void Fill();
  void ComputeDistances();
  void ComputeBlockMaxima();

  const TriangleMesh& mesh_;
  double h_;
  Eigen::Vector3d origin_;
  Eigen::Array3i n_;
  std::vector<std::vector<int>> bins_;  // triangles whose xy bounds overlap each column
  std::vector<unsigned char> inside_;
  std::vector<float> distance2_;
  Eigen::Array3i blocks_;
  std::vector<float> block_distance2_;
};

}  // namespace meshgrasp::sim
