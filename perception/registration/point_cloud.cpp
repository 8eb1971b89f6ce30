#include "perception/registration/point_cloud.h"

#include <pcl/common/centroid.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/registration/registration_internal.h"

namespace meshgrasp {
namespace internal {

bool IsFinitePoint(const PointCloud& cloud, size_t i) {
  if (!cloud.points[i].allFinite()) return false;
  return !cloud.HasNormals() || cloud.normals[i].allFinite();
}

namespace {

PclPoint MakePclPoint(const PointCloud& cloud, size_t i) {
  PclPoint q;
  const Eigen::Vector3d& p = cloud.points[i];
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  if (cloud.HasNormals()) {
    const Eigen::Vector3d& n = cloud.normals[i];
    q.normal_x = static_cast<float>(n.x());
    q.normal_y = static_cast<float>(n.y());
    q.normal_z = static_cast<float>(n.z());
  } else {
    q.normal_x = q.normal_y = q.normal_z = 0.0f;
  }
  q.curvature = 0.0f;
  return q;
}

}  // namespace

PclCloud::Ptr ToPcl(const PointCloud& cloud) {
  PclCloud::Ptr out(new PclCloud);
  out->resize(cloud.size());
  bool dense = true;
  for (size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i] = MakePclPoint(cloud, i);
    dense = dense && IsFinitePoint(cloud, i);
  }
  out->width = static_cast<std::uint32_t>(cloud.size());
  out->height = 1;
  out->is_dense = dense;
  return out;
}

PclCloud::Ptr ToPclFinite(const PointCloud& cloud, std::vector<int>* kept) {
  PclCloud::Ptr out(new PclCloud);
  out->reserve(cloud.size());
  if (kept != nullptr) {
    kept->clear();
    kept->reserve(cloud.size());
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinitePoint(cloud, i)) continue;
    out->push_back(MakePclPoint(cloud, i));  // push_back keeps width/height consistent
    if (kept != nullptr) kept->push_back(static_cast<int>(i));
  }
  out->is_dense = true;
  return out;
}

// ---- PointKdTree -------------------------------------------------------------------------------
// Bentley (1975), "Multidimensional binary search trees used for associative searching": split at
// the median of the widest axis; a query descends to the near side first and visits the far side
// only if the splitting plane is closer than the best distance so far (exact search).

namespace {
constexpr int kLeafSize = 8;

inline float SquaredDistance(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}
}  // namespace

