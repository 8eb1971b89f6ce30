#include "perception/fpfh_features.h"

#include <pcl/features/fpfh.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "perception/error.h"
#include "perception/registration_internal.h"

namespace meshgrasp {
namespace internal {

PclFeatureCloud::Ptr ToPclFeatures(const std::vector<FpfhDescriptor>& features) {
  PclFeatureCloud::Ptr out(new PclFeatureCloud);
  out->resize(features.size());
  for (size_t i = 0; i < features.size(); ++i) {
    std::copy(features[i].data(), features[i].data() + FpfhDescriptor::RowsAtCompileTime,
              (*out)[i].histogram);
  }
  return out;
}

}  // namespace internal

void FpfhOptions::Validate() const {
  if (!(std::isfinite(feature_radius_m) && feature_radius_m > 0.0)) {
    throw InputError("", "FpfhOptions.feature_radius_m",
                     "must be positive and finite, got " + std::to_string(feature_radius_m));
  }
}

std::vector<FpfhDescriptor> ComputeFpfh(const PointCloud& cloud, const FpfhOptions& options) {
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
  pcl::PointCloud<pcl::FPFHSignature33> features;
  estimation.compute(features);
  MESHGRASP_DEMAND(features.size() == kept.size());

  for (size_t j = 0; j < features.size(); ++j) {
    const Eigen::Map<const FpfhDescriptor> histogram(features[j].histogram);
    // PCL fills a point's histogram with NaN when its neighbourhood is too small.
    if (histogram.allFinite()) descriptors[kept[j]] = histogram;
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
