// Algorithm 2 on synthetic partial views made in the test: the model's own surface seen from one
// side, moved by a known pose, with noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/object_library.h"
#include "perception/registration/registration.h"
#include "perception/transfer/pose_error.h"

namespace meshgrasp {
namespace {

class RegistrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }

  static ModelFeatures Model(const ObjectModel& object) {
    ModelFeatures model;
    model.cloud = SampleModelCloud(object.mesh, CloudOptions{}, 20000, 1);
    model.features = ComputeFpfh(model.cloud, FpfhOptions{});
    return model;
  }

  // The surface samples facing a camera at the origin, under X_CM, with 1 mm noise; then the
  // same down-sampling, normals and features as a real segment gets.
  static PointCloud PartialView(const ObjectModel& object, const Eigen::Isometry3d& X_CM,
                                std::uint64_t seed) {
    Random random(seed);
    PointCloud view;
    for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 30000, seed)) {
      const Eigen::Vector3d p = X_CM * s.p_O;
      const Eigen::Vector3d n = X_CM.linear() * s.n_O;
      if (n.dot(-p) <= 0.0) continue;
      view.points.push_back(
          p + 0.001 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()));
    }
    const CloudOptions options;
    return EstimateNormals(VoxelDownsample(view, options.voxel_size_m), options);
  }

  static Eigen::Isometry3d Pose(std::uint64_t seed) {
    Random random(seed);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d axis(random.Normal(), random.Normal(), random.Normal());
    X.linear() = Eigen::AngleAxisd(random.Uniform(0.0, M_PI), axis.normalized()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                                      random.Uniform(0.5, 0.8));
    return X;
  }

  static ObjectLibrary* library_;
};
ObjectLibrary* RegistrationTest::library_ = nullptr;

TEST_F(RegistrationTest, FastVariantRecoversKnownPoses) {
  for (const char* name : {"can", "bottle", "teapot"}) {
    const ObjectModel& object = *library_->Find(name);
    const ModelFeatures model = Model(object);
    std::vector<Eigen::Vector3d> points;
    for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 1000, 5))
      points.push_back(s.p_O);
    int passed = 0;
    const int views = 6;
    for (int k = 0; k < views; ++k) {
      const Eigen::Isometry3d X_CM = Pose(100 + k);
      const PointCloud scene = PartialView(object, X_CM, 200 + k);
      RansacOptions ransac;
      ransac.seed = k;
      const RegistrationResult result =
          RegisterFpfhRansac(model, scene, ComputeFpfh(scene, FpfhOptions{}), ransac, IcpOptions{});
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

// A can seen from straight above shows only its top: a flat disk, whose FPFH pairs agree on
// nothing, and whose centroid is 61 mm above the can's centre, further than ICP's correspondence
// distance from every model point. The deeper centroid starts (RansacOptions::
// centroid_depth_starts) find it in 3 of 4 views; without them none is found.
TEST_F(RegistrationTest, DeeperCentroidStartsFindATopSeenAlone) {
  const ObjectModel& object = *library_->Find("can");
  const ModelFeatures model = Model(object);
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 1000, 5)) points.push_back(s.p_O);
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
    const PointCloud scene =
        EstimateNormals(VoxelDownsample(top, cloud_options.voxel_size_m), cloud_options);
    ASSERT_GT(scene.size(), 50u);
    for (const int deeper : {0, 2}) {
      RansacOptions ransac;
      ransac.seed = k;
      ransac.centroid_depth_starts = deeper;
      const RegistrationResult result =
          RegisterFpfhRansac(model, scene, ComputeFpfh(scene, FpfhOptions{}), ransac, IcpOptions{});
      found[deeper / 2] += result.status == RegistrationStatus::kOk &&
                           ComputePoseError(object, points, result.X_CM, X_CM).add_s_pass;
    }
  }
  std::printf("[ figures  ] can top alone, %d views: found %d without deeper starts, %d with\n",
              views, found[0], found[1]);
  EXPECT_GE(found[1], views - 1);
  EXPECT_LT(found[0], found[1]);
}

