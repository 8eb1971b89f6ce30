// The paper's Algorithm 2 exactly as written (RegisterPaperRansac).
#include "perception/registration/paper_ransac.h"

#include <gtest/gtest.h>

#include <string>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/object_library.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::RandomPose;
using testing::RotationErrorRad;
using testing::TranslationErrorM;

// A clean view of the teapot (no symmetry, so one pose is right): every point of its model cloud,
// posed, without noise, the FPFH computed anew on the posed cloud. At 1 cm voxels (normal and
// feature radii scaled with the voxel from the defaults' 3 and 5 voxels) the cloud is small
// enough for Algorithm 2's random subsets to draw many true correspondences.
class PaperRansacTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const ObjectLibrary library = LoadDefaultObjectLibrary();
    CloudOptions cloud;
    cloud.voxel_size_m = 0.01;
    cloud.normal_radius_m = 0.03;
    fpfh_.feature_radius_m = 0.05;
    model_ = new ModelFeatures;
    model_->cloud = SampleModelCloud(library.Find("teapot")->mesh, cloud, 20000, 1);
    model_->features = ComputeFpfh(model_->cloud, fpfh_);
  }
  static void TearDownTestSuite() { delete model_; }

  static SceneFeatures CleanView(const Eigen::Isometry3d& X_CM) {
    PointCloud view;
    for (size_t i = 0; i < model_->cloud.size(); ++i) {
      view.points.push_back(X_CM * model_->cloud.points[i]);
      view.normals.push_back(X_CM.linear() * model_->cloud.normals[i]);
    }
    return SceneAtEveryPoint(view, ComputeFpfh(view, fpfh_));
  }

  // Algorithm 2 on the clean view: subsets of 300 of the cloud's points, and pairs only between
  // near-identical descriptors (sim 0.99). The paper counts also-inliers among the points of mrs
  // that found no pair, and at the default sim (0.7) nearly every point finds one on a smooth
  // object, which leaves none to count.
  static PaperRansacOptions CleanViewOptions() {
    PaperRansacOptions options;
    options.subset_size = 300;
    options.sim = 0.99;
    options.mi = 1000;
    return options;
  }

  static ModelFeatures* model_;
  static FpfhOptions fpfh_;
};
ModelFeatures* PaperRansacTest::model_ = nullptr;
FpfhOptions PaperRansacTest::fpfh_;

// The scene is the model's own cloud moved, so the right fit is exact up to PCL's float ICP and
// its convergence test: 0.01 rad and 1 mm are far below what one voxel (1 cm) of a wrong
// correspondence would leave, and far above float rounding at 0.8 m.
TEST_F(PaperRansacTest, RecoversTheTeapotsPoseOnACleanView) {
  const PaperRansacOptions options = CleanViewOptions();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d X_CM = RandomPose(100 + k);
    const RegistrationResult result =
        RegisterPaperRansac(*model_, CleanView(X_CM), options, IcpOptions{}, k);
    ASSERT_EQ(result.status, RegistrationStatus::kOk) << "view " << k;
    EXPECT_LT(RotationErrorRad(result.X_CM, X_CM), 0.01) << "view " << k;
    EXPECT_LT(TranslationErrorM(result.X_CM, X_CM), 0.001) << "view " << k;
    EXPECT_GT(result.fitness, 0.99) << "view " << k;  // every scene point on the model
    EXPECT_GE(result.ransac_iterations, 1);
    EXPECT_LE(result.ransac_iterations, options.mi);
    EXPECT_EQ(result.correspondences, 0);  // pairs are drawn anew in each iteration
    EXPECT_EQ(result.score, 0.0);          // Algorithm 2 has no judge of its own
  }
}

// Algorithm 2 stops at the first iteration with more than `an` also-inliers: with an = 3, long
// before mi, and the same seed gives the same iterations and pose.
TEST_F(PaperRansacTest, StopsAtTheAcceptableNumber) {
  PaperRansacOptions options = CleanViewOptions();
  options.an = 3;
  const SceneFeatures scene = CleanView(RandomPose(100));
  const RegistrationResult a = RegisterPaperRansac(*model_, scene, options, IcpOptions{}, 4);
  const RegistrationResult b = RegisterPaperRansac(*model_, scene, options, IcpOptions{}, 4);
  EXPECT_LT(a.ransac_iterations, options.mi);
  EXPECT_EQ(a.ransac_iterations, b.ransac_iterations);
  EXPECT_TRUE(a.X_CM.isApprox(b.X_CM, 0.0));
}

TEST(PaperRansacNoiseTest, PureNoiseNeedsANewViewpoint) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const ModelFeatures model = testing::MakeModelFeatures(*library.Find("can"));
  const PointCloud cloud = testing::NoiseCloud(77);
  ASSERT_GT(cloud.size(), 30u);
  PaperRansacOptions options;
  options.mi = 2000;
  const RegistrationResult result =
      RegisterPaperRansac(model, testing::ViewWithFeatures(cloud), options, IcpOptions{}, 0);
  EXPECT_EQ(result.status, RegistrationStatus::kNeedsNewViewpoint) << ToString(result.status);
  EXPECT_LE(result.ransac_iterations, options.mi);
}

TEST(PaperRansacOptionsTest, ValidateNamesTheField) {
  EXPECT_NO_THROW(PaperRansacOptions().Validate());
  const auto field_of = [](const PaperRansacOptions& options) -> std::string {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return error.field();
    }
    return "";
  };
  PaperRansacOptions bad;
  bad.sim = 1.0;
  EXPECT_EQ(field_of(bad), "PaperRansacOptions.sim");
  bad = PaperRansacOptions();
  bad.mi = 0;
  EXPECT_EQ(field_of(bad), "PaperRansacOptions.mi");
  bad = PaperRansacOptions();
  bad.an = -1;
  EXPECT_EQ(field_of(bad), "PaperRansacOptions.an");
  bad = PaperRansacOptions();
  bad.min_fitness = 1.5;
  EXPECT_EQ(field_of(bad), "PaperRansacOptions.min_fitness");
}

}  // namespace
}  // namespace meshgrasp
