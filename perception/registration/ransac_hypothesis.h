#pragma once
// A RANSAC hypothesis and the last step every RANSAC registration here shares: refine it by ICP
// and judge the refined fit.

#include <Eigen/Geometry>

#include "perception/registration/icp_refinement.h"
#include "perception/registration/kd_tree.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// A pose with its count of also-inliers (Algorithm 2's alsoinliers; -1 = no hypothesis).
struct Hypothesis {
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  int also_inliers = -1;
};

/// Algorithm 2's last line, Classic-ICP(R * Model, PointCloud): refines `hypothesis` by ICP
/// (classic point-to-point, or point-to-plane when `point_to_plane`; `icp`'s own variant is not
/// read) and judges the result. R <- R_icp R, t <- R_icp t + t_icp is the composition ICP returns.
/// A hypothesis with fewer than 3 also-inliers is no transform (the project's bar for the
/// paper's identity case) and a refined fitness under `min_fitness` does not explain the segment
/// (the project's gate): both kNeedsNewViewpoint,
/// the refined estimate kept for inspection. Fills what RefineIcpWithTree fills; the RANSAC
/// fields are the caller's.
RegistrationResult RefineHypothesis(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                                    const Hypothesis& hypothesis, const IcpOptions& icp,
                                    double min_fitness, bool point_to_plane = false);

}  // namespace meshgrasp
