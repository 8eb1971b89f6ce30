#pragma once
// The least-squares rigid transform between paired points, which RANSAC fits to each sample.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace meshgrasp {

/// Least-squares rigid transform (Umeyama 1991 without scale) taking `from` onto `to`. Throws
/// InputError for fewer than 3 pairs, unequal lengths or a non-finite point.
Eigen::Isometry3d EstimateRigidTransform(const std::vector<Eigen::Vector3d>& from,
                                         const std::vector<Eigen::Vector3d>& to);

/// Every coefficient of the transform's matrix finite.
bool IsFinite(const Eigen::Isometry3d& X);

}  // namespace meshgrasp
