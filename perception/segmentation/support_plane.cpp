#include "perception/segmentation/support_plane.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "perception/core/random.h"

namespace meshgrasp {
namespace internal {
namespace {

// The RANSAC fit sees every kPlaneFitStride-th pixel in u and v (1/16 of the image): the table
// covers thousands of those, and every pixel is still classified against the refined plane.
constexpr int kPlaneFitStride = 4;
// Least-squares refinements of the RANSAC plane (refit on the inliers, re-select the inliers).
constexpr int kPlaneRefinements = 2;

// Plane n.p + d = 0 through three points; false for (nearly) collinear ones.
bool PlaneThrough(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                  Eigen::Vector4d* plane) {
  const Eigen::Vector3d a_d = a.cast<double>();
  const Eigen::Vector3d ab = b.cast<double>() - a_d;
  const Eigen::Vector3d ac = c.cast<double>() - a_d;
  const Eigen::Vector3d normal = ab.cross(ac);
  const double norm = normal.norm();
  if (!(norm > 1e-9 * (ab.squaredNorm() + ac.squaredNorm()))) return false;
  const Eigen::Vector3d n = normal / norm;
  *plane << n, -n.dot(a_d);
  return true;
}

int CountInliers(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector4d& plane,
                 double threshold) {
  const float nx = static_cast<float>(plane[0]), ny = static_cast<float>(plane[1]);
  const float nz = static_cast<float>(plane[2]), d = static_cast<float>(plane[3]);
  const float t = static_cast<float>(threshold);
  int inliers = 0;
  for (const Eigen::Vector3f& p : points) {
    inliers += std::abs(nx * p.x() + ny * p.y() + nz * p.z() + d) < t;
  }
  return inliers;
}

// Total least squares (the smallest principal axis) of the points within `threshold` of
// `plane`; false (plane unchanged) with fewer than three of them. Accumulates about the first
// inlier so that the covariance does not lose digits to the camera-to-table offset.
bool RefinePlane(const std::vector<Eigen::Vector3f>& points, double threshold,
                 Eigen::Vector4d* plane) {
  const Eigen::Vector3d n0 = plane->head<3>();
  const double d0 = (*plane)[3];
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int count = 0;
  for (const Eigen::Vector3f& p_f : points) {
    const Eigen::Vector3d p = p_f.cast<double>();
    if (!(std::abs(n0.dot(p) + d0) < threshold)) continue;
    if (count == 0) origin = p;
    const Eigen::Vector3d q = p - origin;
    sum += q;
    outer.noalias() += q * q.transpose();
    ++count;
  }
  if (count < 3) return false;
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d covariance = outer / count - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::Vector3d n = solver.eigenvectors().col(0);  // eigenvalues ascend
  *plane << n, -n.dot(origin + mean);
  return true;
}

// RANSAC with the adaptive stop over `points`, then the least-squares refinements; with `axis`,
// candidates whose normal is more than acos(min_cos) from it (either way) are not drawn on.
bool FitPlaneRansac(const std::vector<Eigen::Vector3f>& points, const SegmentationOptions& options,
                    std::uint64_t seed, const Eigen::Vector3d* axis, double min_cos,
                    Eigen::Vector4d* plane) {
  const int count = static_cast<int>(points.size());
  if (count < 3) return false;
  const double threshold = options.plane_distance_m;
  Random random(seed);
  Eigen::Vector4d best = Eigen::Vector4d::Zero();
  int best_inliers = 0;
  long needed = options.plane_iterations;
  for (long iteration = 0; iteration < needed; ++iteration) {
    const int i0 = random.Index(count);
    const int i1 = random.Index(count);
    const int i2 = random.Index(count);
    Eigen::Vector4d candidate;
    if (i0 == i1 || i1 == i2 || i0 == i2) continue;
    if (!PlaneThrough(points[i0], points[i1], points[i2], &candidate)) continue;
    if (axis != nullptr && std::abs(candidate.head<3>().dot(*axis)) < min_cos) continue;
    const int inliers = CountInliers(points, candidate, threshold);
    if (inliers <= best_inliers) continue;
    best = candidate;
    best_inliers = inliers;
    const double ratio = static_cast<double>(inliers) / count;
    const double miss = 1.0 - ratio * ratio * ratio;
    if (miss <= 0.0) break;
    const double k = std::ceil(std::log(1.0 - options.plane_confidence) / std::log(miss));
    needed = std::clamp<long>(static_cast<long>(std::min(k, 1e9)), iteration + 1,
                              options.plane_iterations);
  }
  if (best_inliers < 3) return false;
  for (int round = 0; round < kPlaneRefinements; ++round) {
    Eigen::Vector4d refined = best;
    if (!RefinePlane(points, threshold, &refined)) break;
    // The refit may not tilt a constrained plane out of its cone (a step or a slope beside it).
    if (axis != nullptr && std::abs(refined.head<3>().dot(*axis)) < min_cos) break;
    best = refined;
  }
  // Orient n towards the camera (the origin of C), so that the signed distance is positive on
  // the side objects stand on and negative below the table.
  if (best[3] < 0.0) best = -best;
  *plane = best;
  return true;
}

// Every stride-th pixel in u and v with a reading and, when `skip` is given, skip[i] == 0.
void SubsamplePoints(const RgbdFrame& frame, int stride, const std::vector<std::uint8_t>* skip,
                     std::vector<Eigen::Vector3f>* points) {
  const CameraIntrinsics& intrinsics = frame.intrinsics;
  const int width = intrinsics.width_px;
  const int height = intrinsics.height_px;
  points->clear();
  points->reserve(static_cast<size_t>((width + stride - 1) / stride) *
                  ((height + stride - 1) / stride));
  for (int v = 0; v < height; v += stride) {
    for (int u = 0; u < width; u += stride) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (skip != nullptr && (*skip)[i] != 0) continue;
      const float z = CleanDepth(frame.depth_m[i]);
      if (IsValidDepth(z)) points->push_back(intrinsics.BackProject(u, v, z).cast<float>());
    }
  }
}

}  // namespace

bool FitSupportPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                     std::vector<Eigen::Vector3f>* scratch, Eigen::Vector4d* plane) {
  SubsamplePoints(frame, kPlaneFitStride, nullptr, scratch);
  return FitPlaneRansac(*scratch, options, options.seed, nullptr, 0.0, plane);
}

bool FitParallelPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                      const std::vector<std::uint8_t>& skip, const Eigen::Vector3d& normal,
                      std::uint64_t seed, std::vector<Eigen::Vector3f>* scratch,
                      Eigen::Vector4d* plane) {
  SubsamplePoints(frame, kPlaneFitStride, &skip, scratch);
  return FitPlaneRansac(*scratch, options, seed, &normal, std::cos(options.support_max_tilt_rad),
                        plane);
}

}  // namespace internal
}  // namespace meshgrasp
