#pragma once
// Private helpers shared by icp_refinement.cpp and fpfh_ransac_registration.cpp: conversions to
// PCL, a reusable k-d tree over a PointCloud, alignment scoring (fitness, inlier RMSE) and ICP
// from a prepared model tree. PCL types are allowed here because only .cpp files of
// meshgrasp_perception include this header (STYLE habit 7: PCL never crosses the module edge).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "perception/registration/fpfh_features.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp {
namespace internal {

using PclPoint = pcl::PointNormal;
using PclCloud = pcl::PointCloud<pcl::PointNormal>;
using PclFeatureCloud = pcl::PointCloud<pcl::FPFHSignature33>;

/// Fewest points (and correspondences) that fix a rigid transform; below this a stage returns
/// RegistrationStatus::kTooFewPoints. PCL's ICP needs 3 correspondences too.
constexpr int kMinRegistrationPoints = 3;

/// True where point `i` is finite and, if the cloud has normals, its normal is finite too.
bool IsFinitePoint(const PointCloud& cloud, size_t i);

/// One-to-one copy into a PCL cloud: PCL index i is `cloud` index i, so feature vectors stay
/// aligned. Normals are zero where the cloud has none; curvature is 0. `is_dense` is false when
/// any point is non-finite (PCL's searches then skip those points). Never *query* a PCL
/// KdTreeFLANN with a non-finite point: Debian's PCL 1.13 keeps its asserts and aborts
/// (kdtree_flann.hpp:241), which is how NaN transforms used to crash point-to-plane ICP.
PclCloud::Ptr ToPcl(const PointCloud& cloud);

/// Like ToPcl, but only the points for which IsFinitePoint holds; `kept` (if given) receives, for
/// each PCL point, its index in `cloud`. Use this for anything fed to PCL's ICP, whose
/// point-to-plane estimator goes singular on NaN normals.
PclCloud::Ptr ToPclFinite(const PointCloud& cloud, std::vector<int>* kept = nullptr);

/// One-to-one copy of descriptors into PCL's FPFH type (for SampleConsensusPrerejective).
PclFeatureCloud::Ptr ToPclFeatures(const std::vector<FpfhDescriptor>& features);

/// Isometry <-> PCL's float 4x4. ToIsometry re-orthonormalises the rotation (float products drift
/// off SO(3) by ~1e-7 per ICP iteration); a non-finite input gives a non-finite result.
Eigen::Matrix4f ToMatrix4f(const Eigen::Isometry3d& X);
Eigen::Isometry3d ToIsometry(const Eigen::Matrix4f& T);

/// Every coefficient finite.
bool IsFinite(const Eigen::Isometry3d& X);
bool IsFinite(const Eigen::Matrix4f& T);

/// An exact, static k-d tree over 3-D points (median split on the widest axis, buckets of 8
/// points stored contiguously). Written here rather than using PCL's KdTreeFLANN because FLANN
/// opens an OpenMP parallel region (and libgomp makes a futex syscall) for every single query:
/// on a 2,200-point model, 0.49 vs 3.1 us CPU per nearest-neighbour query and 2.2 vs 9.3 us per
/// 25 mm radius query, with identical results. Queries are const and thread-safe. Defined in
/// point_cloud.cpp.
class PointKdTree {
 public:
  PointKdTree() = default;
  /// Builds over the finite points of `cloud` (or of `indices` into it); queries return indices
  /// into `cloud`.
  void Build(const PclCloud& cloud, const pcl::Indices* indices = nullptr);

