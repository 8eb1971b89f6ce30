#include "perception/registration/alignment_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace meshgrasp {
namespace {

// A model of points on a 1 cm grid in the plane z = 0 of M.
PointCloud GridModel() {
  PointCloud model;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) model.points.emplace_back(0.01 * i, 0.01 * j, 0.0);
  }
  return model;
}

Eigen::Isometry3d Translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = t;
  return X;
}

// Scene points at known distances from the posed model: fitness and RMSE by hand.
TEST(AlignmentScoreTest, FitnessAndRmseCountTheSceneSide) {
  const PointCloud model = GridModel();
  const Eigen::Isometry3d X_CM = Translation({0.1, -0.2, 0.6});
  PointCloud scene;
  // Two points 3 mm and 4 mm above model points (inliers at 5 mm), one 8 mm above (an outlier),
  // one far away, one non-finite (not scored).
  scene.points.push_back(X_CM * Eigen::Vector3d(0.02, 0.03, 0.003));
  scene.points.push_back(X_CM * Eigen::Vector3d(0.05, 0.05, 0.004));
  scene.points.push_back(X_CM * Eigen::Vector3d(0.05, 0.05, 0.008));
  scene.points.push_back(X_CM * Eigen::Vector3d(1.0, 1.0, 1.0));
  scene.points.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.6);
  const AlignmentScore score = ScoreAlignment(CloudKdTree(model), scene, X_CM, 0.005);
  EXPECT_EQ(score.scored_points, 4);
  EXPECT_EQ(score.inliers, 2);
  EXPECT_DOUBLE_EQ(score.fitness, 0.5);
  // The tree holds float coordinates: 1e-6 m covers their rounding at 0.6 m.
  EXPECT_NEAR(score.inlier_rmse_m, std::sqrt((0.003 * 0.003 + 0.004 * 0.004) / 2.0), 1e-6);

  double fitness = 0.0, rmse = 0.0;
  ScoreAlignment(model, scene, X_CM, 0.005, &fitness, &rmse);
  EXPECT_EQ(fitness, score.fitness);
  EXPECT_EQ(rmse, score.inlier_rmse_m);
}

TEST(AlignmentScoreTest, NoInliersNoPoseAndNoSceneScoreZero) {
  const PointCloud model = GridModel();
  PointCloud scene;
  scene.points.emplace_back(0.0, 0.0, 0.5);
  const AlignmentScore far =
      ScoreAlignment(CloudKdTree(model), scene, Eigen::Isometry3d::Identity(), 0.005);
  EXPECT_EQ(far.scored_points, 1);
  EXPECT_EQ(far.fitness, 0.0);
  EXPECT_EQ(far.inlier_rmse_m, 0.0);
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  const AlignmentScore none = ScoreAlignment(CloudKdTree(model), scene, nan_pose, 0.005);
  EXPECT_EQ(none.scored_points, 0);
  EXPECT_EQ(none.fitness, 0.0);
  EXPECT_EQ(ScoreAlignment(CloudKdTree(model), PointCloud{}, Eigen::Isometry3d::Identity(), 0.005)
                .fitness,
            0.0);
}

}  // namespace
}  // namespace meshgrasp