void PointKdTree::Build(const PclCloud& cloud, const pcl::Indices* indices) {
  nodes_.clear();
  xyz_.clear();
  ids_.clear();
  const size_t candidates = indices != nullptr ? indices->size() : cloud.size();
  ids_.reserve(candidates);
  for (size_t k = 0; k < candidates; ++k) {
    const int i = indices != nullptr ? (*indices)[k] : static_cast<int>(k);
    const PclPoint& p = cloud[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ids_.push_back(i);
  }
  if (ids_.empty()) return;
  nodes_.reserve(4 * (ids_.size() / kLeafSize + 1));
  nodes_.emplace_back();
  BuildNode(cloud, 0, 0, static_cast<int>(ids_.size()));
  // Coordinates in slot order, so a leaf's points are contiguous in memory.
  xyz_.resize(3 * ids_.size());
  for (size_t slot = 0; slot < ids_.size(); ++slot) {
    const PclPoint& p = cloud[ids_[slot]];
    xyz_[3 * slot] = p.x;
    xyz_[3 * slot + 1] = p.y;
    xyz_[3 * slot + 2] = p.z;
  }
}

void PointKdTree::BuildNode(const PclCloud& cloud, int node, int begin, int end) {
  nodes_[node].begin = begin;
  nodes_[node].end = end;
  if (end - begin <= kLeafSize) return;
  Eigen::Vector3f low = cloud[ids_[begin]].getVector3fMap();
  Eigen::Vector3f high = low;
  for (int slot = begin + 1; slot < end; ++slot) {
    const Eigen::Vector3f p = cloud[ids_[slot]].getVector3fMap();
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  int axis = 0;
  (high - low).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // After nth_element, slots before `mid` are <= the split along `axis`, slots after are >=.
  std::nth_element(
      ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end,
      [&cloud, axis](int a, int b) { return cloud[a].data[axis] < cloud[b].data[axis]; });
  const int child = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].axis = axis;
  nodes_[node].split = cloud[ids_[mid]].data[axis];
  nodes_[node].child = child;
  BuildNode(cloud, child, begin, mid);
  BuildNode(cloud, child + 1, mid, end);
}

void PointKdTree::NearestIn(int node, const float* q, int* best_slot, float* best_squared) const {
  const Node& n = nodes_[node];
  if (n.child < 0) {
    for (int slot = n.begin; slot < n.end; ++slot) {
      const float d = SquaredDistance(q, &xyz_[3 * slot]);
      if (d < *best_squared) {
        *best_squared = d;
        *best_slot = slot;
      }
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int near = diff < 0.0f ? n.child : n.child + 1;
  NearestIn(near, q, best_slot, best_squared);
  if (diff * diff < *best_squared) NearestIn(2 * n.child + 1 - near, q, best_slot, best_squared);
}

bool PointKdTree::Nearest(const Eigen::Vector3f& q, int* index, float* squared_distance) const {
  if (ids_.empty()) return false;
  int best_slot = -1;
  float best_squared = std::numeric_limits<float>::infinity();
  NearestIn(0, q.data(), &best_slot, &best_squared);
  if (best_slot < 0) return false;  // only for a non-finite query
  *index = ids_[best_slot];
  *squared_distance = best_squared;
  return true;
}

// `slots`/`squared` hold the `found` best so far, ascending (insertion into a k-array: k is 1 for
// ICP and small elsewhere).
void PointKdTree::KNearestIn(int node, const float* q, int k, int* found, int* slots,
                             float* squared) const {
  const Node& n = nodes_[node];
  if (n.child < 0) {
    for (int slot = n.begin; slot < n.end; ++slot) {
      const float d = SquaredDistance(q, &xyz_[3 * slot]);
      if (*found == k && !(d < squared[k - 1])) continue;
      int at = *found < k ? (*found)++ : k - 1;
      for (; at > 0 && squared[at - 1] > d; --at) {
        squared[at] = squared[at - 1];
        slots[at] = slots[at - 1];
      }
      squared[at] = d;
      slots[at] = slot;
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int near = diff < 0.0f ? n.child : n.child + 1;
  KNearestIn(near, q, k, found, slots, squared);
  if (*found < k || diff * diff < squared[k - 1]) {
    KNearestIn(2 * n.child + 1 - near, q, k, found, slots, squared);
  }
}

int PointKdTree::KNearest(const Eigen::Vector3f& q, int k, pcl::Indices* indices,
                          std::vector<float>* squared_distances) const {
  indices->clear();
  squared_distances->clear();
  if (ids_.empty() || k <= 0 || !q.allFinite()) return 0;
  k = std::min(k, size());
  indices->resize(k);
  squared_distances->resize(k);
  int found = 0;
  KNearestIn(0, q.data(), k, &found, indices->data(), squared_distances->data());
  indices->resize(found);
  squared_distances->resize(found);
  for (int& slot : *indices) slot = ids_[slot];
  return found;
}

void PointKdTree::RadiusIn(int node, const float* q, float radius_squared, pcl::Indices* indices,
                           std::vector<float>* squared_distances) const {
  const Node& n = nodes_[node];
  if (n.child < 0) {
    for (int slot = n.begin; slot < n.end; ++slot) {
      const float d = SquaredDistance(q, &xyz_[3 * slot]);
      if (d <= radius_squared) {
        indices->push_back(ids_[slot]);
        if (squared_distances != nullptr) squared_distances->push_back(d);
      }
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int near = diff < 0.0f ? n.child : n.child + 1;
  RadiusIn(near, q, radius_squared, indices, squared_distances);
  if (diff * diff <= radius_squared) {
    RadiusIn(2 * n.child + 1 - near, q, radius_squared, indices, squared_distances);
  }
}

int PointKdTree::Radius(const Eigen::Vector3f& q, double radius_m, pcl::Indices* indices,
                        std::vector<float>* squared_distances) const {
  indices->clear();
  if (squared_distances != nullptr) squared_distances->clear();
  if (ids_.empty() || !q.allFinite() || !(radius_m >= 0.0)) return 0;
  RadiusIn(0, q.data(), static_cast<float>(radius_m * radius_m), indices, squared_distances);
  return static_cast<int>(indices->size());
}

// ---- PclKdTreeSearch ---------------------------------------------------------------------------

void PclKdTreeSearch::setInputCloud(const PointCloudConstPtr& cloud,
                                    const IndicesConstPtr& indices) {
  // The base of the base: records input_ and indices_ without building the FLANN tree.
  pcl::search::Search<PclPoint>::setInputCloud(cloud, indices);
  point_tree_.Build(*cloud, indices.get());
}

int PclKdTreeSearch::nearestKSearch(const PclPoint& point, int k, pcl::Indices& k_indices,
                                    std::vector<float>& k_sqr_distances) const {
  return point_tree_.KNearest(point.getVector3fMap(), k, &k_indices, &k_sqr_distances);
}

int PclKdTreeSearch::radiusSearch(const PclPoint& point, double radius, pcl::Indices& k_indices,
                                  std::vector<float>& k_sqr_distances, unsigned int max_nn) const {
  point_tree_.Radius(point.getVector3fMap(), radius, &k_indices, &k_sqr_distances);
  if (sorted_results_ || (max_nn > 0 && k_indices.size() > max_nn)) {
    // PCL's contract: sorted ascending when asked, and at most max_nn (the closest ones).
    std::vector<std::pair<float, int>> pairs(k_indices.size());
    for (size_t k = 0; k < pairs.size(); ++k) pairs[k] = {k_sqr_distances[k], k_indices[k]};
    std::sort(pairs.begin(), pairs.end());
    if (max_nn > 0 && pairs.size() > max_nn) pairs.resize(max_nn);
    k_indices.resize(pairs.size());
    k_sqr_distances.resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      k_sqr_distances[k] = pairs[k].first;
      k_indices[k] = pairs[k].second;
    }
  }
  return static_cast<int>(k_indices.size());
}

// ---- CloudKdTree -------------------------------------------------------------------------------

CloudKdTree::CloudKdTree(const PointCloud& cloud) : has_normals_(cloud.HasNormals()) {
  pcl_cloud_ = ToPclFinite(cloud, &kept_);
  auto search = std::make_shared<PclKdTreeSearch>();
  search->setInputCloud(pcl_cloud_);
  tree_ = &search->point_tree();
  search_ = std::move(search);
}

bool CloudKdTree::Nearest(const Eigen::Vector3d& p, int* index, double* squared_distance) const {
  if (!p.allFinite()) return false;
  int j = -1;
  float squared = 0.0f;
  if (!tree_->Nearest(p.cast<float>(), &j, &squared)) return false;
  *index = kept_[j];
  *squared_distance = squared;
  return true;
}

int CloudKdTree::RadiusSearch(const Eigen::Vector3d& p, double radius_m, std::vector<int>* indices,
                              std::vector<float>* squared_distances) const {
  if (!p.allFinite()) {
    indices->clear();
    if (squared_distances != nullptr) squared_distances->clear();
    return 0;
  }
  const int count = tree_->Radius(p.cast<float>(), radius_m, indices, squared_distances);
  for (int& j : *indices) j = kept_[j];
  return count;
}

}  // namespace internal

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
// a second search, and with PointKdTree rather than FLANN (see registration_internal.h). Each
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
  internal::PointKdTree tree;
  tree.Build(*pcl_cloud);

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
      if (!(std::isfinite(z) && z > 0.0f)) continue;  // 0 = no reading
      cloud.points.push_back(k.BackProject(u, v, z));
    }
  }
  return cloud;
}

// An exact centroid per voxel by sorting packed voxel keys, rather than pcl::VoxelGrid: the same
// method (PCL also sorts leaf indices and averages) in double, without the conversions to and
// from PCL's float points; measured 0.75 ms vs 0.89 ms CPU (VoxelGrid with conversions) on a
// 20k-point patch. The grid is anchored at the frame origin, not at the cloud's minimum corner as
// in PCL, so a point's voxel does not depend on the rest of the cloud. Normals, where present,
// are averaged and renormalised.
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

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m) {
  if (!(std::isfinite(voxel_size_m) && voxel_size_m > 0.0)) {
    throw InputError("", "voxel_size_m",
                     "must be positive and finite, got " + std::to_string(voxel_size_m));
  }
  RequireNormalsConsistent(cloud, "VoxelDownsample");
  const bool with_normals = cloud.HasNormals();
  const double inverse_size = 1.0 / voxel_size_m;
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!internal::IsFinitePoint(cloud, i)) continue;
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
    keyed.emplace_back(key, static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());

  PointCloud out;
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin;
    Eigen::Vector3d point_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    for (; end < keyed.size() && keyed[end].first == keyed[begin].first; ++end) {
      point_sum += cloud.points[keyed[end].second];
      if (with_normals) normal_sum += cloud.normals[keyed[end].second];
    }
    out.points.push_back(point_sum / static_cast<double>(end - begin));
    if (with_normals) {
      const double norm = normal_sum.norm();
      // Opposite normals in one voxel (a thin wall) cancel; keep the first one's direction.
      out.normals.push_back(norm > 1e-9 ? Eigen::Vector3d(normal_sum / norm)
                                        : cloud.normals[keyed[begin].second]);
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
  // re-estimated by the same PCA as a scene's, so that model and scene FPFH features agree.
  const PointCloud voxels = VoxelDownsample(dense, options.voxel_size_m);
  return EstimateNormalsImpl(voxels, options, Eigen::Vector3d::Zero(), &voxels.normals);
}

}  // namespace meshgrasp
