// The fast form of Algorithm 2 on synthetic partial views made in the test: the model's own
// surface seen from one side, moved by a known pose, with noise.
#include "perception/registration/fast_registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/object_library.h"
#include "perception/transfer/pose_error.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::ErrorPoints;
using testing::MakeModelFeatures;
using testing::NoiseCloud;
using testing::PartialView;
using testing::RandomPose;
using testing::ViewWithFeatures;

class FastRegistrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }
  static ObjectLibrary* library_;
};
ObjectLibrary* FastRegistrationTest::library_ = nullptr;

TEST_F(FastRegistrationTest, RecoversKnownPoses) {
  for (const char* name : {"can", "bottle", "teapot"}) {
    const ObjectModel& object = *library_->Find(name);
    const ModelFeatures model = MakeModelFeatures(object);
    const std::vector<Eigen::Vector3d> points = ErrorPoints(object);
    int passed = 0;
    const int views = 6;
    for (int k = 0; k < views; ++k) {
      const Eigen::Isometry3d X_CM = RandomPose(100 + k);
      const SceneFeatures scene = ViewWithFeatures(PartialView(object, X_CM, 200 + k));
      const RegistrationResult result =
          RegisterFastRansac(model, scene, FastRansacOptions{}, IcpOptions{}, k);
      if (result.status == RegistrationStatus::kOk &&
          ComputePoseError(object, points, result.X_CM, X_CM).add_s_pass) {
        ++passed;
      }
    }
    // Clean synthetic views: all but at most one must register (the full-scale figure is
    // measured on rendered frames in detection_pipeline_test).
    EXPECT_GE(passed, views - 1) << name;
  }
}

// With the mesh's surface (ModelFeatures::surface), the competing poses are polished on it: a cup
// seen from above registers within 2 mm, the error every view has without it (the voxel-averaged
// cloud sits inside the 4 mm wall) more than halved on average.
TEST_F(FastRegistrationTest, TheSurfacePolishTakesOutTheWallBias) {
  const ObjectModel& cup = *library_->Find("cup");
  ModelFeatures model = MakeModelFeatures(cup);
  const ModelFeatures bare = model;
  model.surface = SampleModelSurface(cup.mesh, SurfacePolishOptions{}, 3);
  double with_sum = 0.0, without_sum = 0.0;
  const int views = 4;
  for (int k = 0; k < views; ++k) {
    const Eigen::Isometry3d X_CM =
        testing::MakePose(M_PI * (0.7 + 0.05 * k), Eigen::Vector3d(1.0, 0.2 * k, 0.0),
                          Eigen::Vector3d(0.02 * k - 0.03, 0.01, 0.45 + 0.03 * k));
    const SceneFeatures scene = ViewWithFeatures(PartialView(cup, X_CM, 300 + k, 0.0005));
    const RegistrationResult with =
        RegisterFastRansac(model, scene, FastRansacOptions{}, IcpOptions{}, k);
    const RegistrationResult without =
        RegisterFastRansac(bare, scene, FastRansacOptions{}, IcpOptions{}, k);
    ASSERT_EQ(with.status, RegistrationStatus::kOk) << k;
    ASSERT_EQ(without.status, RegistrationStatus::kOk) << k;
    const double with_mm = (with.X_CM.translation() - X_CM.translation()).norm() * 1000.0;
    const double without_mm = (without.X_CM.translation() - X_CM.translation()).norm() * 1000.0;
    EXPECT_LT(with_mm, 2.0) << "view " << k << ", without the polish " << without_mm << " mm";
    with_sum += with_mm;
    without_sum += without_mm;
  }
  EXPECT_LT(with_sum, 0.5 * without_sum);
}