  /// Nearest point; false for an empty tree. `squared_distance` in m^2.
  bool Nearest(const Eigen::Vector3f& q, int* index, float* squared_distance) const;
  /// The `k` nearest, ascending in distance; returns how many were found (< k if the tree is
  /// smaller).
  int KNearest(const Eigen::Vector3f& q, int k, pcl::Indices* indices,
               std::vector<float>* squared_distances) const;
  /// All points within `radius_m` (inclusive), in tree order; returns the count.
  /// `squared_distances` may be null.
  int Radius(const Eigen::Vector3f& q, double radius_m, pcl::Indices* indices,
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
  void BuildNode(const PclCloud& cloud, int node, int begin, int end);
  void NearestIn(int node, const float* q, int* best_slot, float* best_squared) const;
  void KNearestIn(int node, const float* q, int k, int* found, int* slots, float* squared) const;
  void RadiusIn(int node, const float* q, float radius_squared, pcl::Indices* indices,
                std::vector<float>* squared_distances) const;

  std::vector<Node> nodes_;
  std::vector<float> xyz_;  ///< 3 floats per slot, in tree order
  std::vector<int> ids_;    ///< index into the built cloud, per slot
};

/// PointKdTree behind PCL's search interface, so PCL's own algorithms (ICP correspondences,
/// FPFHEstimation neighbourhoods, SampleConsensusPrerejective's inlier test) use it through
/// setSearchMethod / setSearchMethodTarget. Derives from pcl::search::KdTree because
/// Registration::setSearchMethodTarget takes exactly that type; the FLANN tree inside the base
/// is never built. Defined in point_cloud.cpp.
class PclKdTreeSearch : public pcl::search::KdTree<PclPoint> {
 public:
  using Base = pcl::search::KdTree<PclPoint>;
  using Base::nearestKSearch;
  using Base::radiusSearch;

  PclKdTreeSearch() : Base(/*sorted=*/false) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const IndicesConstPtr& indices = IndicesConstPtr()) override;
  int nearestKSearch(const PclPoint& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override;
  int radiusSearch(const PclPoint& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override;

  const PointKdTree& point_tree() const { return point_tree_; }

 private:
  PointKdTree point_tree_;
};

/// A k-d tree over the finite points of a PointCloud (IsFinitePoint), built once and reused: for
/// scoring many RANSAC hypotheses against one model and as the target search of PCL's ICP.
/// Indices returned are indices into the original `cloud`. Queries are const and thread-safe.
/// Defined in point_cloud.cpp.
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

  /// The finite points as PCL holds them (PCL index j = original index kept()[j]), and the PCL
  /// search built on them (a PclKdTreeSearch): pass both to setInputTarget and
  /// setSearchMethodTarget(tree, /*force_no_recompute=*/true) so ICP reuses the tree instead of
  /// rebuilding it. Never call setInputCloud on that search: Nearest/RadiusSearch use it too.
  const PclCloud::Ptr& pcl_cloud() const { return pcl_cloud_; }
  const pcl::search::KdTree<PclPoint>::Ptr& pcl_search() const { return search_; }
  const std::vector<int>& kept() const { return kept_; }

 private:
  PclCloud::Ptr pcl_cloud_;
  pcl::search::KdTree<PclPoint>::Ptr search_;
  const PointKdTree* tree_ = nullptr;  ///< inside *search_
  std::vector<int> kept_;
  bool has_normals_ = false;
};

/// Quality of an alignment, as Open3D's RegistrationResult defines it but from the scene's side:
/// `fitness` = inliers / finite scene points, where a scene point is an inlier if the model
/// transformed by X_CM has a point within `inlier_distance_m`; `inlier_rmse_m` = RMS distance of
/// the inliers (0 when there are none).
struct AlignmentScore {
  double fitness = 0.0;
  double inlier_rmse_m = 0.0;
  int inliers = 0;
  int scored_points = 0;  ///< finite scene points (the fitness denominator)
};

/// Scores X_CM against a model tree built in the model frame M (scene points are mapped into M by
/// X_CM^-1, so the tree is built once per model, not once per hypothesis).
AlignmentScore ScoreAlignment(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                              const Eigen::Isometry3d& X_CM, double inlier_distance_m);

/// RefineIcp from a prepared model tree (see RefineIcp in registration.h for the semantics); the
/// tree needs normals for IcpOptions::Variant::kWithNormals. Correspondences go from each scene
/// point to its nearest model point (the scene is the partial one). Fills status, X_CM, fitness,
/// inlier_rmse_m, icp_iterations and icp_ms; leaves the RANSAC fields at their defaults.
/// Statuses: kTooFewPoints (< kMinRegistrationPoints finite points on either side),
/// kNeedsNewViewpoint (too few correspondences within max_correspondence_distance_m; X_CM left at
/// X_CM_initial), kDiverged (a non-finite estimate; X_CM left at X_CM_initial), else kOk.
/// Throws InputError only for invalid options, a non-finite X_CM_initial or missing normals.
RegistrationResult RefineIcpWithTree(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                                     const Eigen::Isometry3d& X_CM_initial,
                                     const IcpOptions& options);

}  // namespace internal
}  // namespace meshgrasp
