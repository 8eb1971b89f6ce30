#pragma once
// Synthetic registration problems made in the test: an object model's cloud and features, and a
// partial view of the model's own surface from a camera at the origin, moved by a known pose,
// with noise. Shared by the registration tests.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "perception/core/random.h"
#include "perception/model/object_library.h"
#include "perception/registration/fpfh_features.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp::testing {

/// The model as the pipeline prepares it (20,000 surface samples, default cloud and FPFH options).
inline ModelFeatures MakeModelFeatures(const ObjectModel& object) {
  ModelFeatures model;
  model.cloud = SampleModelCloud(object.mesh, CloudOptions{}, 20000, 1);
  model.features = ComputeFpfh(model.cloud, FpfhOptions{});
  return model;
}

/// The surface samples facing a camera at the origin under X_CM, with `noise_m` (standard
/// deviation per axis) of noise; then the same down-sampling and normals as a real segment gets.
inline PointCloud PartialView(const ObjectModel& object, const Eigen::Isometry3d& X_CM,
                              std::uint64_t seed, double noise_m = 0.001) {
  Random random(seed);
  PointCloud view;
  for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 30000, seed)) {
    const Eigen::Vector3d p = X_CM * s.p_O;
    const Eigen::Vector3d n = X_CM.linear() * s.n_O;
    if (n.dot(-p) <= 0.0) continue;
    view.points.push_back(
        p + noise_m * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()));
  }
  const CloudOptions options;
  return EstimateNormals(VoxelDownsample(view, options.voxel_size_m), options);
}

/// A partial view with exact FPFH at every point (what a caller without thinning hands over).
inline SceneFeatures ViewWithFeatures(const PointCloud& view) {
  return SceneAtEveryPoint(view, ComputeFpfh(view, FpfhOptions{}));
}

/// A random pose 0.5-0.8 m in front of the camera: rotation by up to pi about a random axis.
/// 3,000 uniform points in a 20 cm box 0.5-0.7 m in front of the camera (seeded), down-sampled,
/// with normals: a cloud no model explains.
inline PointCloud NoiseCloud(std::uint64_t seed) {
  Random random(seed);
  PointCloud noise;
  for (int i = 0; i < 3000; ++i) {
    noise.points.emplace_back(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                              random.Uniform(0.5, 0.7));
  }
  const CloudOptions cloud_options;
  return EstimateNormals(VoxelDownsample(noise, cloud_options.voxel_size_m), cloud_options);
}

/// The pose turned by angle_rad about `axis` (any length) and moved by `translation`.
inline Eigen::Isometry3d MakePose(double angle_rad, const Eigen::Vector3d& axis,
                                  const Eigen::Vector3d& translation) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  X.translation() = translation;
  return X;
}

inline Eigen::Isometry3d RandomPose(std::uint64_t seed) {
  Random random(seed);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis(random.Normal(), random.Normal(), random.Normal());
  X.linear() = Eigen::AngleAxisd(random.Uniform(0.0, M_PI), axis.normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                                    random.Uniform(0.5, 0.8));
  return X;
}

/// 1,000 surface samples of the object, for pose errors (ComputePoseError).
inline std::vector<Eigen::Vector3d> ErrorPoints(const ObjectModel& object) {
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 1000, 5)) {
    points.push_back(s.p_O);
  }
  return points;
}

inline double RotationErrorRad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

inline double TranslationErrorM(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace meshgrasp::testing
