#pragma once
// Exact, static k-d trees over 3-D points: PointKdTree over float points, and CloudKdTree over
// the finite points of a PointCloud, built once and queried many times (RANSAC hypotheses,
// alignment scores, ICP correspondences). Written here rather than using PCL's KdTreeFLANN
// because FLANN opens an OpenMP parallel region (and libgomp makes a futex syscall) for every
// single query, with identical results otherwise. Queries are const and thread-safe.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "perception/registration/point_cloud.h"

namespace meshgrasp {

namespace internal {
struct PclTreeView;  // kd_tree_pcl_internal.h: the PCL face of a CloudKdTree
}  // namespace internal

/// Bentley (1975), "Multidimensional binary search trees used for associative searching": median
/// split on the widest axis, buckets of 8 points stored contiguously; a query descends to the near
/// side first and visits the far side only if the splitting plane is closer than the best distance
/// so far (exact search).
class PointKdTree {
 public:
  PointKdTree() = default;
  /// Builds over the finite points of `points` (or of `indices` into it); queries return indices
  /// into `points`.
  void Build(const std::vector<Eigen::Vector3f>& points, const std::vector<int>* indices = nullptr);

  /// Nearest point; false for an empty tree or a non-finite query. `squared_distance` in m^2.
  bool Nearest(const Eigen::Vector3f& q, int* index, float* squared_distance) const;
  /// The `k` nearest, ascending in distance; returns how many were found (< k if the tree is
  /// smaller; 0 for a non-finite query).
  int KNearest(const Eigen::Vector3f& q, int k, std::vector<int>* indices,
               std::vector<float>* squared_distances) const;
  /// All points within `radius_m` (inclusive), in tree order; returns the count.
  /// `squared_distances` may be null.
  int Radius(const Eigen::Vector3f& q, double radius_m, std::vector<int>* indices,
             std::vector<float>* squared_distances) const;

  int size() const { return static_cast<int>(ids_.size()); }

 private:
  struct Node {
    float split = 0.0f;
    int axis = 0;
    int begin = 0;  ///< slots [begin, end) of a leaf
    int end = 0;
    int child = -1;  ///< children at child and child + 1; -1 for a leaf
  };
  void BuildNode(const std::vector<Eigen::Vector3f>& points, int node, int begin, int end);
  void NearestIn(int node, const float* q, int* best_slot, float* best_squared) const;
  void KNearestIn(int node, const float* q, int k, int* found, int* slots, float* squared) const;
  void RadiusIn(int node, const float* q, float radius_squared, std::vector<int>* indices,
                std::vector<float>* squared_distances) const;

  std::vector<Node> nodes_;
  std::vector<float> xyz_;  ///< 3 floats per slot, in tree order
  std::vector<int> ids_;    ///< index into the built points, per slot
};

/// A k-d tree over the finite points of a PointCloud (IsFinitePoint), in float: for scoring many
/// RANSAC hypotheses against one model and as the target search of PCL's ICP. Indices returned
/// are indices into the original `cloud`. Copies share the built tree.
class CloudKdTree {
 public:
  explicit CloudKdTree(const PointCloud& cloud);

  /// Nearest indexed point to `p`. Returns false (outputs untouched) for an empty tree or a
  /// non-finite query; otherwise `index` is into the original cloud and `squared_distance` in m^2.
  bool Nearest(const Eigen::Vector3d& p, int* index, double* squared_distance) const;

  /// Indices (into the original cloud) of points within `radius_m` of `p`, unsorted; returns the
  /// count. `squared_distances` may be null.
  int RadiusSearch(const Eigen::Vector3d& p, double radius_m, std::vector<int>* indices,
                   std::vector<float>* squared_distances = nullptr) const;

  /// Number of indexed (finite) points.
  int size() const { return static_cast<int>(kept_.size()); }
  bool has_normals() const { return has_normals_; }
  /// The original index of each indexed point, ascending.
  const std::vector<int>& kept() const { return kept_; }

  /// The finite points as PCL holds them and the PCL search built on them (kd_tree_pcl_internal.h),
  /// for registration's own .cpp files.
  const internal::PclTreeView& pcl() const { return *pcl_; }

 private:
  std::shared_ptr<const internal::PclTreeView> pcl_;
  const PointKdTree* tree_ = nullptr;  ///< inside *pcl_
  std::vector<int> kept_;
  bool has_normals_ = false;
};

}  // namespace meshgrasp
