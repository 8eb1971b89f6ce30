#include "perception/registration/surface_polish.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "perception/registration/alignment_score.h"
#include "perception/registration/icp_refinement.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::MakePose;

double RotationDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

double TranslationMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1000.0;
}

class SurfacePolishTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }
  static const ObjectModel& Cup() { return *library_->Find("cup"); }
  static ObjectLibrary* library_;
};
ObjectLibrary* SurfacePolishTest::library_ = nullptr;

// A cup seen from above at 45 degrees: its 4 mm wall shows both faces (the near outside, the far
// inside through the opening). Classic ICP on the voxel-averaged model cloud settles millimetres
// off the true pose; the polish on the mesh surface, started there, comes within 1 mm and 1
// degree of it, where the wall's other face would pull a nearest-point fit.
TEST_F(SurfacePolishTest, CupWallFitsItsSeenFaces) {
  const ObjectModel& cup = Cup();
  const Eigen::Isometry3d X_true =
      MakePose(M_PI * 0.75, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.01, -0.02, 0.45));
  const PointCloud view = testing::PartialView(cup, X_true, 7, 0.0005);
  const ModelFeatures model = testing::MakeModelFeatures(cup);
  const Eigen::Isometry3d X_off = X_true * MakePose(2.0 * M_PI / 180.0, Eigen::Vector3d(1, 1, 0),
                                                    Eigen::Vector3d(0.003, -0.002, 0.004));
  const RegistrationResult icp = RefineIcp(model.cloud, view, X_off, IcpOptions{});
  ASSERT_EQ(icp.status, RegistrationStatus::kOk);

  const SurfacePolishOptions options;
  const ModelSurface surface = SampleModelSurface(cup.mesh, options, 3);
  const PolishResult polished = PolishOnSurface(surface, view, icp.X_CM, options);
  ASSERT_TRUE(polished.applied);
  EXPECT_GE(polished.pairs, options.min_pairs);
  EXPECT_LT(TranslationMm(polished.X_CM, X_true), 1.0)
      << "ICP alone: " << TranslationMm(icp.X_CM, X_true) << " mm";
  EXPECT_LT(RotationDeg(polished.X_CM, X_true), 1.0)
      << "ICP alone: " << RotationDeg(icp.X_CM, X_true) << " deg";
  EXPECT_LT(TranslationMm(polished.X_CM, X_true), TranslationMm(icp.X_CM, X_true));
  // The polished pose explains the view on the surface at least as well as the true one.
  const double fitness = ScoreAlignment(surface.tree, view, polished.X_CM, 0.002).fitness;
  EXPECT_GE(fitness, ScoreAlignment(surface.tree, view, X_true, 0.002).fitness - 0.02);
}

// A neighbour touching the cup: a third as many points again as the view, on a shell 6 mm
// outside one side of the cup, their normals the cup's own. The shrinking reach and the biweight
// leave them out: the polish still comes within 1 mm.
TEST_F(SurfacePolishTest, ANeighbourBesideTheWallPullsLittle) {
  const ObjectModel& cup = Cup();
  const Eigen::Isometry3d X_true =
      MakePose(M_PI * 0.6, Eigen::Vector3d::UnitX(), Eigen::Vector3d(-0.01, 0.0, 0.5));
  PointCloud view = testing::PartialView(cup, X_true, 11, 0.0005);
  const size_t own = view.size();
  for (const SurfaceSample& s : SampleSurfaceUniform(cup.mesh, 4000, 12)) {
    if (s.p_O.x() < 0.02 || std::abs(s.n_O.z()) > 0.5) continue;  // one side of the body
    const Eigen::Vector3d p = X_true * (s.p_O + 0.006 * s.n_O);
    const Eigen::Vector3d n = X_true.linear() * s.n_O;
    if (n.dot(-p) <= 0.0 || view.size() >= own + own / 3) continue;
    view.points.push_back(p);
    view.normals.push_back(n);
  }
  ASSERT_GT(view.size(), own + own / 6);
  const SurfacePolishOptions options;
  const ModelSurface surface = SampleModelSurface(cup.mesh, options, 3);
  const Eigen::Isometry3d X_off =
      X_true * MakePose(0.02, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.002, 0.002, -0.003));
  const PolishResult polished = PolishOnSurface(surface, view, X_off, options);
  ASSERT_TRUE(polished.applied);
  EXPECT_LT(TranslationMm(polished.X_CM, X_true), 1.0);
  EXPECT_LT(RotationDeg(polished.X_CM, X_true), 1.0);
}

