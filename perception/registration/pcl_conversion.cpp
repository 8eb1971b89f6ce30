#include <algorithm>
#include <cstdint>

#include "perception/registration/pcl_conversion_internal.h"

namespace meshgrasp {
namespace internal {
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

PclFeatureCloud::Ptr ToPclFeatures(const std::vector<FpfhDescriptor>& features) {
  PclFeatureCloud::Ptr out(new PclFeatureCloud);
  out->resize(features.size());
  for (size_t i = 0; i < features.size(); ++i) {
    std::copy(features[i].data(), features[i].data() + FpfhDescriptor::RowsAtCompileTime,
              (*out)[i].histogram);
  }
  return out;
}

Eigen::Matrix4f ToMatrix4f(const Eigen::Isometry3d& X) { return X.matrix().cast<float>(); }

Eigen::Isometry3d ToIsometry(const Eigen::Matrix4f& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Matrix4d T_d = T.cast<double>();
  if (!T_d.allFinite()) {
    X.matrix() = T_d;  // keep the NaN visible to IsFinite rather than hiding it
    return X;
  }
  X.linear() = Eigen::Quaterniond(Eigen::Matrix3d(T_d.topLeftCorner<3, 3>()))
                   .normalized()
                   .toRotationMatrix();
  X.translation() = T_d.topRightCorner<3, 1>();
  return X;
}

}  // namespace internal
}  // namespace meshgrasp