// Screening (RansacOptions::screen_iterations) refines only the most promising starts to
// convergence; turned off, every start converges. Both recover the poses.
TEST_F(RegistrationTest, ScreenedAndUnscreenedStartsBothRecoverPoses) {
  const ObjectModel& object = *library_->Find("teapot");
  const ModelFeatures model = Model(object);
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 1000, 5)) points.push_back(s.p_O);
  for (const int screen : {10, 0}) {
    int passed = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Isometry3d X_CM = Pose(300 + k);
      const PointCloud scene = PartialView(object, X_CM, 400 + k);
      RansacOptions ransac;
      ransac.seed = k;
      ransac.screen_iterations = screen;
      const RegistrationResult result =
          RegisterFpfhRansac(model, scene, ComputeFpfh(scene, FpfhOptions{}), ransac, IcpOptions{});
      passed += result.status == RegistrationStatus::kOk &&
                ComputePoseError(object, points, result.X_CM, X_CM).add_s_pass;
    }
    EXPECT_GE(passed, 3) << "screen_iterations " << screen;
  }
  RansacOptions bad;
  bad.screen_iterations = -1;
  EXPECT_THROW(bad.Validate(), InputError);
  bad = RansacOptions();
  bad.screen_finalists = 0;
  EXPECT_THROW(bad.Validate(), InputError);
}

// The fast form reads the features of its RegistrationPoints only: features computed there alone
// (ComputeFpfhAt, exact form) give the very same result as features everywhere.
TEST_F(RegistrationTest, FeaturesAtTheRegistrationPointsAreAllItReads) {
  const ObjectModel& object = *library_->Find("box");
  const ModelFeatures model = Model(object);
  const PointCloud scene = PartialView(object, Pose(6), 7);
  RansacOptions ransac;
  ransac.seed = 3;
  ransac.max_scene_points = 200;
  const std::vector<int> at = RegistrationPoints(static_cast<int>(scene.size()), ransac);
  ASSERT_LT(at.size(), scene.size());
  FpfhOptions exact;
  exact.spfh_points = 0;
  exact.spfh_neighbours = 0;
  const RegistrationResult all =
      RegisterFpfhRansac(model, scene, ComputeFpfh(scene, exact), ransac, IcpOptions{});
  const RegistrationResult some =
      RegisterFpfhRansac(model, scene, ComputeFpfhAt(scene, exact, &at), ransac, IcpOptions{});
  EXPECT_EQ(all.status, some.status);
  EXPECT_TRUE(all.X_CM.isApprox(some.X_CM, 1e-9));
  EXPECT_EQ(all.correspondences, some.correspondences);
}

TEST(RegistrationPointsTest, ASeededSpreadSubsetOfLargeSegmentsOnly) {
  RansacOptions ransac;
  ransac.max_scene_points = 300;
  ransac.seed = 11;
  const std::vector<int> a = RegistrationPoints(2000, ransac);
  ASSERT_EQ(a.size(), 300u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());  // no repeats
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 2000);
  EXPECT_EQ(a, RegistrationPoints(2000, ransac));  // the same seed, the same points
  ransac.seed = 12;
  EXPECT_NE(a, RegistrationPoints(2000, ransac));
  EXPECT_EQ(RegistrationPoints(250, ransac).size(), 250u);  // a small segment: every point
  ransac.variant = RansacOptions::Variant::kPaper;
  EXPECT_EQ(RegistrationPoints(2000, ransac).size(), 2000u);  // Algorithm 2 draws from all
}

TEST_F(RegistrationTest, SameSeedSameResult) {
  const ObjectModel& object = *library_->Find("box");
  const ModelFeatures model = Model(object);
  const PointCloud scene = PartialView(object, Pose(3), 4);
  const auto features = ComputeFpfh(scene, FpfhOptions{});
  RansacOptions ransac;
  ransac.seed = 9;
  const RegistrationResult a = RegisterFpfhRansac(model, scene, features, ransac, IcpOptions{});
  const RegistrationResult b = RegisterFpfhRansac(model, scene, features, ransac, IcpOptions{});
  EXPECT_TRUE(a.X_CM.isApprox(b.X_CM, 0.0));
  EXPECT_EQ(a.ransac_iterations, b.ransac_iterations);
}

