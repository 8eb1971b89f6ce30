#include "perception/registration/fast_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perception/core/random.h"

namespace meshgrasp {
namespace {

Eigen::Isometry3d Pose(double angle_rad, const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = t;
  return X;
}

TEST(TopHypothesesTest, KeepsTheBestDistinctOnes) {
  TopHypotheses top(2);
  top.Offer({Pose(0.0, {0, 0, 0.5}), 10}, 0.5);
  top.Offer({Pose(1.0, {0, 0, 0.5}), 11}, 0.7);     // turned 1 rad: distinct
  top.Offer({Pose(0.1, {0, 0.01, 0.5}), 12}, 0.6);  // within 0.2 rad and 2 cm of the first
  ASSERT_EQ(top.best().size(), 2u);
  EXPECT_EQ(top.best()[0].score, 0.7);
  EXPECT_EQ(top.best()[1].score, 0.6);  // the near one replaced the first, scoring higher
  EXPECT_EQ(top.best()[1].hypothesis.also_inliers, 12);
  top.Offer({Pose(0.05, {0, 0.005, 0.5}), 13}, 0.55);  // near again but lower: dropped
  EXPECT_EQ(top.best()[1].hypothesis.also_inliers, 12);
  top.Offer({Pose(0.0, {0.1, 0, 0.5}), 14}, 0.9);  // 10 cm away: distinct, the lowest goes
  ASSERT_EQ(top.best().size(), 2u);
  EXPECT_EQ(top.best()[0].hypothesis.also_inliers, 14);
  EXPECT_EQ(top.best()[1].hypothesis.also_inliers, 11);
}

// A scene that is a model of random points moved by a known pose, with each scene point carrying
// its model point's descriptor (a random histogram): every FPFH pair is right unless `wrong`
// scene points get another point's descriptor.
class FastSamplerTest : public ::testing::Test {
 protected:
  void Make(int wrong) {
    Random random(5);
    for (int i = 0; i < 300; ++i) {
      model_.cloud.points.emplace_back(random.Uniform(0.0, 0.1), random.Uniform(0.0, 0.1),
                                       random.Uniform(0.0, 0.1));
      model_.cloud.normals.emplace_back(0.0, 0.0, -1.0);  // facing the camera (for coverage)
      FpfhDescriptor f;
      for (int b = 0; b < 33; ++b) f[b] = static_cast<float>(random.Uniform());
      model_.features.push_back(f);
    }
    X_true_ = Pose(0.7, {0.02, -0.05, 0.6});
    PointCloud cloud;
    std::vector<FpfhDescriptor> features = model_.features;
    for (size_t i = 0; i < model_.cloud.size(); ++i) {
      cloud.points.push_back(X_true_ * model_.cloud.points[i]);
      cloud.normals.push_back(X_true_.linear() * model_.cloud.normals[i]);
    }
    // Scene point i gets the descriptor of model point (i + 150) % 300, 150 points apart in
    // the list and so anywhere in the cube.
    for (int i = 0; i < wrong; ++i) features[i] = model_.features[(i + 150) % 300];
    scene_ = SceneAtEveryPoint(cloud, features);
  }

  ModelFeatures model_;
  SceneFeatures scene_;
  Eigen::Isometry3d X_true_ = Eigen::Isometry3d::Identity();
};

// With every pair right, the first consistent sample is the pose and has more than `an`
// also-inliers: the sampler stops there.
TEST_F(FastSamplerTest, RightPairsGiveThePoseAtOnce) {
  Make(0);
  const FastRansacOptions options;
  const FastProblem problem(model_, scene_, options, 0);
  ASSERT_EQ(problem.pairs.size(), 300u);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  const SampledHypotheses sampled = SampleHypotheses(problem, judge, 0);
  EXPECT_LE(sampled.iterations, 10);
  EXPECT_EQ(sampled.best.also_inliers, 297);  // all pairs but the three sampled
  // Exact data: Umeyama on three points is exact to rounding (1e-9 at 0.6 m).
  EXPECT_TRUE(sampled.best.X_CM.isApprox(X_true_, 1e-9));
  ASSERT_EQ(sampled.top.size(), 1u);
  EXPECT_GT(sampled.top[0].score, 0.9);  // the judge sees the whole scene explained
}

// Half the pairs wrong: the RANSAC bound, not `an`, ends the draw, and the pose still comes out.
TEST_F(FastSamplerTest, HalfWrongPairsStopAtTheRansacBound) {
  Make(150);
  FastRansacOptions options;
  options.an = 1000;  // unreachable: only the bound (or mi) can stop the draw
  const FastProblem problem(model_, scene_, options, 0);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  const SampledHypotheses sampled = SampleHypotheses(problem, judge, 1);
  EXPECT_TRUE(sampled.best.X_CM.isApprox(X_true_, 1e-9));
  EXPECT_GE(sampled.best.also_inliers + 3, 150);
  // At an inlier ratio of at least 1/2, 0.999 confidence needs at most
  // ceil(log(0.001) / log(1 - 1/8)) = 52 samples once the best count is reached.
  EXPECT_LT(sampled.iterations, options.mi);
  EXPECT_LE(sampled.iterations, 200);
}

TEST_F(FastSamplerTest, FewerThanThreePairsDrawNothing) {
  Make(0);
  for (FpfhDescriptor& f : scene_.features) f.setZero();  // zero descriptors pair with nothing
  const FastRansacOptions options;
  const FastProblem problem(model_, scene_, options, 0);
  EXPECT_TRUE(problem.pairs.empty());
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  const SampledHypotheses sampled = SampleHypotheses(problem, judge, 0);
  EXPECT_EQ(sampled.iterations, 0);
  EXPECT_TRUE(sampled.top.empty());
  EXPECT_EQ(sampled.best.also_inliers, -1);
}

}  // namespace
}  // namespace meshgrasp
