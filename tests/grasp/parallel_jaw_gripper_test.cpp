// The simulated gripper: its servo holds the hand where it is told, the coupled fingers close on
// air to nothing and open to the stroke, and closing on air beside an object is a miss that
// leaves the object where it was.
#include "grasp/parallel_jaw_gripper.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grasp/grasp_execution.h"
#include "perception/model/object_library.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::grasp {
namespace {

// A grasp frame G looking straight down (its z, the approach, along -z of the world).
Eigen::Isometry3d DownwardsAt(const Eigen::Vector3d& p_W) {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WG.translation() = p_W;
  return X_WG;
}

// Steps the gripper for `seconds` of simulated time.
void StepFor(ParallelJawGripper* gripper, const sim::PhysicsWorld& world, double seconds) {
  const int steps = static_cast<int>(std::ceil(seconds / world.options().time_step_s));
  for (int i = 0; i < steps; ++i) gripper->Step();
}

// In free space the servo keeps the hand at its target and the fingers travel their stroke: the
// pads meet when closing and part to max_opening_m when opening. Tolerances: 2 mm of hand drift
// and of opening, well under a pad's width, and far from the 60 mm the fingers travel.
TEST(ParallelJawGripperTest, FingersTravelTheirStrokeAndTheHandHoldsItsPose) {
  sim::CollisionGeometryCache geometry;
  sim::PhysicsWorld world(sim::TableDescription{}, sim::PhysicsOptions{}, &geometry);
  const GripperOptions options;
  const Eigen::Isometry3d X_WG = DownwardsAt(Eigen::Vector3d(0.0, 0.0, 0.3));
  ParallelJawGripper gripper(&world, X_WG, 0.06, options);
  gripper.SetHandTarget(X_WG);
  gripper.Step();  // Bullet reports a slider's position from its last solve
  EXPECT_NEAR(gripper.Opening(), 0.06, 0.002);

  gripper.SetFingerCommand(-1.0);
  StepFor(&gripper, world, 1.5);
  EXPECT_LT(gripper.Opening(), 0.002) << "closing on air: the pads meet";
  EXPECT_LT((gripper.HandPose().translation() - X_WG.translation()).norm(), 0.002);
  EXPECT_FALSE(gripper.contacts().gripper_touches_table);

  gripper.SetFingerCommand(1.0);
  StepFor(&gripper, world, 2.0);
  EXPECT_NEAR(gripper.Opening(), options.geometry.max_opening_m, 0.002);
  EXPECT_LT(gripper.FingerSpeed(), 0.002) << "at the end of the stroke the fingers stop";
  EXPECT_LT((gripper.HandPose().translation() - X_WG.translation()).norm(), 0.002);
}

// A grasp that closes on air 30 cm beside a settled can: the fingers close fully, the attempt is
// a miss, and the can stays where it settled (within 2 mm).
TEST(ParallelJawGripperTest, ClosingOnAirBesideAnObjectIsAMissThatLeavesItAlone) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  sim::SceneRandomization randomization;
  randomization.objects = {"can"};
  randomization.allow_lying = false;
  const sim::SceneDescription scene = sim::RandomScene(
      library, randomization, sim::LoadCameraPreset(sim::kDefaultCameraPreset), 11);
  sim::CollisionGeometryCache geometry;
  sim::PhysicsWorld world(scene.table, sim::PhysicsOptions{}, &geometry);
  const sim::SettledScene settled = sim::SettleSceneInto(scene, library, &world);
  GraspCandidate candidate;
  candidate.X_WG = DownwardsAt(settled.X_WO[0].translation() + Eigen::Vector3d(0.3, 0, 0.2));
  candidate.opening_m = 0.06;
  const double z0 = settled.X_WO[0].translation().z();
  const GraspAttempt attempt =
      ExecuteGrasp(&world, 0, candidate, GraspPlannerOptions{}.pregrasp_distance_m,
                   GripperOptions{}, GraspMotion{});
  EXPECT_FALSE(attempt.success);
  EXPECT_EQ(attempt.failure, GraspFailure::kMissed);
  EXPECT_FALSE(attempt.held_after_close);
  EXPECT_LT(attempt.opening_after_close_m, 0.002);
  EXPECT_NEAR(world.Pose(0).translation().z(), z0, 0.002) << "the can was not touched";
}

}  // namespace
}  // namespace meshgrasp::grasp
