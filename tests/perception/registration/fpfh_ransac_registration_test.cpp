// The front of Algorithm 2: the variant chosen, the registration points it reads, the options of
// all three RANSAC registrations validated under their own names.
#include "perception/registration/fpfh_ransac_registration.h"

#include <gtest/gtest.h>

#include <string>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

TEST(RegistrationPointsTest, TheFastFormThinsAndThePaperReadsAll) {
  RansacOptions ransac;
  ransac.fast.max_scene_points = 300;
  ransac.seed = 11;
  EXPECT_EQ(RegistrationPoints(2000, ransac), FastRegistrationPoints(2000, ransac.fast, 11));
  EXPECT_EQ(RegistrationPoints(2000, ransac).size(), 300u);
  ransac.variant = RansacOptions::Variant::kPaper;
  EXPECT_EQ(RegistrationPoints(2000, ransac), EveryPoint(2000));  // Algorithm 2 draws from all
}

// RegisterFpfhRansac is the selected form with the options' seed, nothing more.
TEST(RegisterFpfhRansacTest, RunsTheSelectedForm) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const ObjectModel& object = *library.Find("box");
  const ModelFeatures model = testing::MakeModelFeatures(object);
  const SceneFeatures scene =
      testing::ViewWithFeatures(testing::PartialView(object, testing::RandomPose(3), 4));
  RansacOptions ransac;
  ransac.seed = 5;
  ransac.paper.mi = 50;  // the paper's form is slow and fails here anyway: a few iterations do
  const RegistrationResult fast = RegisterFpfhRansac(model, scene, ransac, IcpOptions{});
  const RegistrationResult fast_direct =
      RegisterFastRansac(model, scene, ransac.fast, IcpOptions{}, 5);
  EXPECT_TRUE(fast.X_CM.isApprox(fast_direct.X_CM, 0.0));
  EXPECT_EQ(fast.ransac_iterations, fast_direct.ransac_iterations);
  EXPECT_EQ(fast.score, fast_direct.score);
  EXPECT_GT(fast.correspondences, 0);  // the fast form's pairs

  ransac.variant = RansacOptions::Variant::kPaper;
  const RegistrationResult paper = RegisterFpfhRansac(model, scene, ransac, IcpOptions{});
  const RegistrationResult paper_direct =
      RegisterPaperRansac(model, scene, ransac.paper, IcpOptions{}, 5);
  EXPECT_TRUE(paper.X_CM.isApprox(paper_direct.X_CM, 0.0));
  EXPECT_EQ(paper.ransac_iterations, paper_direct.ransac_iterations);
  EXPECT_EQ(paper.correspondences, 0);  // pairs drawn anew each iteration
  EXPECT_EQ(paper.score, 0.0);          // no judge of its own
}

TEST(RansacOptionsTest, EachFormValidatesUnderItsOwnName) {
  EXPECT_NO_THROW(RansacOptions().Validate());
  const auto field_of = [](const RansacOptions& options) -> std::string {
    try {
      options.Validate();
    } catch (const InputError& error) {
      return error.field();
    }
    return "";
  };
  RansacOptions bad;
  bad.paper.subset_size = 2;
  EXPECT_EQ(field_of(bad), "PaperRansacOptions.subset_size");
  bad = RansacOptions();
  bad.fast.probe_points = 2;
  EXPECT_EQ(field_of(bad), "FastRansacOptions.probe_points");
  bad = RansacOptions();
  bad.prerejective.inlier_fraction = 2.0;
  EXPECT_EQ(field_of(bad), "PrerejectiveOptions.inlier_fraction");
  bad = RansacOptions();
  bad.variant = static_cast<RansacOptions::Variant>(7);
  EXPECT_EQ(field_of(bad), "RansacOptions.variant");
}

}  // namespace
}  // namespace meshgrasp
