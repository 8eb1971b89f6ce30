#include "perception/registration/rigid_transform.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "tests/support/registration_views.h"

namespace meshgrasp {
namespace {

using testing::MakePose;

TEST(RigidTransformTest, UmeyamaRecoversAnExactTransform) {
  Random random(7);
  std::vector<Eigen::Vector3d> from;
  for (int i = 0; i < 50; ++i) {
    from.emplace_back(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                      random.Uniform(-0.1, 0.1));
  }
  const Eigen::Isometry3d X = MakePose(2.0, {0.3, -1.0, 0.2}, {0.1, 0.5, -0.2});
  std::vector<Eigen::Vector3d> to;
  for (const Eigen::Vector3d& p : from) to.push_back(X * p);
  const Eigen::Isometry3d estimate = EstimateRigidTransform(from, to);
  // Exact data: only rounding separates the two (1e-12 is ~1e4 double epsilons at 0.1 m).
  EXPECT_TRUE(estimate.matrix().isApprox(X.matrix(), 1e-12));
  EXPECT_NEAR(estimate.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(IsFinite(estimate));
}

// A mirror image is no rigid motion: the estimate stays a rotation (Umeyama's reflection case).
TEST(RigidTransformTest, MirroredPointsStillGiveARotation) {
  const std::vector<Eigen::Vector3d> from = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
  std::vector<Eigen::Vector3d> to;
  for (const Eigen::Vector3d& p : from) to.emplace_back(-p.x(), p.y(), p.z());
  EXPECT_NEAR(EstimateRigidTransform(from, to).linear().determinant(), 1.0, 1e-12);
}

TEST(RigidTransformTest, BadPairsAreInputErrors) {
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  EXPECT_THROW(EstimateRigidTransform(three, {}), InputError);
  EXPECT_THROW(EstimateRigidTransform({three[0], three[1]}, {three[0], three[1]}), InputError);
  std::vector<Eigen::Vector3d> with_nan = three;
  with_nan[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(EstimateRigidTransform(three, with_nan), InputError);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(IsFinite(X));
  X.matrix()(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(IsFinite(X));
}

}  // namespace
}  // namespace meshgrasp
