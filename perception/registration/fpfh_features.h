#pragma once
// Fast Point Feature Histograms (Rusu, Blodow, Beetz 2009, "Fast Point Feature Histograms (FPFH)
// for 3D registration"), computed with PCL; 33 bins per point.

#include <Eigen/Core>
#include <vector>

#include "perception/registration/point_cloud.h"

namespace meshgrasp {

using FpfhDescriptor = Eigen::Matrix<float, 33, 1>;

struct FpfhOptions {
  double feature_radius_m = 0.025;  ///< neighbourhood for the histograms (~5 voxels)
  /// ComputeFpfhAt only, on a cloud of more points than this: the SPFH (the per-point histograms
  /// FPFH sums) are computed at the requested points and evenly strided others, spfh_points in
  /// all, and each descriptor weights its neighbours among them instead of all its neighbours.
  /// The cost is then that of spfh_points points whatever the cloud's size; the descriptors are
  /// sparser estimates of the same histograms. 0 = exact FPFH at the requested points.
  int spfh_points = 1500;
  /// ComputeFpfhAt only: each SPFH pairs its point with at most this many of its neighbours, an
  /// evenly strided share of them (the point itself always counts), instead of all of them. The
  /// histogram is then an unbiased estimate of the full one from fewer pair features, which are
  /// what FPFH's time goes to (two arc-cosines and an arc-tangent each; a 25 mm neighbourhood at
  /// 5 mm voxels holds about 80 points). 0 = every neighbour (exact, as ComputeFpfh).
  int spfh_neighbours = 32;

  void Validate() const;
};

/// One descriptor per point of `cloud` (which must have normals). Points whose neighbourhood is
/// too small get a zero descriptor (never NaN).
std::vector<FpfhDescriptor> ComputeFpfh(const PointCloud& cloud, const FpfhOptions& options);

/// Like ComputeFpfh, but only the points listed in `at` (indices into `cloud`; null = all) get a
/// descriptor; the others are zero. Neighbourhoods still come from the whole cloud. With `at`
/// given, spfh_points and spfh_neighbours apply (estimates of ComputeFpfh's histograms from fewer
/// pair features); with both 0, or `at` null, each histogram is exactly ComputeFpfh's.
std::vector<FpfhDescriptor> ComputeFpfhAt(const PointCloud& cloud, const FpfhOptions& options,
                                          const std::vector<int>* at);

/// Cosine similarity of two descriptors, in [0, 1] for histograms; 0 if either is zero.
double CosineSimilarity(const FpfhDescriptor& a, const FpfhDescriptor& b);

}  // namespace meshgrasp
