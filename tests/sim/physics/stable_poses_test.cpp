// Stable poses (sim/physics/stable_poses.h): the quasi-static probabilities of boxes, and a
// face that cannot hold the centre of mass passing its share on.
#include "sim/physics/stable_poses.h"

#include <gtest/gtest.h>

#include "perception/model/mesh_primitives.h"
#include "sim/physics/mass_properties.h"

namespace meshgrasp::sim {
namespace {

TEST(StablePosesTest, BoxLandsOnItsLargeFacesMostOften) {
  // 60 x 160 x 210 mm: the quasi-static probabilities follow the faces' solid angles.
  const TriangleMesh box =
      GridBox(Eigen::Vector3d(0.06, 0.16, 0.21), Eigen::Vector3d(0.03, 0.08, 0.105), 0.02).mesh;
  const auto mass = ComputeMeshMassProperties(box);
  const std::vector<StablePose> poses = ComputeStablePoses(box, mass.p_OC, {0.0, 0.0});
  ASSERT_EQ(poses.size(), 6u);
  double sum = 0.0;
  for (const StablePose& pose : poses) sum += pose.probability;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  // The two large faces (normal +-x) first, then +-y, then the small ends +-z.
  EXPECT_GT(std::abs(poses[0].down_O.x()), 0.999);
  EXPECT_GT(std::abs(poses[1].down_O.x()), 0.999);
  EXPECT_GT(std::abs(poses[4].down_O.z()), 0.999);
  EXPECT_GT(poses[0].probability, 0.3);
  EXPECT_LT(poses[5].probability, 0.1);
}

TEST(StablePosesTest, CubeLandsOnEachFaceAlike) {
  const TriangleMesh cube =
      GridBox(Eigen::Vector3d::Constant(0.1), Eigen::Vector3d::Zero(), 0.05).mesh;
  const std::vector<StablePose> poses =
      ComputeStablePoses(cube, Eigen::Vector3d::Zero(), {0.0, 0.0});
  ASSERT_EQ(poses.size(), 6u);
  for (const StablePose& pose : poses) EXPECT_NEAR(pose.probability, 1.0 / 6.0, 1e-9);
}

TEST(StablePosesTest, AnUnstableFaceTipsOntoItsNeighbour) {
  // A leaning prism: its top is shifted 10 cm over a 4 cm base, so its centre of mass is beyond
  // the base's edge and the base cannot hold it; its share goes to the face it tips onto.
  TriangleMesh prism =
      GridBox(Eigen::Vector3d(0.04, 0.04, 0.1), Eigen::Vector3d(0.02, 0.02, 0.05), 0.02).mesh;
  for (Eigen::Vector3d& v : prism.vertices_O) v.x() += v.z();
  const auto mass = ComputeMeshMassProperties(prism);
  const std::vector<StablePose> poses = ComputeStablePoses(prism, mass.p_OC, {0.0, 0.0});
  double sum = 0.0;
  for (const StablePose& pose : poses) {
    sum += pose.probability;
    EXPECT_GT(pose.down_O.z(), -0.99) << "the base cannot hold it";
    EXPECT_LT(pose.down_O.z(), 0.99) << "nor the top";
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
}

TEST(StablePosesTest, RestingRotationPutsTheFaceDown) {
  const StablePose pose{Eigen::Vector3d(1, 0, 0), 0.5};
  EXPECT_TRUE((RestingRotation(pose) * pose.down_O).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

}  // namespace
}  // namespace meshgrasp::sim
