#pragma once
// The support-plane extension of depth segmentation (used by depth_segmentation.cpp only): the
// RANSAC fit of the dominant plane of a depth image, the table an object stands on.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {
namespace internal {

/// NaN, infinite and negative readings are no readings: the paper's black points (depth 0).
inline float CleanDepth(float z) { return IsValidDepth(z) ? z : 0.0f; }

/// RANSAC (Fischler and Bolles 1981) for the plane n.p + d = 0 in C that holds the most of the
/// subsampled back-projected pixels (within options.plane_distance_m), with the usual adaptive
/// stop: k = log(1 - confidence) / log(1 - w^3) for the best inlier ratio w so far, then least
/// squares on the inliers; |n| = 1, oriented towards the camera (d >= 0). Deterministic for
/// options.seed: all draws come from meshgrasp::Random. `scratch` holds the subsample, reused
/// between calls. Returns false when no plane could be fitted.
bool FitSupportPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                     std::vector<Eigen::Vector3f>* scratch, Eigen::Vector4d* plane);

/// The same RANSAC over the pixels with skip[i] == 0 (width * height), drawing only on planes
/// whose normal is within options.support_max_tilt_rad of `normal` (either way): a further
/// support surface parallel to the dominant one, a seat or a desk above the floor. Draws from
/// Random(seed). Returns false when no such plane could be fitted.
bool FitParallelPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                      const std::vector<std::uint8_t>& skip, const Eigen::Vector3d& normal,
                      std::uint64_t seed, std::vector<Eigen::Vector3f>* scratch,
                      Eigen::Vector4d* plane);

}  // namespace internal
}  // namespace meshgrasp
