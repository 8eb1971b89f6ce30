#include "perception/registration/fpfh_features.h"

#include <pcl/features/fpfh.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/kd_tree_pcl_internal.h"
#include "perception/registration/pcl_conversion_internal.h"

namespace meshgrasp {
namespace {

// The PCL indices of the finite points of `at`, each once (`kept`: each PCL point's index in the
// cloud of `cloud_size` points, as ToPclFinite gives it). An index outside the cloud is refused.
pcl::Indices RequestedPclIndices(const std::vector<int>& at, size_t cloud_size,
                                 const std::vector<int>& kept) {
  std::vector<int> pcl_index(cloud_size, -1);
  for (size_t j = 0; j < kept.size(); ++j) pcl_index[kept[j]] = static_cast<int>(j);
  std::vector<char> taken(kept.size(), 0);
  pcl::Indices out;
  for (int i : at) {
    if (i < 0 || static_cast<size_t>(i) >= cloud_size) {
      throw InputError("", "at",
                       "ComputeFpfhAt: index " + std::to_string(i) + " outside a cloud of " +
                           std::to_string(cloud_size));
    }
    const int j = pcl_index[i];
    if (j < 0 || taken[j]) continue;  // non-finite (keeps the zero descriptor), or repeated
    taken[j] = 1;
    out.push_back(j);
  }
  return out;
}

// Keeps at most `cap` of `neighbours` (0 = all): `self` and an evenly strided share of the others,
// in their order (a k-d tree's, so the share spreads over the neighbourhood). PCL's SPFH divides by
// the count less one, taking the point itself to be among them: it is kept so.
void ThinNeighbours(int self, int cap, pcl::Indices* neighbours) {
  if (cap <= 0 || neighbours->size() <= static_cast<size_t>(cap)) return;
  const size_t others = neighbours->size() - 1;
  const double stride = static_cast<double>(others) / (cap - 1);
  pcl::Indices kept = {self};
  double next = 0.0;
  size_t other = 0;
  for (int j : *neighbours) {
    if (j == self) continue;
    if (static_cast<double>(other++) < next) continue;
    next += stride;
    if (kept.size() < static_cast<size_t>(cap)) kept.push_back(j);
  }
  *neighbours = std::move(kept);
}

// FPFH from the SPFH of a sample of the cloud (FpfhOptions::spfh_points): the `requested` points
// and evenly strided others, spfh_points in all (every point when spfh_points is 0 or the cloud
// is no larger). Each sampled point gets its SPFH from its neighbours in the cloud, as in FPFH
// (at most spfh_neighbours of them, ThinNeighbours), and each requested point's descriptor is the
// distance-weighted sum of the SPFH of its neighbours *within the sample* (PCL's weighting),
// instead of its neighbours in the whole cloud. PCL's own SPFH and weighting routines do the
// work. Writes descriptors[kept[j]] for each requested PCL index j.
void SampledFpfh(const internal::PclCloud::Ptr& pcl_cloud, const std::vector<int>& kept,
                 const pcl::Indices& requested, const FpfhOptions& options,
                 std::vector<FpfhDescriptor>* descriptors_out) {
  std::vector<FpfhDescriptor>& descriptors = *descriptors_out;
  pcl::Indices sampled = requested;
  std::vector<int> row_of(pcl_cloud->size(), -1);
  for (size_t r = 0; r < sampled.size(); ++r) row_of[sampled[r]] = static_cast<int>(r);
  if (sampled.empty()) return;
  std::vector<char> wanted(sampled.size(), 1);  // the `at` points: they get descriptors
  // spfh_points 0 (with a neighbour cap): SPFH at every point.
  const size_t target = options.spfh_points > 0
                            ? std::max<size_t>(sampled.size(), options.spfh_points)
                            : pcl_cloud->size();
  const size_t free_points = pcl_cloud->size() - sampled.size();
  if (target > sampled.size() && free_points > 0) {
    // Every stride-th point not yet sampled, until the sample holds `target` points.
    const double stride = static_cast<double>(free_points) / (target - sampled.size());
    double next = 0.0;
    size_t free_index = 0;
    for (size_t j = 0; j < pcl_cloud->size() && sampled.size() < target; ++j) {
      if (row_of[j] >= 0) continue;
      if (static_cast<double>(free_index++) < next) continue;
      next += stride;
      row_of[j] = static_cast<int>(sampled.size());
      sampled.push_back(static_cast<int>(j));
      wanted.push_back(0);
    }
  }
  PointKdTree whole, sample_tree;
  internal::BuildPointKdTree(*pcl_cloud, nullptr, &whole);
  internal::BuildPointKdTree(*pcl_cloud, &sampled, &sample_tree);
  pcl::FPFHEstimation<internal::PclPoint, internal::PclPoint, pcl::FPFHSignature33> estimation;
  int bins1 = 0, bins2 = 0, bins3 = 0;
  estimation.getNrSubdivisions(bins1, bins2, bins3);
  const Eigen::Index n = static_cast<Eigen::Index>(sampled.size());
  Eigen::MatrixXf f1 = Eigen::MatrixXf::Zero(n, bins1), f2 = Eigen::MatrixXf::Zero(n, bins2),
                  f3 = Eigen::MatrixXf::Zero(n, bins3);
  pcl::Indices neighbours;
  std::vector<float> squared;
  std::vector<char> has_spfh(sampled.size(), 0);
  for (size_t r = 0; r < sampled.size(); ++r) {
    const Eigen::Vector3f q = (*pcl_cloud)[sampled[r]].getVector3fMap();
    if (whole.Radius(q, options.feature_radius_m, &neighbours, &squared) < 2) continue;
    ThinNeighbours(sampled[r], options.spfh_neighbours, &neighbours);
    estimation.computePointSPFHSignature(*pcl_cloud, *pcl_cloud, sampled[r], static_cast<int>(r),
                                         neighbours, f1, f2, f3);
    has_spfh[r] = 1;
  }
  Eigen::VectorXf histogram;
  pcl::Indices rows;
  std::vector<float> row_squared;
  for (size_t r = 0; r < sampled.size(); ++r) {
    if (!has_spfh[r] || !wanted[r]) continue;
    const Eigen::Vector3f q = (*pcl_cloud)[sampled[r]].getVector3fMap();
    sample_tree.Radius(q, options.feature_radius_m, &neighbours, &squared);
    rows.clear();
    row_squared.clear();
    for (size_t k = 0; k < neighbours.size(); ++k) {
      if (!has_spfh[row_of[neighbours[k]]]) continue;
      rows.push_back(row_of[neighbours[k]]);
      row_squared.push_back(squared[k]);
    }
    // PCL's weighting skips the point itself (distance 0); with no other sampled neighbour, the
    // point's own SPFH stands for its neighbourhood.
    bool other = false;
    for (float d : row_squared) other = other || d > 0.0f;
    if (!other) {
      FpfhDescriptor own;
      own << f1.row(static_cast<Eigen::Index>(r)).transpose(),
          f2.row(static_cast<Eigen::Index>(r)).transpose(),
          f3.row(static_cast<Eigen::Index>(r)).transpose();
      if (own.allFinite()) descriptors[kept[sampled[r]]] = own;
      continue;
    }
    estimation.weightPointSPFHSignature(f1, f2, f3, rows, row_squared, histogram);
    if (histogram.size() == FpfhDescriptor::RowsAtCompileTime && histogram.allFinite()) {
      descriptors[kept[sampled[r]]] = histogram;
    }
  }
}

}  // namespace

void FpfhOptions::Validate() const {
  if (spfh_points < 0) {
    throw InputError("", "FpfhOptions.spfh_points",
                     "must not be negative, got " + std::to_string(spfh_points));
  }
  if (spfh_neighbours < 0 || spfh_neighbours == 1) {
    throw InputError("", "FpfhOptions.spfh_neighbours",
                     "must be 0 (all) or at least 2, got " + std::to_string(spfh_neighbours));
  }
  if (!(std::isfinite(feature_radius_m) && feature_radius_m > 0.0)) {
    throw InputError("", "FpfhOptions.feature_radius_m",
                     "must be positive and finite, got " + std::to_string(feature_radius_m));
  }
}

std::vector<FpfhDescriptor> ComputeFpfh(const PointCloud& cloud, const FpfhOptions& options) {
  return ComputeFpfhAt(cloud, options, nullptr);
}

std::vector<FpfhDescriptor> ComputeFpfhAt(const PointCloud& cloud, const FpfhOptions& options,
                                          const std::vector<int>* at) {
  options.Validate();
  if (!cloud.points.empty() && !cloud.HasNormals()) {
    throw InputError("", "PointCloud.normals",
                     "ComputeFpfh needs one normal per point, got " +
                         std::to_string(cloud.normals.size()) + " for " +
                         std::to_string(cloud.size()) + " points");
  }
  std::vector<FpfhDescriptor> descriptors(cloud.size(), FpfhDescriptor::Zero());
  // Non-finite points would poison their neighbours' histograms: leave them out and give them
  // the zero descriptor, which CosineSimilarity scores 0 against everything.
  std::vector<int> kept;
  const internal::PclCloud::Ptr pcl_cloud = internal::ToPclFinite(cloud, &kept);
  if (pcl_cloud->empty()) return descriptors;

  // Single-threaded on purpose (not FPFHEstimationOMP): the pipeline's timing goal is per thread,
  // and callers parallelise over objects.
  pcl::FPFHEstimation<internal::PclPoint, internal::PclPoint, pcl::FPFHSignature33> estimation;
  // PointKdTree behind PCL's search interface: FLANN pays an OpenMP region per radius query.
  estimation.setSearchMethod(std::make_shared<internal::PclKdTreeSearch>());
  estimation.setInputCloud(pcl_cloud);
  estimation.setInputNormals(pcl_cloud);
  estimation.setRadiusSearch(options.feature_radius_m);
  std::vector<int> where;  // cloud index of each point asked for
  if (at != nullptr) {
    auto indices = std::make_shared<pcl::Indices>(RequestedPclIndices(*at, cloud.size(), kept));
    if (indices->empty()) return descriptors;
    if (options.spfh_neighbours > 0 ||
        (options.spfh_points > 0 && cloud.size() > static_cast<size_t>(options.spfh_points))) {
      SampledFpfh(pcl_cloud, kept, *indices, options, &descriptors);
      return descriptors;
    }
    for (int j : *indices) where.push_back(kept[j]);
    // Histograms at `at` only; their neighbourhoods still come from the whole cloud.
    estimation.setSearchSurface(pcl_cloud);
    estimation.setIndices(indices);
  } else {
    where = kept;
  }
  pcl::PointCloud<pcl::FPFHSignature33> features;
  estimation.compute(features);
  MESHGRASP_DEMAND(features.size() == where.size());

  for (size_t j = 0; j < features.size(); ++j) {
    const Eigen::Map<const FpfhDescriptor> histogram(features[j].histogram);
    // PCL fills a point's histogram with NaN when its neighbourhood is too small.
    if (histogram.allFinite()) descriptors[where[j]] = histogram;
  }
  return descriptors;
}

double CosineSimilarity(const FpfhDescriptor& a, const FpfhDescriptor& b) {
  const double norm_a = a.cast<double>().norm();
  const double norm_b = b.cast<double>().norm();
  if (!(norm_a > 0.0 && norm_b > 0.0)) return 0.0;
  return a.cast<double>().dot(b.cast<double>()) / (norm_a * norm_b);
}

}  // namespace meshgrasp
