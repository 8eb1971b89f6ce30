#include "perception/registration/surface_polish.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

[[noreturn]] void Fail(const char* field, const std::string& message) {
  throw InputError("", std::string("SurfacePolishOptions.") + field, message);
}

PointCloud SurfacePoints(const TriangleMesh& mesh, int count, std::uint64_t seed) {
  PointCloud out;
  for (const SurfaceSample& s : SampleSurfaceUniform(mesh, count, seed)) {
    if (!(s.p_O.allFinite() && s.n_O.allFinite() && s.n_O.squaredNorm() > 0.0)) continue;
    out.points.push_back(s.p_O);
    out.normals.push_back(s.n_O.normalized());
  }
  return out;
}

Eigen::Isometry3d SmallMotion(const Eigen::Matrix<double, 6, 1>& step) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d omega = step.head<3>();
  if (omega.norm() > 0.0) {
    motion.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  }
  motion.translation() = step.tail<3>();
  return motion;
}

}  // namespace

void SurfacePolishOptions::Validate() const {
  if (surface_samples < 0) {
    Fail("surface_samples", "must not be negative, got " + std::to_string(surface_samples));
  }
  if (!(std::isfinite(max_correspondence_distance_m) && max_correspondence_distance_m > 0.0)) {
    Fail("max_correspondence_distance_m", "must be positive");
  }
  if (!(std::isfinite(min_correspondence_distance_m) && min_correspondence_distance_m > 0.0 &&
        min_correspondence_distance_m <= max_correspondence_distance_m)) {
    Fail("min_correspondence_distance_m",
         "must be positive and at most max_correspondence_distance_m");
  }
  if (!(max_normal_angle_rad > 0.0 && max_normal_angle_rad < M_PI)) {
    Fail("max_normal_angle_rad", "must be in (0, pi)");
  }
  if (max_iterations < 1) {
    Fail("max_iterations", "must be at least 1, got " + std::to_string(max_iterations));
  }
  if (!(std::isfinite(max_rotation_rad) && max_rotation_rad > 0.0)) {
    Fail("max_rotation_rad", "must be positive");
  }
  if (!(std::isfinite(max_translation_m) && max_translation_m > 0.0)) {
    Fail("max_translation_m", "must be positive");
  }
  if (min_pairs < 6) Fail("min_pairs", "must be at least 6, got " + std::to_string(min_pairs));
}

ModelSurface SampleModelSurface(const TriangleMesh& mesh, const SurfacePolishOptions& options,
                                std::uint64_t seed) {
  options.Validate();
  PointCloud points = SurfacePoints(mesh, options.surface_samples, seed);
  CloudKdTree tree(points);
  return {std::move(points), std::move(tree)};
}

PolishResult PolishOnSurface(const ModelSurface& surface, const PointCloud& scene_C,
                             const Eigen::Isometry3d& X_CM, const SurfacePolishOptions& options) {
  options.Validate();
  if (!scene_C.HasNormals()) {
    throw InputError("", "PolishOnSurface.scene_C", "needs normals (one per point)");
  }
  PolishResult result;
  result.X_CM = X_CM;
  if (surface.tree.size() == 0 || options.surface_samples == 0) return result;
  const double min_cos = std::cos(options.max_normal_angle_rad);
  // Work in the model frame: X_MC maps the scene onto the surface, and each step's small motion
  // (rotation vector, translation) is the least-squares solution of the linearised
  // point-to-plane residuals (p + w x p + v - q) . n_q.
  Eigen::Isometry3d X_MC = X_CM.inverse();
  std::vector<int> near;
  for (int step = 0; step < options.max_iterations; ++step) {
    // The reach shrinks step by step to min_correspondence_distance_m, and each pair is weighted
    // by Tukey's biweight of its distance within the reach: points of a neighbouring object that
    // lie near the surface pull less, and stop pulling once the reach has closed in.
    const double reach = std::max(options.min_correspondence_distance_m,
                                  options.max_correspondence_distance_m * std::pow(0.8, step));
    const double reach_squared = reach * reach;
    Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
    int pairs = 0;
    for (size_t i = 0; i < scene_C.size(); ++i) {
      if (!IsFinitePoint(scene_C, i)) continue;
      const Eigen::Vector3d p = X_MC * scene_C.points[i];
      const Eigen::Vector3d n_p = X_MC.linear() * scene_C.normals[i];
      int index = 0;
      double squared = 0.0;
      if (!surface.tree.Nearest(p, &index, &squared) || squared > reach_squared) continue;
      const Eigen::Vector3d& n = surface.points_M.normals[index];
      if (n.dot(n_p) < min_cos) {
        // The nearest surface point is the wall's other face: the face the camera sees is the
        // nearest one whose normal agrees, if it is within reach.
        surface.tree.RadiusSearch(p, reach, &near);
        int best = -1;
        double best_squared = reach_squared;
        for (int j : near) {
          const double d2 = (surface.points_M.points[j] - p).squaredNorm();
          if (d2 <= best_squared && surface.points_M.normals[j].dot(n_p) >= min_cos) {
            best = j;
            best_squared = d2;
          }
        }
        if (best < 0) continue;
        index = best;
      }
      const Eigen::Vector3d& q = surface.points_M.points[index];
      const Eigen::Vector3d& n_q = surface.points_M.normals[index];
      Eigen::Matrix<double, 6, 1> a;
      a.head<3>() = p.cross(n_q);
      a.tail<3>() = n_q;
      const double b = -(p - q).dot(n_q);
      const double u = 1.0 - (p - q).squaredNorm() / reach_squared;
      const double weight = u * u;
      AtA += weight * a * a.transpose();
      Atb += weight * a * b;
      ++pairs;
    }
    result.pairs = pairs;
    if (pairs < options.min_pairs) return {X_CM, false, step, pairs};
    // A small damping keeps the step defined where the scene leaves a motion unconstrained (a
    // cylinder's turn about its axis): that motion then stays where registration put it.
    AtA += 1e-6 * static_cast<double>(pairs) * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, 6, 1> motion = AtA.ldlt().solve(Atb);
    if (!motion.allFinite()) return {X_CM, false, step, pairs};
    X_MC = SmallMotion(motion) * X_MC;
    result.iterations = step + 1;
    if (motion.head<3>().norm() < 1e-5 && motion.tail<3>().norm() < 1e-5) break;
  }
  const Eigen::Isometry3d polished = X_MC.inverse();
  const Eigen::Isometry3d moved = polished * X_CM.inverse();
  if (Eigen::AngleAxisd(moved.linear()).angle() > options.max_rotation_rad ||
      (polished.translation() - X_CM.translation()).norm() > options.max_translation_m) {
    return {X_CM, false, result.iterations, result.pairs};
  }
  result.X_CM = polished;
  result.applied = true;
  return result;
}

KeptPolish PolishIfNoWorse(const ModelSurface& surface, const PointCloud& scene_C,
                           const Eigen::Isometry3d& X_CM, const SurfacePolishOptions& options,
                           double inlier_distance_m) {
  KeptPolish kept;
  kept.X_CM = X_CM;
  kept.score = ScoreAlignment(surface.tree, scene_C, X_CM, inlier_distance_m);
  const PolishResult polished = PolishOnSurface(surface, scene_C, X_CM, options);
  if (!polished.applied) return kept;
  const AlignmentScore after =
      ScoreAlignment(surface.tree, scene_C, polished.X_CM, inlier_distance_m);
  if (after.fitness >= kept.score.fitness) {
    kept.X_CM = polished.X_CM;
    kept.score = after;
    kept.polished = true;
  }
  return kept;
}

}  // namespace meshgrasp
