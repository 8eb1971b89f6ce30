#pragma once
// ICP from an initial pose, with PCL's three estimators (the baselines of Table 1: classic
// point-to-point, point-to-plane "with normals", and Levenberg-Marquardt "non-linear"), and the
// baselines' initial guess. Correspondences go from each scene point to its nearest model point
// (the scene is the partial one).

#include <Eigen/Geometry>

#include "perception/registration/kd_tree.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

struct IcpOptions {
  enum class Variant { kClassic, kWithNormals, kNonLinear };  ///< Table 1's three baselines
  Variant variant = Variant::kClassic;
  double max_correspondence_distance_m = 0.02;
  int max_iterations = 50;
  double transformation_epsilon = 1e-8;
  double euclidean_fitness_epsilon = 1e-10;
  double inlier_distance_m = 0.005;  ///< for fitness and RMSE of the result

  /// Throws InputError naming the field.
  void Validate() const;
};

/// ICP alone from `X_CM_initial` (PCL's IterativeClosestPoint, ...WithNormals, ...NonLinear).
/// Fills status, X_CM, fitness, inlier_rmse_m, icp_iterations and icp_ms; leaves the RANSAC
/// fields and score at their defaults. Statuses: kTooFewPoints (< kMinRegistrationPoints finite
/// points on either side), kNeedsNewViewpoint (too few correspondences within
/// max_correspondence_distance_m; X_CM left at X_CM_initial), kDiverged (a non-finite estimate;
/// X_CM left at X_CM_initial), else kOk. Throws InputError only for invalid options, a non-finite
/// X_CM_initial or, for kWithNormals, a model without normals.
RegistrationResult RefineIcp(const PointCloud& model, const PointCloud& scene,
                             const Eigen::Isometry3d& X_CM_initial, const IcpOptions& options);

/// RefineIcp from a prepared model tree (built once per model in the model frame M, so many
/// starts share it); the tree needs normals for IcpOptions::Variant::kWithNormals.
RegistrationResult RefineIcpWithTree(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                                     const Eigen::Isometry3d& X_CM_initial,
                                     const IcpOptions& options);

/// The baselines' initial guess: rotation R_CM (identity by default: the classic start), model
/// centroid on the segment centroid (finite points only).
Eigen::Isometry3d CentroidInitialGuess(const PointCloud& model, const PointCloud& scene,
                                       const Eigen::Matrix3d& R_CM = Eigen::Matrix3d::Identity());

}  // namespace meshgrasp
