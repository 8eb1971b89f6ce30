#include "perception/registration/kd_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "perception/registration/kd_tree_pcl_internal.h"
#include "perception/registration/pcl_conversion_internal.h"

namespace meshgrasp {

// ---- PointKdTree -------------------------------------------------------------------------------

namespace {
constexpr int kLeafSize = 8;

inline float SquaredDistance(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}
}  // namespace

void PointKdTree::Build(const std::vector<Eigen::Vector3f>& points,
                        const std::vector<int>* indices) {
  nodes_.clear();
  xyz_.clear();
  ids_.clear();
  const size_t candidates = indices != nullptr ? indices->size() : points.size();
  ids_.reserve(candidates);
  for (size_t k = 0; k < candidates; ++k) {
    const int i = indices != nullptr ? (*indices)[k] : static_cast<int>(k);
    if (points[i].allFinite()) ids_.push_back(i);
  }
  if (ids_.empty()) return;
  nodes_.reserve(4 * (ids_.size() / kLeafSize + 1));
  nodes_.emplace_back();
  BuildNode(points, 0, 0, static_cast<int>(ids_.size()));
  // Coordinates in slot order, so a leaf's points are contiguous in memory.
  xyz_.resize(3 * ids_.size());
  for (size_t slot = 0; slot < ids_.size(); ++slot) {
    const Eigen::Vector3f& p = points[ids_[slot]];
    xyz_[3 * slot] = p.x();
    xyz_[3 * slot + 1] = p.y();
    xyz_[3 * slot + 2] = p.z();
  }
}

void PointKdTree::BuildNode(const std::vector<Eigen::Vector3f>& points, int node, int begin,
                            int end) {
  nodes_[node].begin = begin;
  nodes_[node].end = end;
  if (end - begin <= kLeafSize) return;
  Eigen::Vector3f low = points[ids_[begin]];
  Eigen::Vector3f high = low;
  for (int slot = begin + 1; slot < end; ++slot) {
    const Eigen::Vector3f& p = points[ids_[slot]];
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  int axis = 0;
  (high - low).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // After nth_element, slots before `mid` are <= the split along `axis`, slots after are >=.
  std::nth_element(ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end,
                   [&points, axis](int a, int b) { return points[a][axis] < points[b][axis]; });
  const int child = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].axis = axis;
  nodes_[node].split = points[ids_[mid]][axis];
  nodes_[node].child = child;
  BuildNode(points, child, begin, mid);
  BuildNode(points, child + 1, mid, end);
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

int PointKdTree::KNearest(const Eigen::Vector3f& q, int k, std::vector<int>* indices,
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

void PointKdTree::RadiusIn(int node, const float* q, float radius_squared,
                           std::vector<int>* indices, std::vector<float>* squared_distances) const {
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

int PointKdTree::Radius(const Eigen::Vector3f& q, double radius_m, std::vector<int>* indices,
                        std::vector<float>* squared_distances) const {
  indices->clear();
  if (squared_distances != nullptr) squared_distances->clear();
  if (ids_.empty() || !q.allFinite() || !(radius_m >= 0.0)) return 0;
  RadiusIn(0, q.data(), static_cast<float>(radius_m * radius_m), indices, squared_distances);
  return static_cast<int>(indices->size());
}

namespace internal {

// ---- PclKdTreeSearch ---------------------------------------------------------------------------

void BuildPointKdTree(const PclCloud& cloud, const pcl::Indices* indices, PointKdTree* tree) {
  std::vector<Eigen::Vector3f> points(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) points[i] = cloud[i].getVector3fMap();
  tree->Build(points, indices);
}

void PclKdTreeSearch::setInputCloud(const PointCloudConstPtr& cloud,
                                    const IndicesConstPtr& indices) {
  // The base of the base: records input_ and indices_ without building the FLANN tree.
  pcl::search::Search<PclPoint>::setInputCloud(cloud, indices);
  BuildPointKdTree(*cloud, indices.get(), &point_tree_);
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

}  // namespace internal

// ---- CloudKdTree -------------------------------------------------------------------------------

CloudKdTree::CloudKdTree(const PointCloud& cloud) : has_normals_(cloud.HasNormals()) {
  auto view = std::make_shared<internal::PclTreeView>();
  view->cloud = internal::ToPclFinite(cloud, &kept_);
  auto search = std::make_shared<internal::PclKdTreeSearch>();
  search->setInputCloud(view->cloud);
  tree_ = &search->point_tree();
  view->search = std::move(search);
  pcl_ = std::move(view);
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

}  // namespace meshgrasp
