#include "perception/registration/icp_refinement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/mesh_primitives.h"
#include "perception/registration/point_cloud.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::MakePose;

using Variant = IcpOptions::Variant;
const Variant kVariants[] = {Variant::kClassic, Variant::kWithNormals, Variant::kNonLinear};

const char* Name(Variant variant) {
  switch (variant) {
    case Variant::kClassic:
      return "classic";
    case Variant::kWithNormals:
      return "with_normals";
    case Variant::kNonLinear:
      return "non_linear";
  }
  return "?";
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

PointCloud Transformed(const PointCloud& cloud, const Eigen::Isometry3d& X) {
  PointCloud out;
  for (const Eigen::Vector3d& p : cloud.points) out.points.push_back(X * p);
  for (const Eigen::Vector3d& n : cloud.normals) out.normals.push_back(X.linear() * n);
  return out;
}

// An asymmetric object (a box and a small block 2 cm beside it), so that a full-cloud
// self-registration has one answer.
PointCloud AsymmetricModel() {
  LabelledMesh mesh = GridBox({0.08, 0.05, 0.12}, {0.0, 0.0, 0.06}, 0.01);
  mesh.Append(GridBox({0.02, 0.02, 0.05}, {0.07, 0.0, 0.08}, 0.01));
  return SampleModelCloud(mesh.mesh, CloudOptions(), 20000, 5);
}

// A can: a closed cylinder of radius 3.3 cm and height 12 cm.
TriangleMesh Can() {
  return RevolveProfile({{0.0, 0.0}, {0.033, 0.0}, {0.033, 0.12}, {0.0, 0.12}}, {0, 1, 2}, 48).mesh;
}

// What a camera at the origin of C sees of a convex model posed at X_CM: the points whose outward
// normal faces the camera (exact visibility for a convex shape), with their normals.
PointCloud VisiblePart(const PointCloud& model, const Eigen::Isometry3d& X_CM) {
  PointCloud scene;
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d p_C = X_CM * model.points[i];
    const Eigen::Vector3d n_C = X_CM.linear() * model.normals[i];
    if (n_C.dot(-p_C.normalized()) > 0.1) {
      scene.points.push_back(p_C);
      scene.normals.push_back(n_C);
    }
  }
  return scene;
}

TEST(IcpRefinementTest, EachVariantRecoversASmallKnownTransform) {
  const PointCloud model = AsymmetricModel();
  ASSERT_GT(model.size(), 500u);
  // 5 deg about an oblique axis and 1 cm: well inside ICP's basin for this object.
  const Eigen::Isometry3d X_CM_true =
      MakePose(5.0 * M_PI / 180.0, {1.0, 2.0, 0.5}, {0.006, -0.005, 0.0062});
  ASSERT_NEAR(X_CM_true.translation().norm(), 0.01, 1e-4);
  const PointCloud scene = Transformed(model, X_CM_true);
  for (Variant variant : kVariants) {
    IcpOptions options;
    options.variant = variant;
    const RegistrationResult result =
        RefineIcp(model, scene, Eigen::Isometry3d::Identity(), options);
    ASSERT_EQ(result.status, RegistrationStatus::kOk) << Name(variant);
    // The scene is the model itself, so the exact answer has zero residual; 1 mm and 0.5 deg
    // are the task's tolerances (a tenth of a 5 mm voxel).
    EXPECT_LT(TranslationError(result.X_CM, X_CM_true), 1e-3) << Name(variant);
    EXPECT_LT(RotationErrorDeg(result.X_CM, X_CM_true), 0.5) << Name(variant);
    EXPECT_GT(result.fitness, 0.99) << Name(variant);
    EXPECT_LT(result.inlier_rmse_m, 5e-4) << Name(variant);
    EXPECT_GT(result.icp_iterations, 0) << Name(variant);
  }
}