// A can seen from straight above shows only its top: a flat disk, whose FPFH pairs agree on
// nothing, and whose centroid is well above the can's centre, further than ICP's correspondence
// distance from every model point. The deeper centroid starts
// (FastRansacOptions::centroid_depth_starts) must find it in all views but at most one, and in
// more views than without them.
TEST_F(FastRegistrationTest, DeeperCentroidStartsFindATopSeenAlone) {
  const ObjectModel& object = *library_->Find("can");
  const ModelFeatures model = MakeModelFeatures(object);
  const std::vector<Eigen::Vector3d> points = ErrorPoints(object);
  int found[2] = {0, 0};
  const int views = 4;
  for (int k = 0; k < views; ++k) {
    // The camera at the origin looks along +z; the can's axis points back at it, slightly tilted.
    Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
    X_CM.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(0.7 * k, Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
    X_CM.translation() = Eigen::Vector3d(0.02 * k - 0.03, 0.01 * k, 0.65);
    Random random(700 + k);
    PointCloud top;  // the surface facing the camera within 30 degrees: the lid alone
    for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 30000, 800 + k)) {
      const Eigen::Vector3d p = X_CM * s.p_O;
      if ((X_CM.linear() * s.n_O).dot(-p.normalized()) < std::cos(M_PI / 6)) continue;
      top.points.push_back(
          p + 0.001 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()));
    }
    const CloudOptions cloud_options;
    const PointCloud cloud =
        EstimateNormals(VoxelDownsample(top, cloud_options.voxel_size_m), cloud_options);
    ASSERT_GT(cloud.size(), 50u);
    const SceneFeatures scene = ViewWithFeatures(cloud);
    for (const int deeper : {0, 2}) {
      FastRansacOptions options;
      options.centroid_depth_starts = deeper;
      const RegistrationResult result = RegisterFastRansac(model, scene, options, IcpOptions{}, k);
      found[deeper / 2] += result.status == RegistrationStatus::kOk &&
                           ComputePoseError(object, points, result.X_CM, X_CM).add_s_pass;
    }
  }
  std::printf("[ figures  ] can top alone, %d views: found %d without deeper starts, %d with\n",
              views, found[0], found[1]);
  EXPECT_GE(found[1], views - 1);
  EXPECT_LT(found[0], found[1]);
}

// Screening (FastRansacOptions::screen_iterations) refines only the most promising starts to
// convergence; turned off, every start converges. Both recover the poses.
TEST_F(FastRegistrationTest, ScreenedAndUnscreenedStartsBothRecoverPoses) {
  const ObjectModel& object = *library_->Find("teapot");
  const ModelFeatures model = MakeModelFeatures(object);
  const std::vector<Eigen::Vector3d> points = ErrorPoints(object);
  for (const int screen : {10, 0}) {
    int passed = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Isometry3d X_CM = RandomPose(300 + k);
      const SceneFeatures scene = ViewWithFeatures(PartialView(object, X_CM, 400 + k));
      FastRansacOptions options;
      options.screen_iterations = screen;
      const RegistrationResult result = RegisterFastRansac(model, scene, options, IcpOptions{}, k);
      passed += result.status == RegistrationStatus::kOk &&
                ComputePoseError(object, points, result.X_CM, X_CM).add_s_pass;
    }
    EXPECT_GE(passed, 3) << "screen_iterations " << screen;
  }
}

// The fast form reads the features of its registration points only: a scene with features
// computed there alone (ComputeSceneFeatures, exact FPFH) gives the very same result as one with
// features everywhere, which the fast form thins to the same points itself.
TEST_F(FastRegistrationTest, FeaturesAtTheRegistrationPointsAreAllItReads) {
  const ObjectModel& object = *library_->Find("box");
  const ModelFeatures model = MakeModelFeatures(object);
  const PointCloud cloud = PartialView(object, RandomPose(6), 7);
  FastRansacOptions options;
  options.max_scene_points = 200;
  const std::uint64_t seed = 3;
  const std::vector<int> at = FastRegistrationPoints(static_cast<int>(cloud.size()), options, seed);
  ASSERT_LT(at.size(), cloud.size());
  FpfhOptions exact;
  exact.spfh_points = 0;
  exact.spfh_neighbours = 0;
  SceneFeatures thinned;
  thinned.cloud = cloud;
  ComputeSceneFeatures(&thinned, exact, at);
  EXPECT_EQ(thinned.points, at);
  const RegistrationResult all = RegisterFastRansac(
      model, SceneAtEveryPoint(cloud, ComputeFpfh(cloud, exact)), options, IcpOptions{}, seed);
  const RegistrationResult some = RegisterFastRansac(model, thinned, options, IcpOptions{}, seed);
  EXPECT_EQ(all.status, some.status);
  EXPECT_TRUE(all.X_CM.isApprox(some.X_CM, 1e-9));
  EXPECT_EQ(all.correspondences, some.correspondences);
  EXPECT_EQ(all.fitness, some.fitness);  // both judged on the whole cloud
}

TEST(FastRegistrationPointsTest, ASeededSpreadSubsetOfLargeSegmentsOnly) {
  FastRansacOptions options;
  options.max_scene_points = 300;
  const std::vector<int> a = FastRegistrationPoints(2000, options, 11);
  ASSERT_EQ(a.size(), 300u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());  // no repeats
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 2000);
  EXPECT_EQ(a, FastRegistrationPoints(2000, options, 11));  // the same seed, the same points
  EXPECT_NE(a, FastRegistrationPoints(2000, options, 12));
  EXPECT_EQ(FastRegistrationPoints(250, options, 12), EveryPoint(250));  // a small segment
}

