#pragma once
// Fast Point Feature Histograms (Rusu, Blodow, Beetz 2009, "Fast Point Feature Histograms (FPFH)
// for 3D registration"), computed with PCL; 33 bins per point.

#include <Eigen/Core>
#include <vector>

#include "perception/point_cloud.h"

namespace meshgrasp {

using FpfhDescriptor = Eigen::Matrix<float, 33, 1>;

struct FpfhOptions {
  double feature_radius_m = 0.025;  ///< neighbourhood for the histograms (~5 voxels)
  /// ComputeFpfhAt only: compute the SPFH (the per-point histograms FPFH sums) of the requested
  /// points alone, and weight each descriptor over its requested neighbours instead of all its
  /// neighbours. On a segment of N points with a requested subset of k, the cost is ~k/N of the
  /// exact FPFH's; the descriptors are sparser estimates of the same histograms.
  bool spfh_at_points_only = true;

  void Validate() const;
};

/// One descriptor per point of `cloud` (which must have normals). Points whose neighbourhood is
/// too small get a zero descriptor (never NaN).
std::vector<FpfhDescriptor> ComputeFpfh(const PointCloud& cloud, const FpfhOptions& options);

/// Like ComputeFpfh, but only the points listed in `at` (indices into `cloud`; null = all) get a
/// descriptor; the others are zero. Each histogram is the same as ComputeFpfh's: neighbourhoods
/// still come from the whole cloud.
std::vector<FpfhDescriptor> ComputeFpfhAt(const PointCloud& cloud, const FpfhOptions& options,
                                          const std::vector<int>* at);

/// Cosine similarity of two descriptors, in [0, 1] for histograms; 0 if either is zero.
double CosineSimilarity(const FpfhDescriptor& a, const FpfhDescriptor& b);

}  // namespace meshgrasp
