#pragma once
// Quality of an alignment of a model to a scene, as Open3D's RegistrationResult defines it but
// from the scene's side: the share of scene points the posed model explains and their RMS
// distance.

#include <Eigen/Geometry>

#include "perception/registration/kd_tree.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {

/// `fitness` = inliers / finite scene points, where a scene point is an inlier if the model
/// transformed by X_CM has a point within `inlier_distance_m`; `inlier_rmse_m` = RMS distance of
/// the inliers (0 when there are none). All zero for a non-finite X_CM.
struct AlignmentScore {
  double fitness = 0.0;
  double inlier_rmse_m = 0.0;
  int inliers = 0;
  int scored_points = 0;  ///< finite scene points (the fitness denominator)
};

/// Scores X_CM against a model tree built in the model frame M (scene points are mapped into M by
/// X_CM^-1, so the tree is built once per model, not once per hypothesis).
AlignmentScore ScoreAlignment(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                              const Eigen::Isometry3d& X_CM, double inlier_distance_m);

/// The same from the model cloud itself (builds its tree once for this call).
void ScoreAlignment(const PointCloud& model_M, const PointCloud& scene_C,
                    const Eigen::Isometry3d& X_CM, double inlier_distance_m, double* fitness,
                    double* rmse);

}  // namespace meshgrasp
