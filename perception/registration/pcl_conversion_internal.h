#pragma once
// Internal to perception/registration: conversions between the project's clouds and transforms
// and PCL's. PCL types are allowed here because only the .cpp files of perception/registration
// include this header (STYLE habit 7: PCL never crosses the module edge).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "perception/registration/fpfh_features.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {
namespace internal {

using PclPoint = pcl::PointNormal;
using PclCloud = pcl::PointCloud<pcl::PointNormal>;
using PclFeatureCloud = pcl::PointCloud<pcl::FPFHSignature33>;

/// One-to-one copy into a PCL cloud: PCL index i is `cloud` index i, so feature vectors stay
/// aligned. Normals are zero where the cloud has none; curvature is 0. `is_dense` is false when
/// any point is non-finite (PCL's searches then skip those points). Never *query* a PCL
/// KdTreeFLANN with a non-finite point: Debian's PCL 1.13 keeps its asserts and aborts
/// (kdtree_flann.hpp:241): a NaN transform from point-to-plane ICP does that.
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

}  // namespace internal
}  // namespace meshgrasp
