#include "perception/transfer/pose_error.h"

#include <gtest/gtest.h>

#include "perception/model/mesh_primitives.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::MakePose;

ObjectModel Cylinder(Symmetry::Type type) {
  ObjectModel model;
  std::vector<ProfilePoint> profile{{0, 0}, {0.03, 0}, {0.03, 0.1}, {0, 0.1}};
  std::vector<int> labels{0, 0, 0};
  RefineProfile(0.01, &profile, &labels);
  model.mesh = RevolveProfile(profile, labels, 48).mesh;
  model.diameter_m = ComputeDiameter(model.mesh);
  model.symmetry.type = type;
  return model;
}

std::vector<Eigen::Vector3d> Points(const ObjectModel& model) {
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceUniform(model.mesh, 1500, 3)) points.push_back(s.p_O);
  return points;
}

TEST(PoseErrorTest, NoSymmetryHandComputed) {
  const ObjectModel model = Cylinder(Symmetry::Type::kNone);
  const Eigen::Isometry3d truth = MakePose(0.3, {1, 2, 3}, {0.1, 0.0, 0.6});
  const Eigen::Isometry3d estimate = truth * MakePose(0.1, Eigen::Vector3d::UnitX(), {0, 0, 0});
  const PoseError error = ComputePoseError(model, Points(model), estimate, truth);
  EXPECT_NEAR(error.rotation_rad, 0.1, 1e-9);
  EXPECT_NEAR(error.translation_m, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(ComputePoseError(model, Points(model), truth, truth).add_s_m, 0.0);
}

TEST(PoseErrorTest, ContinuousSymmetryIgnoresSpinAboutTheAxis) {
  const ObjectModel model = Cylinder(Symmetry::Type::kContinuous);
  const Eigen::Isometry3d truth = MakePose(0.7, {0, 1, 1}, {0.0, 0.1, 0.5});
  const Eigen::Isometry3d spun = truth * MakePose(1.9, Eigen::Vector3d::UnitZ(), {0, 0, 0});
  const PoseError error = ComputePoseError(model, Points(model), spun, truth);
  // acos near 1 turns 1e-16 of rounding into ~1e-8 rad.
  EXPECT_NEAR(error.rotation_rad, 0.0, 1e-6);
  EXPECT_NEAR(error.translation_m, 0.0, 1e-12);
  // ADD-S of a spun cylinder is the sampling gap only: 1500 samples on 0.0245 m^2 are 4 mm apart,
  // so the mean closest-sample distance stays under 3 mm.
  EXPECT_LT(error.add_s_m, 0.003);
  EXPECT_TRUE(error.add_s_pass);
  // Tilting the axis by 0.2 rad is seen.
  const Eigen::Isometry3d tilted = truth * MakePose(0.2, Eigen::Vector3d::UnitX(), {0, 0, 0});
  EXPECT_NEAR(ComputePoseError(model, Points(model), tilted, truth).rotation_rad, 0.2, 1e-9);
}

// A can is the same end for end (Symmetry::flip): an estimate upside down about its centre is
// no rotation error; without the flip it is a half turn. The strict criterion follows.
TEST(PoseErrorTest, FlipSymmetryTakesTheAxisEitherWay) {
  ObjectModel model = Cylinder(Symmetry::Type::kContinuous);
  model.symmetry.point_O = {0.0, 0.0, 0.05};  // the centre: the flip keeps it
  const Eigen::Isometry3d truth = MakePose(0.4, {1, 0, 1}, {0.0, 0.1, 0.7});
  // Upside down about the centre: a half turn about x through (0, 0, 0.05).
  Eigen::Isometry3d flip = MakePose(M_PI, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero());
  flip.translation() = model.symmetry.point_O - flip.linear() * model.symmetry.point_O;
  const Eigen::Isometry3d flipped = truth * flip;
  const PoseError plain = ComputePoseError(model, Points(model), flipped, truth);
  EXPECT_NEAR(plain.rotation_rad, M_PI, 1e-6);
  EXPECT_FALSE(plain.strict_pass);
  model.symmetry.flip = true;
  const PoseError either = ComputePoseError(model, Points(model), flipped, truth);
  EXPECT_NEAR(either.rotation_rad, 0.0, 1e-6);
  EXPECT_NEAR(either.translation_m, 0.0, 1e-9);
  EXPECT_TRUE(either.strict_pass);
  // 4 degrees and 9 mm pass the strict criterion; 6 degrees or 11 mm do not.
  const auto off = [&](double degrees, double mm) {
    return ComputePoseError(
        model, Points(model),
        truth * MakePose(degrees * M_PI / 180.0, Eigen::Vector3d::UnitX(), {0.0, 0.0, 0.0}) *
            MakePose(0.0, Eigen::Vector3d::UnitZ(), {mm / 1000.0, 0.0, 0.0}),
        truth);
  };
  EXPECT_TRUE(off(4.0, 9.0).strict_pass);
  EXPECT_FALSE(off(6.0, 0.0).strict_pass);
  EXPECT_FALSE(off(0.0, 11.0).strict_pass);
}

TEST(PoseErrorTest, DiscreteSymmetryAboutAPoint) {
  ObjectModel model;
  model.mesh = GridBox({0.06, 0.16, 0.21}, {0, 0, 0.105}, 0.01).mesh;
  model.diameter_m = ComputeDiameter(model.mesh);
  model.symmetry.type = Symmetry::Type::kDiscrete;
  model.symmetry.point_O = {0, 0, 0.105};
  model.symmetry.rotations.push_back(
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix());
  const Eigen::Isometry3d truth = MakePose(0.4, {1, 0, 1}, {0.0, 0.0, 0.7});
  // Half a turn about x through the box's centre: the same box.
  const Eigen::Isometry3d flipped = truth * MakePose(0, Eigen::Vector3d::UnitX(), {0, 0, 0.105}) *
                                    MakePose(M_PI, Eigen::Vector3d::UnitX(), {0, 0, 0}) *
                                    MakePose(0, Eigen::Vector3d::UnitX(), {0, 0, -0.105});
  const PoseError error = ComputePoseError(model, Points(model), flipped, truth);
  EXPECT_NEAR(error.rotation_rad, 0.0, 1e-9);
  EXPECT_NEAR(error.translation_m, 0.0, 1e-9);
}

TEST(PoseErrorTest, TranslationOnlyAddSBoundedByTheShift) {
  const ObjectModel model = Cylinder(Symmetry::Type::kNone);
  const Eigen::Isometry3d truth = MakePose(0.0, Eigen::Vector3d::UnitX(), {0, 0, 0.5});
  const Eigen::Isometry3d shifted = MakePose(0.0, Eigen::Vector3d::UnitX(), {0.01, 0, 0.5});
  const PoseError error = ComputePoseError(model, Points(model), shifted, truth);
  EXPECT_NEAR(error.translation_m, 0.01, 1e-12);
  EXPECT_LE(error.add_s_m, 0.01 + 1e-12);
  EXPECT_GT(error.add_s_m, 0.002);
  EXPECT_NEAR(error.add_s_relative, error.add_s_m / model.diameter_m, 1e-15);
}

}  // namespace
}  // namespace meshgrasp
