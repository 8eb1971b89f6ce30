#include "perception/registration/registration.h"

#include <gtest/gtest.h>

#include <vector>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// Points on a wavy 6 cm patch at 5 mm pitch, with normals, as a segment cloud.
PointCloud WavyPatch() {
  PointCloud cloud;
  for (int i = 0; i < 13; ++i) {
    for (int j = 0; j < 13; ++j) {
      const double x = 0.005 * i, y = 0.005 * j;
      cloud.points.emplace_back(x, y, 0.6 + 0.01 * std::sin(60.0 * x) * std::cos(50.0 * y));
      cloud.normals.emplace_back(0.0, 0.0, -1.0);
    }
  }
  return cloud;
}

TEST(RegistrationTest, StatusNames) {
  EXPECT_STREQ(ToString(RegistrationStatus::kOk), "ok");
  EXPECT_STREQ(ToString(RegistrationStatus::kNeedsNewViewpoint), "needs_new_viewpoint");
  EXPECT_STREQ(ToString(RegistrationStatus::kTooFewPoints), "too_few_points");
  EXPECT_STREQ(ToString(RegistrationStatus::kDiverged), "diverged");
}

TEST(RegistrationTest, SceneAtEveryPointPairsFeaturesWithPoints) {
  const PointCloud cloud = WavyPatch();
  const SceneFeatures scene =
      SceneAtEveryPoint(cloud, std::vector<FpfhDescriptor>(cloud.size(), FpfhDescriptor::Ones()));
  EXPECT_EQ(scene.points, EveryPoint(static_cast<int>(cloud.size())));
  EXPECT_FALSE(scene.thinned());
  EXPECT_THROW(SceneAtEveryPoint(cloud, {}), InputError);
}

// Features at a subset are the whole cloud's ComputeFpfhAt at those points, one per point and in
// their order; at every point, exact FPFH (ComputeFpfh).
TEST(RegistrationTest, ComputeSceneFeaturesDescribesTheRegistrationPoints) {
  const FpfhOptions fpfh;
  SceneFeatures scene;
  scene.cloud = WavyPatch();
  const std::vector<int> some = {3, 40, 84, 150};
  ComputeSceneFeatures(&scene, fpfh, some);
  EXPECT_EQ(scene.points, some);
  EXPECT_TRUE(scene.thinned());
  const std::vector<FpfhDescriptor> at = ComputeFpfhAt(scene.cloud, fpfh, &some);
  ASSERT_EQ(scene.features.size(), some.size());
  for (size_t k = 0; k < some.size(); ++k) EXPECT_EQ(scene.features[k], at[some[k]]) << k;

  const int size = static_cast<int>(scene.cloud.size());
  ComputeSceneFeatures(&scene, fpfh, EveryPoint(size));
  EXPECT_FALSE(scene.thinned());
  EXPECT_EQ(scene.features, ComputeFpfh(scene.cloud, fpfh));
}

TEST(RegistrationTest, InputCheckReportsTooFewPoints) {
  ModelFeatures model;
  model.cloud = WavyPatch();
  model.features.assign(model.cloud.size(), FpfhDescriptor::Zero());
  SceneFeatures scene;
  scene.cloud = WavyPatch();
  scene.points = {0, 1};  // two registration points fix no transform
  scene.features.assign(2, FpfhDescriptor::Zero());
  RegistrationResult result;
  result.status = RegistrationStatus::kOk;
  EXPECT_FALSE(CheckRegistrationInputs(model, scene, &result));
  EXPECT_EQ(result.status, RegistrationStatus::kTooFewPoints);
  scene.points = {0, 1, 2};
  scene.features.assign(3, FpfhDescriptor::Zero());
  EXPECT_TRUE(CheckRegistrationInputs(model, scene, &result));
  scene.features.pop_back();  // a feature short: the caller's preparation is broken
  EXPECT_THROW(CheckRegistrationInputs(model, scene, &result), InternalError);
}

}  // namespace
}  // namespace meshgrasp
