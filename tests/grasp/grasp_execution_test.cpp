// A grasp executed on the true pose: every object is lifted by contact and friction alone.
#include "grasp/grasp_execution.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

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
    static sim::CollisionGeometryCache geometry;  // every scenario's objects, built once
    s.world = std::make_unique<sim::PhysicsWorld>(s.scene.table, sim::PhysicsOptions{}, &geometry);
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
      const GraspPlan plan = PlanGrasp(object, s.settled.X_WO[0], scene, gripper.geometry, planner);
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

}  // namespace
}  // namespace meshgrasp::grasp
