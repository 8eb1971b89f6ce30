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

  void Validate() const;
};

/// One descriptor per point of `cloud` (which must have normals). Points whose neighbourhood is
/// too small get a zero descriptor (never NaN).
std::vector<FpfhDescriptor> ComputeFpfh(const PointCloud& cloud, const FpfhOptions& options);

/// Cosine similarity of two descriptors, in [0, 1] for histograms; 0 if either is zero.
double CosineSimilarity(const FpfhDescriptor& a, const FpfhDescriptor& b);

}  // namespace meshgrasp