// The polish corrects a fit; it does not find one: a pose 20 cm off pairs nothing and stays, and a
// pose whose correction would exceed max_translation_m is refused.
TEST_F(SurfacePolishTest, FarPosesStayAsGiven) {
  const ObjectModel& cup = Cup();
  const Eigen::Isometry3d X_true =
      MakePose(M_PI * 0.75, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.0, 0.0, 0.5));
  const PointCloud view = testing::PartialView(cup, X_true, 8, 0.0005);
  SurfacePolishOptions options;
  const ModelSurface surface = SampleModelSurface(cup.mesh, options, 3);
  Eigen::Isometry3d X_far = X_true;
  X_far.translation().x() += 0.2;
  const PolishResult far = PolishOnSurface(surface, view, X_far, options);
  EXPECT_FALSE(far.applied);
  EXPECT_TRUE(far.X_CM.isApprox(X_far));

  Eigen::Isometry3d X_near = X_true;
  X_near.translation().z() += 0.005;
  options.max_translation_m = 0.001;
  const PolishResult refused = PolishOnSurface(surface, view, X_near, options);
  EXPECT_FALSE(refused.applied);
  EXPECT_TRUE(refused.X_CM.isApprox(X_near));
  options.max_translation_m = 0.015;
  EXPECT_TRUE(PolishOnSurface(surface, view, X_near, options).applied);
}

TEST_F(SurfacePolishTest, NoSurfaceOrNoSamplesLeavesThePose) {
  const ObjectModel& cup = Cup();
  const Eigen::Isometry3d X = MakePose(1.0, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, 0.5));
  const PointCloud view = testing::PartialView(cup, X, 9);
  SurfacePolishOptions off;
  off.surface_samples = 0;
  const ModelSurface empty = SampleModelSurface(cup.mesh, off, 3);
  EXPECT_EQ(empty.tree.size(), 0);
  const PolishResult result = PolishOnSurface(empty, view, X, SurfacePolishOptions{});
  EXPECT_FALSE(result.applied);
  EXPECT_TRUE(result.X_CM.isApprox(X));
}

TEST_F(SurfacePolishTest, BadInputsNameTheField) {
  const auto field_of = [](const SurfacePolishOptions& options) {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return error.field();
    }
    return std::string("(accepted)");
  };
  SurfacePolishOptions o;
  o.surface_samples = -1;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.surface_samples");
  o = {};
  o.max_correspondence_distance_m = 0.0;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.max_correspondence_distance_m");
  o = {};
  o.min_correspondence_distance_m = 0.01;  // above the max
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.min_correspondence_distance_m");
  o = {};
  o.max_normal_angle_rad = M_PI;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.max_normal_angle_rad");
  o = {};
  o.max_iterations = 0;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.max_iterations");
  o = {};
  o.max_rotation_rad = std::nan("");
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.max_rotation_rad");
  o = {};
  o.max_translation_m = -1.0;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.max_translation_m");
  o = {};
  o.min_pairs = 5;
  EXPECT_EQ(field_of(o), "SurfacePolishOptions.min_pairs");

  const ModelSurface surface = SampleModelSurface(Cup().mesh, SurfacePolishOptions{}, 3);
  PointCloud bare;
  bare.points.emplace_back(0.0, 0.0, 0.5);
  EXPECT_THROW(PolishOnSurface(surface, bare, Eigen::Isometry3d::Identity(), {}), InputError);
}

}  // namespace
}  // namespace meshgrasp
