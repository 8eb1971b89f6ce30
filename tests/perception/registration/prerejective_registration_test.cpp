// PCL's SampleConsensusPrerejective then classic ICP (RegisterPrerejective).
#include "perception/registration/prerejective_registration.h"

#include <gtest/gtest.h>

#include <string>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "perception/transfer/pose_error.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::ErrorPoints;
using testing::MakeModelFeatures;
using testing::PartialView;
using testing::RandomPose;
using testing::ViewWithFeatures;

// On noisy partial views of the bottle (1 mm noise, 5 mm voxels) the pose comes out to within
// one voxel of position and 0.02 rad of the axis (its symmetry leaves the turn about the axis
// free, which ComputePoseError forgives): far tighter than a fit that is flipped or lies across
// the bottle, far looser than ICP's settling on the noise.
TEST(PrerejectiveRegistrationTest, RecoversTheBottlesAxisAndPosition) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const ObjectModel& object = *library.Find("bottle");
  const ModelFeatures model = MakeModelFeatures(object);
  PrerejectiveOptions options;
  options.max_iterations = 3000;  // PCL runs them all: fewer keep the test short
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d X_CM = RandomPose(8 + k);
    const SceneFeatures scene = ViewWithFeatures(PartialView(object, X_CM, 9 + k));
    const RegistrationResult result = RegisterPrerejective(model, scene, options, IcpOptions{}, k);
    ASSERT_EQ(result.status, RegistrationStatus::kOk) << "view " << k;
    const PoseError error = ComputePoseError(object, ErrorPoints(object), result.X_CM, X_CM);
    EXPECT_LT(error.rotation_rad, 0.02) << "view " << k;
    EXPECT_LT(error.translation_m, 0.005) << "view " << k;
    EXPECT_GE(result.fitness, options.min_fitness);
    EXPECT_EQ(result.ransac_iterations, options.max_iterations);
    EXPECT_EQ(result.correspondences, static_cast<int>(scene.points.size()));
    EXPECT_EQ(result.score, 0.0);  // no judge of its own
  }
}

// The target is the scene's registration points: a thinned scene is read as thinned.
TEST(PrerejectiveRegistrationTest, ReadsTheRegistrationPoints) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const ObjectModel& object = *library.Find("can");
  const ModelFeatures model = MakeModelFeatures(object);
  SceneFeatures scene;
  scene.cloud = PartialView(object, RandomPose(20), 21);
  std::vector<int> every_other;
  for (int i = 0; i < static_cast<int>(scene.cloud.size()); i += 2) every_other.push_back(i);
  ComputeSceneFeatures(&scene, FpfhOptions{}, every_other);
  PrerejectiveOptions options;
  options.max_iterations = 200;
  const RegistrationResult result = RegisterPrerejective(model, scene, options, IcpOptions{}, 0);
  EXPECT_EQ(result.correspondences, static_cast<int>(every_other.size()));
  EXPECT_EQ(result.ransac_iterations, 200);
}

TEST(PrerejectiveOptionsTest, ValidateNamesTheField) {
  EXPECT_NO_THROW(PrerejectiveOptions().Validate());
  const auto field_of = [](const PrerejectiveOptions& options) -> std::string {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return error.field();
    }
    return "";
  };
  PrerejectiveOptions bad;
  bad.max_iterations = 0;
  EXPECT_EQ(field_of(bad), "PrerejectiveOptions.max_iterations");
  bad = PrerejectiveOptions();
  bad.similarity_threshold = 0.0;
  EXPECT_EQ(field_of(bad), "PrerejectiveOptions.similarity_threshold");
  bad = PrerejectiveOptions();
  bad.correspondence_randomness = 0;
  EXPECT_EQ(field_of(bad), "PrerejectiveOptions.correspondence_randomness");
}

}  // namespace
}  // namespace meshgrasp
