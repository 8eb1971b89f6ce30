// The gripper on the true pose: every object is lifted by contact and friction alone, closing on
// air is a miss, and the fingers stay centred on the hand.
#include "grasp/grasp_execution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "perception/model/object_library.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::grasp {
namespace {

class GraspExecutionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }

  struct Settled {
    sim::SceneDescription scene;
    std::unique_ptr<sim::PhysicsWorld> world;
    sim::SettledScene settled;
  };
  static Settled Settle(const std::string& object, std::uint64_t seed, bool lying) {
    sim::SceneRandomization randomization;
    randomization.objects = {object};
    randomization.allow_lying = lying;
    Settled s;
    s.scene = sim::RandomScene(*library_, randomization,
                               sim::LoadCameraPreset(sim::kDefaultCameraPreset), seed);
    s.world = std::make_unique<sim::PhysicsWorld>(s.scene.table, sim::PhysicsOptions{});
    s.settled = sim::SettleSceneInto(s.scene, *library_, s.world.get());
    return s;
  }

  static ObjectLibrary* library_;
};
ObjectLibrary* GraspExecutionTest::library_ = nullptr;

TEST_F(GraspExecutionTest, TruePoseGraspLiftsEveryObject) {
  GripperOptions gripper;
  GraspPlannerOptions planner;
  for (const ObjectModel& object : library_->objects()) {
    int successes = 0;
    const int trials = 4;
    for (int k = 0; k < trials; ++k) {
      Settled s = Settle(object.name, 300 + k, k % 2 == 1);
      GraspScene scene;
      scene.table_top_z_m = s.scene.table.top_z_m;
      scene.camera_position_W = s.settled.X_WC.translation();
      const GraspPlan plan = PlanGrasp(object, s.settled.X_WO[0], scene, gripper.geometry,
                                       gripper.palm_depth_m, planner);
      ASSERT_NE(plan.best(), nullptr) << object.name << " seed " << 300 + k;
      const GraspAttempt attempt = ExecuteGrasp(
          s.world.get(), 0, *plan.best(), planner.pregrasp_distance_m, gripper, GraspMotion{});
      std::printf("[ figures  ] %-7s seed %d %-12s %s rise %.3f m grip %.1f N %s\n",
                  object.name.c_str(), 300 + k, plan.best()->name.c_str(),
                  attempt.success ? "lifted" : ToString(attempt.failure), attempt.rise_m,
                  attempt.grip_force_n, attempt.approach_detail.c_str());
      successes += attempt.success;
    }
    EXPECT_GE(successes, trials - 1) << object.name;
  }
}

// A can lying on the table at any turn about its axis (which no estimate can tell) still gets a
// grasp from nearly straight above: the planner tries each frame turned by the can's symmetry.
// Without those turns (symmetry_steps = 1) the annotated body frames, 45 degrees apart, leave
// turns where the best approach is over 10 degrees off vertical or infeasible.
TEST_F(GraspExecutionTest, PlannerTriesTheSymmetricTurnsOfEachFrame) {
  const ObjectModel& can = *library_->Find("can");
  double radius = 0.0;
  for (const Eigen::Vector3d& v : can.mesh.vertices_O)
    radius = std::max(radius, v.head<2>().norm());
  GripperOptions gripper;
  GraspScene scene;
  scene.table_top_z_m = 0.0;
  scene.camera_position_W = Eigen::Vector3d(0.0, 0.05, 0.8);  // above: no side preferred
  const auto worst_offset_deg = [&](int symmetry_steps) {
    GraspPlannerOptions planner;
    planner.symmetry_steps = symmetry_steps;
    double worst = 0.0;
    for (int degrees = 0; degrees < 360; degrees += 7) {
      Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
      X_WO.linear() = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()))
                          .toRotationMatrix();
      X_WO.translation() = Eigen::Vector3d(0.0, 0.05, radius);
      const GraspPlan plan =
          PlanGrasp(can, X_WO, scene, gripper.geometry, gripper.palm_depth_m, planner);
      if (plan.best() == nullptr) return 180.0;
      const double down = -plan.best()->X_WG.linear().col(2).z();
      worst = std::max(worst, std::acos(std::clamp(down, -1.0, 1.0)) * 180.0 / M_PI);
    }
    return worst;
  };
  const double with_turns = worst_offset_deg(GraspPlannerOptions{}.symmetry_steps);
  const double without = worst_offset_deg(1);
  std::printf(
      "[ figures  ] lying can, worst approach off vertical: %.1f deg with the symmetric "
      "turns, %.1f without\n",
      with_turns, without);
  EXPECT_LT(with_turns, 8.0);
  EXPECT_GT(without, 10.0);
}

TEST_F(GraspExecutionTest, ClosingOnAirIsAMissAndTheFingersStayCentred) {
  Settled s = Settle("can", 11, false);
  GraspCandidate candidate;
  candidate.X_WG = Eigen::Isometry3d::Identity();
  candidate.X_WG.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  candidate.X_WG.translation() = s.settled.X_WO[0].translation() + Eigen::Vector3d(0.3, 0, 0.2);
  candidate.opening_m = 0.06;
  const double z0 = s.settled.X_WO[0].translation().z();
  const GraspAttempt attempt =
      ExecuteGrasp(s.world.get(), 0, candidate, GraspPlannerOptions{}.pregrasp_distance_m,
                   GripperOptions{}, GraspMotion{});
  EXPECT_FALSE(attempt.success);
  EXPECT_EQ(attempt.failure, GraspFailure::kMissed);
  EXPECT_FALSE(attempt.held_after_close);
  EXPECT_LT(attempt.opening_after_close_m, 0.002);
  EXPECT_NEAR(s.world->Pose(0).translation().z(), z0, 0.002) << "the can was not touched";
}

}  // namespace
}  // namespace meshgrasp::grasp
