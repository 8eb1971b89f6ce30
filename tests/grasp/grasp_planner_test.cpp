// Grasp choice on a posed model: each annotated frame is also tried as the object's symmetry turns
// it, so a lying can at any turn about its axis still gets a grasp from nearly straight above.
#include "grasp/grasp_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "perception/model/object_library.h"

namespace meshgrasp::grasp {
namespace {

// A can lying on the table at any turn about its axis (which no estimate can tell) still gets a
// grasp from nearly straight above: the planner tries each frame turned by the can's symmetry.
// Without those turns (symmetry_steps = 1) the annotated body frames, 45 degrees apart, leave
// turns where the best approach is over 10 degrees off vertical or infeasible.
TEST(GraspPlannerTest, PlannerTriesTheSymmetricTurnsOfEachFrame) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const ObjectModel& can = *library.Find("can");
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
      const GraspPlan plan = PlanGrasp(can, X_WO, scene, gripper.geometry, planner);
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

}  // namespace
}  // namespace meshgrasp::grasp
