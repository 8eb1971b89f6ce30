#pragma once
// A pose polished against the mesh's own surface. Registration fits a voxel-averaged model
// cloud, whose points sit between the two faces of any wall thinner than a voxel (a cup's 4 mm
// wall and rim): the seen face lies outside them, and the fit rides off the true pose by a few
// millimetres and degrees. The polish fits the scene to dense samples of the mesh surface
// instead, point-to-plane, where each scene point pairs only with a surface point whose outward
// normal agrees with the scene's normal (the face the camera sees, never the wall's other face).
// It moves a pose by millimetres and degrees; it never turns one. The proposed method's fast
// form polishes every pose that competes (FastRansacOptions::polish).
//
// Written here rather than with PCL's IterativeClosestPointWithNormals: the pairs are chosen per
// step by the normal test against the current pose, from the project's k-d tree, and the step is
// one 6 x 6 solve.

#include <Eigen/Geometry>

#include "perception/model/triangle_mesh.h"
#include "perception/registration/alignment_score.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {

struct SurfacePolishOptions {
  /// Area-uniform surface samples of the mesh (seeded), >= 0; 0 turns the polish off.
  int surface_samples = 20000;
  /// A scene point pairs with its nearest surface point within the reach whose normal is within
  /// max_normal_angle_rad (in (0, pi)) of the scene point's. The reach (m) starts at
  /// max_correspondence_distance_m and shrinks by a fifth per step to
  /// min_correspondence_distance_m (in (0, max]); a pair weighs Tukey's biweight of its distance
  /// within the reach.
  double max_correspondence_distance_m = 0.008;
  double min_correspondence_distance_m = 0.003;
  double max_normal_angle_rad = 1.0;
  int max_iterations = 20;  ///< Gauss-Newton steps, >= 1
  /// A polish that would move the pose by more than this in rotation (rad, > 0) or translation
  /// (m, > 0) is refused (the pose stays as registration left it): the polish corrects a fit, it
  /// does not find one.
  double max_rotation_rad = 0.15;
  double max_translation_m = 0.015;
  /// Fewest pairs (>= 6) a step needs; with fewer the polish stops.
  int min_pairs = 30;

  /// Throws InputError naming "SurfacePolishOptions", the field and its value.
  void Validate() const;
};

/// The mesh's surface as the polish reads it: dense samples in the model frame M, each with the
/// outward normal of its triangle, and a k-d tree over them.
struct ModelSurface {
  PointCloud points_M;
  CloudKdTree tree{PointCloud{}};
};
/// `options.surface_samples` samples drawn from `seed`. Throws InputError for invalid options.
ModelSurface SampleModelSurface(const TriangleMesh& mesh, const SurfacePolishOptions& options,
                                std::uint64_t seed);

struct PolishResult {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();  ///< the polished pose (or the given)
  bool applied = false;  ///< false: refused or too few pairs; X_CM is the given pose
  int iterations = 0;
  int pairs = 0;  ///< scene points paired in the last step
};

/// Polishes X_CM so that `scene_C` (camera frame, with normals oriented to the camera) lies on
/// `surface`. Deterministic (no draws). Throws InputError for invalid options or a scene without
/// normals.
PolishResult PolishOnSurface(const ModelSurface& surface, const PointCloud& scene_C,
                             const Eigen::Isometry3d& X_CM, const SurfacePolishOptions& options);

/// PolishOnSurface, with the polished pose kept only where the scene's fitness on the surface
/// (within inlier_distance_m) is no lower than at X_CM: on a small, noisy segment the polish can
/// slide along what the scene leaves free. `score` is the kept pose's, on the surface.
struct KeptPolish {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  AlignmentScore score;
  bool polished = false;  ///< the polished pose was kept
};
KeptPolish PolishIfNoWorse(const ModelSurface& surface, const PointCloud& scene_C,
                           const Eigen::Isometry3d& X_CM, const SurfacePolishOptions& options,
                           double inlier_distance_m);

}  // namespace meshgrasp
