#pragma once
// Quality of an alignment of a model to a scene, as Open3D's RegistrationResult defines it but
// from the scene's side: the share of scene points the posed model explains and their RMS
// distance.

#include <Eigen/Geometry>
#include <vector>

#include "perception/frame/camera.h"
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

/// The free-space test of a posed model against a depth image. A model point that faces the
/// camera under X_CM and projects onto a reading more than `free_space_m` behind it is `violated`:
/// the camera sees through where the model claims surface. One within free_space_m of its reading
/// is `supported`. A reading in front of the point is an occluder (another object, or the model
/// itself) and says nothing, as do points off the image or on pixels without a reading.
struct FreeSpaceCounts {
  int supported = 0;
  int violated = 0;
};
/// Over the points `indices` of `model_M` (model frame M; normals, when it has them, decide
/// which points face the camera).
FreeSpaceCounts CountFreeSpace(const RgbdFrame& frame, const PointCloud& model_M,
                               const std::vector<int>& indices, const Eigen::Isometry3d& X_CM,
                               double free_space_m);

}  // namespace meshgrasp