TEST_F(FastRegistrationTest, SameSeedSameResult) {
  const ObjectModel& object = *library_->Find("box");
  const ModelFeatures model = MakeModelFeatures(object);
  const SceneFeatures scene = ViewWithFeatures(PartialView(object, RandomPose(3), 4));
  const RegistrationResult a = RegisterFastRansac(model, scene, FastRansacOptions{}, {}, 9);
  const RegistrationResult b = RegisterFastRansac(model, scene, FastRansacOptions{}, {}, 9);
  EXPECT_TRUE(a.X_CM.isApprox(b.X_CM, 0.0));
  EXPECT_EQ(a.ransac_iterations, b.ransac_iterations);
  EXPECT_EQ(a.score, b.score);
}

// The upright prior decides: told that up is the model's own z under the true pose, the cup is
// found as without it; told that up is the opposite way, no winning pose may stand the right way
// up (the true pose is then implausible and cannot win).
TEST_F(FastRegistrationTest, UprightPriorRulesOutLeaningPoses) {
  const ObjectModel& object = *library_->Find("cup");
  const ModelFeatures model = MakeModelFeatures(object);
  const Eigen::Isometry3d X_CM = RandomPose(104);
  const SceneFeatures scene = ViewWithFeatures(PartialView(object, X_CM, 204));
  const FastRansacOptions options;
  RegistrationView view;
  view.upright_axis_C = X_CM.linear().col(2);
  const RegistrationResult right = RegisterFastRansac(model, scene, options, {}, 4, view);
  ASSERT_EQ(right.status, RegistrationStatus::kOk);
  EXPECT_TRUE(ComputePoseError(object, ErrorPoints(object), right.X_CM, X_CM).add_s_pass);
  EXPECT_GE(right.X_CM.linear().col(2).dot(view.upright_axis_C),
            std::cos(options.upright_tolerance_rad));

  view.upright_axis_C = -X_CM.linear().col(2);
  const RegistrationResult wrong = RegisterFastRansac(model, scene, options, {}, 4, view);
  EXPECT_LT(wrong.X_CM.linear().col(2).dot(X_CM.linear().col(2)), 0.9)
      << "the true orientation won although the prior rules it out";

  view.upright_axis_C = Eigen::Vector3d(NAN, 0, 0);
  EXPECT_THROW(RegisterFastRansac(model, scene, options, {}, 4, view), InputError);
}

TEST_F(FastRegistrationTest, PureNoiseNeedsANewViewpoint) {
  const ObjectModel& object = *library_->Find("can");
  const ModelFeatures model = MakeModelFeatures(object);
  const PointCloud cloud = NoiseCloud(77);
  ASSERT_GT(cloud.size(), 30u);
  FastRansacOptions options;
  options.mi = 2000;
  const RegistrationResult result =
      RegisterFastRansac(model, ViewWithFeatures(cloud), options, IcpOptions{}, 0);
  EXPECT_EQ(result.status, RegistrationStatus::kNeedsNewViewpoint) << ToString(result.status);
  EXPECT_EQ(result.score, 0.0);
}

TEST_F(FastRegistrationTest, TooFewPointsIsAResult) {
  const ModelFeatures model = MakeModelFeatures(*library_->Find("can"));
  PointCloud tiny;
  tiny.points = {{0, 0, 0.5}, {0.01, 0, 0.5}};
  tiny.normals = {{0, 0, -1}, {0, 0, -1}};
  const SceneFeatures scene =
      SceneAtEveryPoint(tiny, std::vector<FpfhDescriptor>(2, FpfhDescriptor::Zero()));
  EXPECT_EQ(RegisterFastRansac(model, scene, {}, {}, 0).status, RegistrationStatus::kTooFewPoints);
}

TEST(FastRansacOptionsTest, ValidateNamesTheField) {
  EXPECT_NO_THROW(FastRansacOptions().Validate());
  const auto field_of = [](const FastRansacOptions& options) -> std::string {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return error.field();
    }
    return "";
  };
  FastRansacOptions bad;
  bad.screen_iterations = -1;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.screen_iterations");
  bad = FastRansacOptions();
  bad.screen_finalists = 0;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.screen_finalists");
  bad = FastRansacOptions();
  bad.mad = 0.0;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.mad");
  bad = FastRansacOptions();
  bad.turned_hypotheses = 32;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.turned_hypotheses");
  bad = FastRansacOptions();
  bad.retry_below_score = 1.5;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.retry_below_score");
  bad = FastRansacOptions();
  bad.turned_finalists = 0;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.turned_finalists");
  bad = FastRansacOptions();
  bad.polish.max_iterations = 0;
  EXPECT_EQ(field_of(bad), "SurfacePolishOptions.max_iterations");
}

}  // namespace
}  // namespace meshgrasp