// Point-to-plane ICP on a one-sided view of a cylinder can crash PCL 1.13 (icp_refinement.cpp):
// the normals leave the motion along and about the axis unconstrained. Every
// outcome must be a result, never an abort, and a kOk result must be finite.
TEST(IcpRefinementTest, PartialViewOfACanNeverCrashesAnyVariant) {
  const PointCloud model = SampleModelCloud(Can(), CloudOptions(), 20000, 2);
  // Can upright in the world, seen from the side at 0.5 m: the camera looks along +z of C, the
  // can's axis is -y of C (image up), so the caps are edge-on and mostly invisible.
  Eigen::Isometry3d X_CM_true = Eigen::Isometry3d::Identity();
  X_CM_true.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_CM_true.translation() = Eigen::Vector3d(0.0, 0.06, 0.5);
  const PointCloud scene = VisiblePart(model, X_CM_true);
  ASSERT_GT(scene.size(), 100u);

  Random random(2024);
  std::map<std::string, int> counts;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Vector3d axis(random.Normal(), random.Normal(), random.Normal());
    const Eigen::Vector3d shift(random.Uniform(-0.02, 0.02), random.Uniform(-0.02, 0.02),
                                random.Uniform(-0.02, 0.02));
    const Eigen::Isometry3d X_CM_initial =
        X_CM_true * MakePose(random.Uniform(0.0, 20.0) * M_PI / 180.0, axis, shift);
    for (Variant variant : kVariants) {
      IcpOptions options;
      options.variant = variant;
      const RegistrationResult result = RefineIcp(model, scene, X_CM_initial, options);
      ++counts[std::string(Name(variant)) + ":" + ToString(result.status)];
      EXPECT_TRUE(result.X_CM.matrix().allFinite()) << Name(variant) << " trial " << trial;
      if (result.status == RegistrationStatus::kOk) {
        EXPECT_GE(result.fitness, 0.0);
        EXPECT_LE(result.fitness, 1.0);
      }
    }
  }
  for (const auto& [key, count] : counts) std::printf("  %s: %d\n", key.c_str(), count);
}

TEST(IcpRefinementTest, NonFiniteInputPointsAreSkipped) {
  const PointCloud model = AsymmetricModel();
  const Eigen::Isometry3d X_CM_true = MakePose(0.05, {0, 0, 1}, {0.004, 0.0, 0.0});
  PointCloud scene = Transformed(model, X_CM_true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < scene.size(); i += 10) scene.points[i].x() = nan;
  scene.points[1].z() = inf;
  PointCloud model_with_holes = model;
  for (size_t i = 3; i < model.size(); i += 17) model_with_holes.normals[i].y() = nan;
  model_with_holes.points[5] = Eigen::Vector3d::Constant(nan);
  for (Variant variant : kVariants) {
    IcpOptions options;
    options.variant = variant;
    const RegistrationResult result =
        RefineIcp(model_with_holes, scene, Eigen::Isometry3d::Identity(), options);
    ASSERT_EQ(result.status, RegistrationStatus::kOk) << Name(variant);
    EXPECT_LT(TranslationError(result.X_CM, X_CM_true), 1e-3) << Name(variant);
    EXPECT_LT(RotationErrorDeg(result.X_CM, X_CM_true), 0.5) << Name(variant);
    // The non-finite scene points are not counted in the fitness denominator.
    EXPECT_GT(result.fitness, 0.98) << Name(variant);
  }
  // A non-finite initial guess is the caller's error.
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = nan;
  EXPECT_THROW(RefineIcp(model, scene, bad, IcpOptions()), InputError);
}

TEST(IcpRefinementTest, DegenerateInputsAreStatusesNotCrashes) {
  const PointCloud model = AsymmetricModel();
  PointCloud two_points;
  two_points.points = {{0, 0, 0.5}, {0.01, 0, 0.5}};
  EXPECT_EQ(RefineIcp(model, two_points, Eigen::Isometry3d::Identity(), IcpOptions()).status,
            RegistrationStatus::kTooFewPoints);
  EXPECT_EQ(RefineIcp(PointCloud(), model, Eigen::Isometry3d::Identity(), IcpOptions()).status,
            RegistrationStatus::kTooFewPoints);
  // A scene a metre away from the guess: no model point within 2 cm of any scene point.
  const PointCloud far = Transformed(model, MakePose(0.0, {0, 0, 1}, {1.0, 0.0, 0.0}));
  for (Variant variant : kVariants) {
    IcpOptions options;
    options.variant = variant;
    const RegistrationResult result = RefineIcp(model, far, Eigen::Isometry3d::Identity(), options);
    EXPECT_EQ(result.status, RegistrationStatus::kNeedsNewViewpoint) << Name(variant);
    EXPECT_TRUE(result.X_CM.isApprox(Eigen::Isometry3d::Identity())) << Name(variant);
    // What PCL's quieted console would have said, counted.
    EXPECT_EQ(result.icp_without_correspondences, 1) << Name(variant);
  }
  // Every correspondence the same point with the same normal: point-to-plane's 6x6 normal
  // equations have rank 1, PCL's LLS inverts them anyway and returns a NaN increment. That is a
  // result (kDiverged, estimate left at the initial guess), not an abort.
  PointCloud one_point_model, one_point_scene;
  one_point_model.points.assign(10, Eigen::Vector3d(0.0, 0.0, 0.5));
  one_point_model.normals.assign(10, Eigen::Vector3d(0.0, 0.0, 1.0));
  one_point_scene.points.assign(10, Eigen::Vector3d(0.0, 0.0, 0.501));
  for (Variant variant : kVariants) {
    IcpOptions options;
    options.variant = variant;
    const RegistrationResult result =
        RefineIcp(one_point_model, one_point_scene, Eigen::Isometry3d::Identity(), options);
    EXPECT_TRUE(result.X_CM.matrix().allFinite()) << Name(variant);
    if (variant == Variant::kWithNormals) {
      EXPECT_EQ(result.status, RegistrationStatus::kDiverged);
      EXPECT_TRUE(result.X_CM.isApprox(Eigen::Isometry3d::Identity()));
    }
  }
  // A model whose normals are all NaN (PCL asserts on NaN queries after the NaN transform they
  // cause): here those points are dropped before PCL sees them.
  PointCloud nan_normals = model;
  for (Eigen::Vector3d& n : nan_normals.normals) n.x() = std::numeric_limits<double>::quiet_NaN();
  IcpOptions point_to_plane;
  point_to_plane.variant = Variant::kWithNormals;
  EXPECT_EQ(RefineIcp(nan_normals, model, Eigen::Isometry3d::Identity(), point_to_plane).status,
            RegistrationStatus::kTooFewPoints);

  // Point-to-plane needs model normals: asking without them is the caller's error.
  PointCloud no_normals;
  no_normals.points = model.points;
  IcpOptions with_normals;
  with_normals.variant = Variant::kWithNormals;
  EXPECT_THROW(RefineIcp(no_normals, model, Eigen::Isometry3d::Identity(), with_normals),
               InputError);
}

