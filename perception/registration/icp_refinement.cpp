// The three ICP baselines of Table 1 with PCL's own implementations, each increment checked. The
// PCL headers come first so that the warning pragma below covers the Eigen templates they pull in.

// GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads when it inlines the float
// Umeyama of PCL's TransformationEstimationSVD (the warning's location is a system header, but
// middle-end warnings ignore -isystem); silence it for the third-party headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#include <pcl/correspondence.h>
#include <pcl/registration/default_convergence_criteria.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>
#include <pcl/registration/transformation_estimation.h>
#include <pcl/registration/transformation_estimation_lm.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <pcl/registration/transformation_estimation_svd.h>
#pragma GCC diagnostic pop

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/registration/alignment_score.h"
#include "perception/registration/icp_refinement.h"
#include "perception/registration/kd_tree_pcl_internal.h"
#include "perception/registration/pcl_conversion_internal.h"
#include "perception/registration/rigid_transform.h"

namespace meshgrasp {
namespace {

using internal::PclCloud;
using internal::PclPoint;
using Estimation = pcl::registration::TransformationEstimation<PclPoint, PclPoint, float>;

// Wraps one of PCL's estimators and checks every increment it returns. PCL 1.13's
// PointToPlaneLLS solves its 6x6 normal equations with ATA.inverse() and no rank check, and skips
// correspondences whose target normal is NaN; when most normals are NaN, or the correspondences
// are degenerate (all on one point, as in the test), the increment is NaN. ICP then applies it,
// every source point becomes NaN, and the next correspondence search asserts in Debian's
// libpcl_kdtree ("Invalid (NaN, Inf) point coordinates given to nearestKSearch!",
// kdtree_flann.hpp:241) and aborts the process (mostly or all NaN scene normals on a side view
// of a can did it; a cylinder with finite normals never gave a NaN: float noise keeps A^T A
// invertible). Here a non-finite increment is recorded and replaced by
// the identity: ICP then sees an unchanged transform, reports convergence and stops, and RefineIcp
// turns the record into kDiverged. (Our model tree is a PointKdTree, which answers a NaN query
// with "no neighbour" rather than asserting, so this is the second of two guards; the first is
// that only finite points and normals reach PCL.)
// It also counts iterations: PCL's ICP calls the estimator exactly once per iteration and does
// not expose its own count.
class CheckedEstimation : public Estimation {
 public:
  explicit CheckedEstimation(Estimation::Ptr inner) : inner_(std::move(inner)) {}

  void estimateRigidTransformation(const pcl::PointCloud<PclPoint>& source,
                                   const pcl::PointCloud<PclPoint>& target,
                                   Matrix4& increment) const override {
    inner_->estimateRigidTransformation(source, target, increment);
    Check(&increment);
  }
  void estimateRigidTransformation(const pcl::PointCloud<PclPoint>& source,
                                   const pcl::Indices& source_indices,
                                   const pcl::PointCloud<PclPoint>& target,
                                   Matrix4& increment) const override {
    inner_->estimateRigidTransformation(source, source_indices, target, increment);
    Check(&increment);
  }
  void estimateRigidTransformation(const pcl::PointCloud<PclPoint>& source,
                                   const pcl::Indices& source_indices,
                                   const pcl::PointCloud<PclPoint>& target,
                                   const pcl::Indices& target_indices,
                                   Matrix4& increment) const override {
    inner_->estimateRigidTransformation(source, source_indices, target, target_indices, increment);
    Check(&increment);
  }
  void estimateRigidTransformation(const pcl::PointCloud<PclPoint>& source,
                                   const pcl::PointCloud<PclPoint>& target,
                                   const pcl::Correspondences& correspondences,
                                   Matrix4& increment) const override {
    inner_->estimateRigidTransformation(source, target, correspondences, increment);
    Check(&increment);
  }

  bool diverged() const { return diverged_; }
  int calls() const { return calls_; }

