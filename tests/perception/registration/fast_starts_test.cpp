#include "perception/registration/fast_starts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perception/model/mesh_primitives.h"
#include "perception/model/object_library.h"

namespace meshgrasp {
namespace {

TEST(TurnSetTest, ThirtyOneDistinctProperRotations) {
  const std::vector<Eigen::Matrix3d>& turns = TurnSet();
  ASSERT_EQ(turns.size(), 31u);
  int cube = 0;
  for (size_t a = 0; a < turns.size(); ++a) {
    const Eigen::Matrix3d& R = turns[a];
    EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12)) << a;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << a;
    EXPECT_FALSE(R.isIdentity(1e-6)) << a;
    for (size_t b = 0; b < a; ++b) EXPECT_GT((R - turns[b]).cwiseAbs().maxCoeff(), 1e-6);
    // A quarter-turn of the cube has entries 0 and +-1 only.
    cube += (R.array().abs() - R.array().abs().round()).abs().maxCoeff() < 1e-9;
  }
  EXPECT_EQ(cube, 23);  // and 8 eighth-turns about z, upright and upside down
}

// An asymmetric model (a box and a block beside it) and a scene that is the model posed, so that
// the model and scene centroids and the probe are known.
class FastStartsTest : public ::testing::Test {
 protected:
  FastStartsTest() {
    LabelledMesh mesh = GridBox({0.08, 0.05, 0.12}, {0.0, 0.0, 0.06}, 0.01);
    mesh.Append(GridBox({0.02, 0.02, 0.05}, {0.07, 0.0, 0.08}, 0.01));
    model_.cloud = SampleModelCloud(mesh.mesh, CloudOptions(), 20000, 5);
    model_.features.assign(model_.cloud.size(), FpfhDescriptor::Zero());
    X_true_.linear() =
        Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
    X_true_.translation() = Eigen::Vector3d(0.01, -0.02, 0.6);
    PointCloud cloud;
    for (size_t i = 0; i < model_.cloud.size(); ++i) {
      cloud.points.push_back(X_true_ * model_.cloud.points[i]);
      cloud.normals.push_back(X_true_.linear() * model_.cloud.normals[i]);
    }
    scene_ = SceneAtEveryPoint(cloud, model_.features);
  }

  ModelFeatures model_;
  SceneFeatures scene_;
  Eigen::Isometry3d X_true_ = Eigen::Isometry3d::Identity();
};

TEST_F(FastStartsTest, StartsInTheirOrder) {
  FastRansacOptions options;
  options.max_scene_points = 100000;  // every point: the centroids are known
  const FastProblem problem(model_, scene_, options, 0);
  SampledHypotheses sampled;
  sampled.top = {{{X_true_, 40}, 0.9}, {{Eigen::Isometry3d::Identity(), 20}, 0.5}};
  sampled.best = {X_true_, 40};
  const CentroidSphere sphere = ComputeCentroidSphere(model_.cloud);
  const StartSet starts = MakeStarts(problem, sampled, sphere);
  ASSERT_EQ(starts.first.size(), 5u);  // 2 classic, 2 point-to-plane, the centroid start
  EXPECT_EQ(starts.support, 40);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(starts.first[k].point_to_plane, k >= 2) << k;
    EXPECT_EQ(starts.first[k].hypothesis.also_inliers, k % 2 == 0 ? 40 : 20) << k;
  }
  const Start& centroid = starts.first[4];
  EXPECT_TRUE(centroid.point_to_plane);
  EXPECT_TRUE(centroid.hypothesis.X_CM.linear().isIdentity());
  // The model's centroid lands on the scene's (the posed model's centroid).
  EXPECT_TRUE(
      (centroid.hypothesis.X_CM * sphere.centroid).isApprox(X_true_ * sphere.centroid, 1e-9));
  // The deeper starts: along the ray from the camera, the last one a model radius further.
  ASSERT_EQ(starts.deeper.size(), 2u);
  const Eigen::Vector3d ray = (X_true_ * sphere.centroid).normalized();
  const Eigen::Vector3d last =
      starts.deeper[1].hypothesis.X_CM.translation() - centroid.hypothesis.X_CM.translation();
  EXPECT_TRUE(last.isApprox(sphere.radius_m * ray, 1e-9));
  EXPECT_TRUE((2.0 * (starts.deeper[0].hypothesis.X_CM.translation() -
                      centroid.hypothesis.X_CM.translation()))
                  .isApprox(last, 1e-9));

  options.point_to_plane_too = false;
  options.centroid_start = false;
  const StartSet fewer = MakeStarts(problem, sampled, sphere);
  EXPECT_EQ(fewer.first.size(), 2u);
  EXPECT_TRUE(fewer.deeper.empty());
  SampledHypotheses nothing;  // no hypothesis: the starts still carry 3 also-inliers
  EXPECT_EQ(MakeStarts(problem, nothing, sphere).support, 3);
}