// The upright prior decides: told that up is the model's own z under the true pose, the cup is
// found as without it; told that up is the opposite way, no winning pose may stand the right way
// up (the true pose is then implausible and cannot win).
TEST_F(RegistrationTest, UprightPriorRulesOutLeaningPoses) {
  const ObjectModel& object = *library_->Find("cup");
  const ModelFeatures model = Model(object);
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceUniform(object.mesh, 1000, 5)) points.push_back(s.p_O);
  const Eigen::Isometry3d X_CM = Pose(104);
  const PointCloud scene = PartialView(object, X_CM, 204);
  const auto features = ComputeFpfh(scene, FpfhOptions{});
  RansacOptions ransac;
  ransac.seed = 4;
  ransac.upright_axis_C = X_CM.linear().col(2);
  const RegistrationResult right = RegisterFpfhRansac(model, scene, features, ransac, IcpOptions{});
  ASSERT_EQ(right.status, RegistrationStatus::kOk);
  EXPECT_TRUE(ComputePoseError(object, points, right.X_CM, X_CM).add_s_pass);
  EXPECT_GE(right.X_CM.linear().col(2).dot(ransac.upright_axis_C),
            std::cos(ransac.upright_tolerance_rad));

  ransac.upright_axis_C = -X_CM.linear().col(2);
  const RegistrationResult wrong = RegisterFpfhRansac(model, scene, features, ransac, IcpOptions{});
  EXPECT_LT(wrong.X_CM.linear().col(2).dot(X_CM.linear().col(2)), 0.9)
      << "the true orientation won although the prior rules it out";

  ransac.upright_axis_C = Eigen::Vector3d(NAN, 0, 0);
  EXPECT_THROW(ransac.Validate(), InputError);
}

TEST_F(RegistrationTest, PureNoiseNeedsANewViewpoint) {
  const ObjectModel& object = *library_->Find("can");
  const ModelFeatures model = Model(object);
  Random random(77);
  PointCloud noise;
  for (int i = 0; i < 3000; ++i) {
    noise.points.emplace_back(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                              random.Uniform(0.5, 0.7));
  }
  const CloudOptions options;
  const PointCloud scene = EstimateNormals(VoxelDownsample(noise, options.voxel_size_m), options);
  ASSERT_GT(scene.size(), 30u);
  const auto features = ComputeFpfh(scene, FpfhOptions{});
  for (auto variant : {RansacOptions::Variant::kFast, RansacOptions::Variant::kPaper}) {
    RansacOptions ransac;
    ransac.variant = variant;
    ransac.mi = 2000;
    const RegistrationResult result =
        RegisterFpfhRansac(model, scene, features, ransac, IcpOptions{});
    EXPECT_EQ(result.status, RegistrationStatus::kNeedsNewViewpoint) << ToString(result.status);
  }
}

TEST_F(RegistrationTest, PaperVariantAndPrerejectiveRunAndReport) {
  const ObjectModel& object = *library_->Find("bottle");
  const ModelFeatures model = Model(object);
  const PointCloud scene = PartialView(object, Pose(8), 9);
  const auto features = ComputeFpfh(scene, FpfhOptions{});
  RansacOptions paper;
  paper.variant = RansacOptions::Variant::kPaper;
  paper.mi = 3000;
  const RegistrationResult a = RegisterFpfhRansac(model, scene, features, paper, IcpOptions{});
  EXPECT_GT(a.ransac_iterations, 0);
  RansacOptions prerejective;
  prerejective.mi = 3000;
  const RegistrationResult b =
      RegisterPrerejective(model, scene, features, prerejective, IcpOptions{});
  EXPECT_TRUE(b.X_CM.matrix().allFinite());
  for (const RegistrationResult* r : {&a, &b}) {
    if (r->status == RegistrationStatus::kOk) {
      EXPECT_GE(r->fitness, paper.min_fitness);
    }
  }
}

TEST_F(RegistrationTest, TooFewPointsIsAResult) {
  const ObjectModel& object = *library_->Find("can");
  const ModelFeatures model = Model(object);
  PointCloud tiny;
  tiny.points = {{0, 0, 0.5}, {0.01, 0, 0.5}};
  tiny.normals = {{0, 0, -1}, {0, 0, -1}};
  const std::vector<FpfhDescriptor> features(2, FpfhDescriptor::Zero());
  EXPECT_EQ(RegisterFpfhRansac(model, tiny, features, {}, {}).status,
            RegistrationStatus::kTooFewPoints);
}

}  // namespace
}  // namespace meshgrasp