TEST(IcpRefinementTest, CentroidGuessPutsCentroidOnCentroid) {
  PointCloud model, scene;
  model.points = {{0, 0, 0}, {0.02, 0, 0}};
  scene.points = {{1, 1, 1}, {1, 1.04, 1}, {std::numeric_limits<double>::quiet_NaN(), 0, 0}};
  const Eigen::Isometry3d X_CM = CentroidInitialGuess(model, scene);
  EXPECT_TRUE(X_CM.linear().isIdentity());
  EXPECT_TRUE(X_CM.translation().isApprox(Eigen::Vector3d(0.99, 1.02, 1.0)));
}

TEST(IcpRefinementTest, OptionsValidateNameTheField) {
  EXPECT_NO_THROW(IcpOptions().Validate());
  IcpOptions options;
  options.max_correspondence_distance_m = 0.0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "IcpOptions.max_correspondence_distance_m");
  }
  options = IcpOptions();
  options.max_iterations = 0;
  EXPECT_THROW(options.Validate(), InputError);
  options = IcpOptions();
  options.inlier_distance_m = -1.0;
  EXPECT_THROW(options.Validate(), InputError);
}

// A partial view (the model's camera-facing points, exact) refined from a 5 deg / 1 cm start by
// each variant: the answer is exact, so the bounds are the first test's (a tenth of a voxel); the
// iterations stay within max_iterations and the time is reported with the result.
TEST(IcpRefinementTest, EachVariantRefinesAPartialView) {
  const PointCloud model = AsymmetricModel();
  const Eigen::Isometry3d X_CM_true = MakePose(2.5, {0.2, 1.0, 0.3}, {0.0, 0.0, 0.6});
  const PointCloud scene = VisiblePart(model, X_CM_true);
  ASSERT_GT(scene.size(), 100u);
  ASSERT_LT(scene.size(), model.size());
  const Eigen::Isometry3d X_CM_initial =
      X_CM_true * MakePose(5.0 * M_PI / 180.0, {1, 0, 1}, {0.007, 0.007, 0.0});
  for (Variant variant : kVariants) {
    IcpOptions options;
    options.variant = variant;
    const RegistrationResult result = RefineIcp(model, scene, X_CM_initial, options);
    ASSERT_EQ(result.status, RegistrationStatus::kOk) << Name(variant);
    EXPECT_LT(TranslationError(result.X_CM, X_CM_true), 1e-3) << Name(variant);
    EXPECT_LT(RotationErrorDeg(result.X_CM, X_CM_true), 0.5) << Name(variant);
    EXPECT_GT(result.fitness, 0.99) << Name(variant);
    EXPECT_GE(result.icp_iterations, 1) << Name(variant);
    EXPECT_LE(result.icp_iterations, options.max_iterations) << Name(variant);
    EXPECT_GT(result.icp_ms, 0.0) << Name(variant);
    EXPECT_EQ(result.ransac_iterations, 0);  // ICP alone fills no RANSAC field
    EXPECT_EQ(result.ransac_ms, 0.0);
    std::printf("[ figures  ] %-12s model %zu, scene %zu points: %.2f ms, %d iterations\n",
                Name(variant), model.size(), scene.size(), result.icp_ms, result.icp_iterations);
  }
}

}  // namespace
}  // namespace meshgrasp