// A few point-to-point steps on the probe pull a start 4 mm off back onto the scene.
TEST_F(FastStartsTest, SettlingPullsATranslationIn) {
  const FastRansacOptions options;
  const FastProblem problem(model_, scene_, options, 0);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  Eigen::Isometry3d off = X_true_;
  off.translation() += Eigen::Vector3d(0.004, -0.002, 0.0);
  const Eigen::Isometry3d settled = SettleOnProbe(problem, judge, off);
  const double before = (off.translation() - X_true_.translation()).norm();
  const double after = (settled.translation() - X_true_.translation()).norm();
  EXPECT_LT(after, 0.25 * before);  // nearest-point pairs: each step closes most of the gap
  FastRansacOptions no_steps = options;
  no_steps.turn_settle_steps = 0;
  const FastProblem unsettled(model_, scene_, no_steps, 0);
  EXPECT_TRUE(SettleOnProbe(unsettled, judge, off).isApprox(off, 0.0));
}

// The winner found turned by one of the turns: its turns include the right pose, which the
// judge ranks first.
TEST_F(FastStartsTest, TheRightTurnRanksFirst) {
  const FastRansacOptions options;
  const FastProblem problem(model_, scene_, options, 0);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  const Eigen::Vector3d centroid = ComputeCentroidSphere(model_.cloud).centroid;
  // The true pose turned a half-turn about the model's z through its centroid.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = centroid - T.linear() * centroid;
  const std::vector<Start> turned =
      TurnedStarts(problem, judge, X_true_ * T, centroid, /*support=*/7);
  ASSERT_EQ(turned.size(), static_cast<size_t>(options.turned_hypotheses));
  for (const Start& start : turned) {
    EXPECT_EQ(start.hypothesis.also_inliers, 7);
    EXPECT_EQ(start.point_to_plane, options.point_to_plane_too);
  }
  const Eigen::Isometry3d& best = turned.front().hypothesis.X_CM;
  EXPECT_LT(Eigen::AngleAxisd(best.linear().transpose() * X_true_.linear()).angle(), 1e-6);
  EXPECT_LT((best.translation() - X_true_.translation()).norm(), 1e-3);
}

// The turns a shape maps onto itself are its symmetries: a can's about its axis and end for end,
// a box's half turn about its long axis; not a cup's (its handle moves), nor a box's quarter
// turn (its sides differ).
TEST(MapsModelOntoItselfTest, TheShapesOwnSymmetriesOnly) {
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  const auto maps = [&](const char* name, const Eigen::Matrix3d& R, bool dense) {
    const ObjectModel& object = *library.Find(name);
    ModelFeatures model;
    model.cloud = SampleModelCloud(object.mesh, CloudOptions(), 20000, 5);
    model.features.assign(model.cloud.size(), FpfhDescriptor::Zero());
    if (dense) model.surface = SampleModelSurface(object.mesh, SurfacePolishOptions(), 3);
    const SceneFeatures scene = SceneAtEveryPoint(model.cloud, model.features);
    const FastProblem problem(model, scene, FastRansacOptions(), 0);
    const Eigen::Vector3d c = ComputeCentroidSphere(model.cloud).centroid;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = c - R * c;
    return MapsModelOntoItself(problem, T);
  };
  const auto about = [](double angle, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  };
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), z = Eigen::Vector3d::UnitZ();
  for (bool dense : {true, false}) {
    SCOPED_TRACE(dense ? "on the surface" : "on the model cloud");
    EXPECT_TRUE(maps("can", about(M_PI / 4, z), dense));
    EXPECT_TRUE(maps("can", about(M_PI, x), dense));
    EXPECT_FALSE(maps("cup", about(M_PI / 4, z), dense));
    EXPECT_FALSE(maps("cup", about(M_PI, x), dense));
    EXPECT_TRUE(maps("box", about(M_PI, z), dense));
    EXPECT_FALSE(maps("box", about(M_PI / 2, z), dense));
    EXPECT_FALSE(maps("teapot", about(M_PI, z), dense));
  }
}

}  // namespace
}  // namespace meshgrasp