 private:
  void Check(Matrix4* increment) const {
    ++calls_;
    if (!increment->allFinite()) {
      diverged_ = true;
      increment->setIdentity();
    }
  }

  Estimation::Ptr inner_;
  // The estimator interface is const; these record what happened during one align() call.
  mutable bool diverged_ = false;
  mutable int calls_ = 0;
};

struct PclIcpOutcome {
  Eigen::Matrix4f X_MC = Eigen::Matrix4f::Identity();
  bool diverged = false;
  bool no_correspondences = false;
  int iterations = 0;
};

// Runs one PCL ICP object with the scene as source and the model as target: each scene point
// looks for its nearest model point. That direction suits a partial view (every scene point has
// a true partner on the model; the model's far side has none in the scene), and lets the model's
// k-d tree be built once and reused. PCL then estimates X_MC, the scene in the model frame.
template <typename Icp>
PclIcpOutcome RunPclIcp(Icp* icp, Estimation::Ptr inner, const CloudKdTree& model_tree_M,
                        const PclCloud::Ptr& scene_C, const Eigen::Isometry3d& X_CM_initial,
                        const IcpOptions& options) {
  auto checked = std::make_shared<CheckedEstimation>(std::move(inner));
  icp->setTransformationEstimation(checked);
  icp->setInputSource(scene_C);
  icp->setInputTarget(model_tree_M.pcl().cloud);
  icp->setSearchMethodTarget(model_tree_M.pcl().search, /*force_no_recompute=*/true);
  icp->setMaxCorrespondenceDistance(options.max_correspondence_distance_m);
  icp->setMaximumIterations(options.max_iterations);
  icp->setTransformationEpsilon(options.transformation_epsilon);
  icp->setEuclideanFitnessEpsilon(options.euclidean_fitness_epsilon);
  PclCloud aligned;
  icp->align(aligned, internal::ToMatrix4f(X_CM_initial.inverse()));

  PclIcpOutcome outcome;
  outcome.X_MC = icp->getFinalTransformation();
  outcome.iterations = checked->calls();
  outcome.diverged = checked->diverged() || !outcome.X_MC.allFinite();
  outcome.no_correspondences =
      icp->getConvergeCriteria()->getConvergenceState() ==
      pcl::registration::DefaultConvergenceCriteria<float>::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES;
  return outcome;
}

}  // namespace

RegistrationResult RefineIcpWithTree(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                                     const Eigen::Isometry3d& X_CM_initial,
                                     const IcpOptions& options) {
  options.Validate();
  if (!IsFinite(X_CM_initial)) {
    throw InputError("", "X_CM_initial", "RefineIcp: the initial guess is not finite");
  }
  using Variant = IcpOptions::Variant;
  if (options.variant == Variant::kWithNormals && !model_tree_M.has_normals()) {
    throw InputError("", "model.normals",
                     "RefineIcp: point-to-plane ICP (kWithNormals) needs model normals");
  }
  const auto start = std::chrono::steady_clock::now();
  RegistrationResult result;
  result.X_CM = X_CM_initial;

  // Only finite points reach PCL; scene normals are not used by any of the three estimators
  // (point-to-plane uses the target's, i.e. the model's), so positions alone decide.
  PointCloud scene_positions;
  scene_positions.points = scene_C.points;
  const PclCloud::Ptr scene = internal::ToPclFinite(scene_positions);
  if (static_cast<int>(scene->size()) < kMinRegistrationPoints ||
      model_tree_M.size() < kMinRegistrationPoints) {
    result.status = RegistrationStatus::kTooFewPoints;
    result.icp_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  PclIcpOutcome outcome;
  switch (options.variant) {
    case Variant::kClassic: {
      pcl::IterativeClosestPoint<PclPoint, PclPoint, float> icp;
      outcome = RunPclIcp(
          &icp,
          std::make_shared<
              pcl::registration::TransformationEstimationSVD<PclPoint, PclPoint, float>>(),
          model_tree_M, scene, X_CM_initial, options);
      break;
    }
    case Variant::kWithNormals: {
      pcl::IterativeClosestPointWithNormals<PclPoint, PclPoint, float> icp;
      outcome =
          RunPclIcp(&icp,
                    std::make_shared<pcl::registration::TransformationEstimationPointToPlaneLLS<
                        PclPoint, PclPoint, float>>(),
                    model_tree_M, scene, X_CM_initial, options);
      break;
    }
    case Variant::kNonLinear: {
      pcl::IterativeClosestPointNonLinear<PclPoint, PclPoint, float> icp;
      outcome =
          RunPclIcp(&icp,
                    std::make_shared<
                        pcl::registration::TransformationEstimationLM<PclPoint, PclPoint, float>>(),
                    model_tree_M, scene, X_CM_initial, options);
      break;
    }
  }
  result.icp_iterations = outcome.iterations;
  result.icp_without_correspondences = outcome.no_correspondences ? 1 : 0;

  if (outcome.diverged) {
    result.status = RegistrationStatus::kDiverged;
  } else if (outcome.no_correspondences) {
    // No model point within max_correspondence_distance_m of enough scene points: the initial
    // guess is too far off for ICP to find anything.
    result.status = RegistrationStatus::kNeedsNewViewpoint;
  } else {
    result.X_CM = internal::ToIsometry(outcome.X_MC).inverse();
    result.status = RegistrationStatus::kOk;
    const AlignmentScore score =
        ScoreAlignment(model_tree_M, scene_C, result.X_CM, options.inlier_distance_m);
    result.fitness = score.fitness;
    result.inlier_rmse_m = score.inlier_rmse_m;
  }
  result.icp_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void IcpOptions::Validate() const {
  const auto positive = [](double value, const char* field) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw InputError("", field, "must be positive and finite, got " + std::to_string(value));
    }
  };
  const auto non_negative = [](double value, const char* field) {
    if (!(std::isfinite(value) && value >= 0.0)) {
      throw InputError("", field, "must be non-negative and finite, got " + std::to_string(value));
    }
  };
  if (variant != Variant::kClassic && variant != Variant::kWithNormals &&
      variant != Variant::kNonLinear) {
    throw InputError("", "IcpOptions.variant",
                     "unknown value " + std::to_string(static_cast<int>(variant)));
  }
  positive(max_correspondence_distance_m, "IcpOptions.max_correspondence_distance_m");
  if (max_iterations < 1) {
    throw InputError("", "IcpOptions.max_iterations",
                     "must be at least 1, got " + std::to_string(max_iterations));
  }
  non_negative(transformation_epsilon, "IcpOptions.transformation_epsilon");
  non_negative(euclidean_fitness_epsilon, "IcpOptions.euclidean_fitness_epsilon");
  positive(inlier_distance_m, "IcpOptions.inlier_distance_m");
}

RegistrationResult RefineIcp(const PointCloud& model, const PointCloud& scene,
                             const Eigen::Isometry3d& X_CM_initial, const IcpOptions& options) {
  options.Validate();
  if (options.variant == IcpOptions::Variant::kWithNormals && !model.HasNormals()) {
    throw InputError("", "model.normals",
                     "RefineIcp: point-to-plane ICP (kWithNormals) needs model normals");
  }
  return RefineIcpWithTree(CloudKdTree(model), scene, X_CM_initial, options);
}

Eigen::Isometry3d CentroidInitialGuess(const PointCloud& model, const PointCloud& scene,
                                       const Eigen::Matrix3d& R_CM) {
  const auto centroid = [](const PointCloud& cloud) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const Eigen::Vector3d& p : cloud.points) {
      if (!p.allFinite()) continue;
      sum += p;
      ++count;
    }
    return count > 0 ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Zero();
  };
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.linear() = R_CM;
  X_CM.translation() = centroid(scene) - R_CM * centroid(model);
  return X_CM;
}

}  // namespace meshgrasp
