#pragma once
// Internal to perception/registration: the k-d trees of kd_tree.h behind PCL's search interface,
// so that PCL's own algorithms (ICP correspondences, FPFHEstimation neighbourhoods,
// SampleConsensusPrerejective's inlier test) use them. Only the .cpp files of
// perception/registration include this header (PCL types). Defined in kd_tree.cpp.

#include <pcl/search/kdtree.h>

#include <vector>

#include "perception/registration/kd_tree.h"
#include "perception/registration/pcl_conversion_internal.h"

namespace meshgrasp {
namespace internal {

/// Builds `tree` over the finite points of a PCL cloud (or of `indices` into it).
void BuildPointKdTree(const PclCloud& cloud, const pcl::Indices* indices, PointKdTree* tree);

/// PointKdTree behind PCL's search interface, set through setSearchMethod /
/// setSearchMethodTarget. Derives from pcl::search::KdTree because
/// Registration::setSearchMethodTarget takes exactly that type; the FLANN tree inside the base
/// is never built.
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

/// What a CloudKdTree holds for PCL: its finite points (PCL index j = original index
/// CloudKdTree::kept()[j]) and the PclKdTreeSearch built on them. Pass both to setInputTarget and
/// setSearchMethodTarget(search, /*force_no_recompute=*/true) so ICP reuses the tree instead of
/// rebuilding it. Never call setInputCloud on that search: CloudKdTree's queries use it too.
struct PclTreeView {
  PclCloud::Ptr cloud;
  pcl::search::KdTree<PclPoint>::Ptr search;
};

}  // namespace internal
}  // namespace meshgrasp
