#include "perception/registration/fast_judge.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "perception/frame/hole_labels.h"

namespace meshgrasp {
namespace {

// A hand-made view: a 5.5 cm square plate (12 x 12 points 5 mm apart, none on the axes, normals
// along M's +z) posed 0.5 m in front of a camera at the origin, facing it; the scene is the posed
// plate itself; the depth image shows a wall at 0.5 m in the image's left half (x < 0, where the
// plate's left half is) and a far wall at 0.8 m in its right half.
class FastJudgeTest : public ::testing::Test {
 protected:
  FastJudgeTest() {
    for (int i = 0; i < 12; ++i) {
      for (int j = 0; j < 12; ++j) {
        model_.cloud.points.emplace_back(0.005 * i - 0.0275, 0.005 * j - 0.0275, 0.0);
        model_.cloud.normals.emplace_back(0.0, 0.0, 1.0);
      }
    }
    model_.features.assign(model_.cloud.size(), FpfhDescriptor::Zero());
    X_true_.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    X_true_.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
    PointCloud scene_cloud;
    for (size_t i = 0; i < model_.cloud.size(); ++i) {
      scene_cloud.points.push_back(X_true_ * model_.cloud.points[i]);
      scene_cloud.normals.push_back(X_true_.linear() * model_.cloud.normals[i]);
    }
    scene_ = SceneAtEveryPoint(scene_cloud, model_.features);
    frame_.intrinsics.width_px = 80;
    frame_.intrinsics.height_px = 60;
    frame_.intrinsics.fx_px = frame_.intrinsics.fy_px = 100.0;
    frame_.intrinsics.cx_px = 39.5;
    frame_.intrinsics.cy_px = 29.5;
    frame_.depth_m.assign(80 * 60, 0.8f);
    for (int v = 0; v < 60; ++v) {
      for (int u = 0; u < 40; ++u) frame_.depth_m[v * 80 + u] = 0.5f;  // u < 39.5: x < 0
    }
  }

  Eigen::Isometry3d Moved(const Eigen::Vector3d& t_C) const {
    Eigen::Isometry3d X = X_true_;
    X.translation() += t_C;
    return X;
  }

  ModelFeatures model_;
  SceneFeatures scene_;
  RgbdFrame frame_;
  FastRansacOptions options_;
  Eigen::Isometry3d X_true_ = Eigen::Isometry3d::Identity();
};

TEST_F(FastJudgeTest, ProbeFitnessAndCoverageOfTheTruePose) {
  options_.probe_points = 100;
  const FastProblem problem(model_, scene_, options_, 0);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  EXPECT_EQ(judge.probe().size(), 100u);
  EXPECT_EQ(judge.ProbeFitness(X_true_), 1.0);
  EXPECT_EQ(judge.Coverage(X_true_), 1.0);
  // 10 cm aside, no scene point is near the model and no facing model point is seen.
  EXPECT_EQ(judge.ProbeFitness(Moved({0.1, 0.0, 0.0})), 0.0);
  EXPECT_EQ(judge.Coverage(Moved({0.1, 0.0, 0.0})), 0.0);
  // Turned away from the camera, the plate has no facing point: coverage 0, not a division by 0.
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();
  away.translation() = X_true_.translation();
  EXPECT_EQ(judge.Coverage(away), 0.0);
  // Without the frame, agreement is coverage.
  EXPECT_EQ(judge.Agreement(X_true_, true), judge.Coverage(X_true_));
}

// The depth image confirms the true pose's facing points (the wall at 0.5 m is where the plate
// is); moved 5 cm towards the camera the readings lie behind every point (seen free space);
// moved 5 cm away they lie in front (occluders, which say nothing): both confirm nothing. Over the
// far wall (x > 0) the readings are 30 cm behind: free space again.
TEST_F(FastJudgeTest, FreeSpaceConsistencyReadsTheDepthImage) {
  const FastProblem problem(model_, scene_, options_, 0);
  RegistrationView view;
  view.frame = &frame_;
  const HypothesisJudge judge(problem, view, 0);
  // The plate's left half projects onto the near wall, its right half onto the far one.
  std::vector<int> left, all;
  for (size_t i = 0; i < model_.cloud.size(); ++i) {
    all.push_back(static_cast<int>(i));
    if ((X_true_ * model_.cloud.points[i]).x() < 0.0) left.push_back(static_cast<int>(i));
  }
  ASSERT_EQ(left.size(), all.size() / 2);
  const double n = static_cast<double>(left.size());
  EXPECT_DOUBLE_EQ(judge.FreeSpaceConsistency(X_true_, left), n / (n + 1.0));
  EXPECT_EQ(judge.FreeSpaceConsistency(Moved({0.0, 0.0, -0.05}), left), 0.0);
  EXPECT_EQ(judge.FreeSpaceConsistency(Moved({0.0, 0.0, 0.05}), left), 0.0);
  const double violated = static_cast<double>(all.size() - left.size());
  EXPECT_DOUBLE_EQ(judge.FreeSpaceConsistency(X_true_, all), n / (n + violated + 1.0));
  EXPECT_EQ(judge.Agreement(X_true_, true), judge.FreeSpaceConsistency(X_true_, all));

  // Pixels without a reading say nothing either.
  RgbdFrame blind = frame_;
  blind.depth_m.assign(blind.depth_m.size(), 0.0f);
  view.frame = &blind;
  const HypothesisJudge blind_judge(problem, view, 0);
  EXPECT_EQ(blind_judge.FreeSpaceConsistency(X_true_, all), 0.0);

  // free_space_check off: coverage decides even with the frame.
  FastRansacOptions no_check = options_;
  no_check.free_space_check = false;
  const FastProblem unchecked(model_, scene_, no_check, 0);
  view.frame = &frame_;
  const HypothesisJudge coverage_judge(unchecked, view, 0);
  EXPECT_EQ(coverage_judge.Agreement(X_true_, true), coverage_judge.Coverage(X_true_));
}

TEST_F(FastJudgeTest, UprightPriorIsAllOrNothing) {
  const FastProblem problem(model_, scene_, options_, 0);
  const Eigen::Vector3d up = X_true_.linear().col(2);
  const auto plausible = [&](const Eigen::Vector3d& axis, const Eigen::Isometry3d& X) {
    RegistrationView view;
    view.upright_axis_C = axis;
    return HypothesisJudge(problem, view, 0).Plausible(X);
  };
  EXPECT_EQ(plausible(Eigen::Vector3d::Zero(), X_true_), 1.0);  // no prior
  EXPECT_EQ(plausible(up, X_true_), 1.0);
  EXPECT_EQ(plausible(3.0 * up, X_true_), 1.0);  // the axis's length does not matter
  EXPECT_EQ(plausible(-up, X_true_), 0.0);
  // Tilted about x by less and by more than upright_tolerance_rad (0.5).
  for (const double tilt : {0.4, 0.6}) {
    Eigen::Isometry3d tilted = X_true_;
    tilted.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()) * X_true_.linear();
    EXPECT_EQ(plausible(up, tilted), tilt < options_.upright_tolerance_rad ? 1.0 : 0.0) << tilt;
  }
}

TEST_F(FastJudgeTest, JudgeScoresOnlyFits) {
  const FastProblem problem(model_, scene_, options_, 0);
  const HypothesisJudge judge(problem, RegistrationView{}, 0);
  RegistrationResult refined;
  refined.X_CM = X_true_;
  refined.fitness = 0.75;
  refined.status = RegistrationStatus::kOk;
  EXPECT_DOUBLE_EQ(judge.Judge(refined), 0.75 * judge.Agreement(X_true_, true));
  EXPECT_DOUBLE_EQ(judge.ProbeScore(X_true_, 0.5), 0.5 * judge.Agreement(X_true_, false));
  refined.status = RegistrationStatus::kNeedsNewViewpoint;
  EXPECT_EQ(judge.Judge(refined), -1.0);
}

// Pixels without depth that the colour image gives to the object (a handle in the projector's
// shadow): the plate's right half (u 40..45) is such a gap, the table past it (u 47..60) a gap of
// the background's colour. The true pose explains the object's gap and covers no background; moved
// 1 cm left it leaves the gap unexplained, moved 1 cm right it covers the background.
TEST_F(FastJudgeTest, ColourHolesScoreTheSilhouetteWhereDepthIsMissing) {
  const FastProblem problem(model_, scene_, options_, 0);
  RgbdFrame frame = frame_;
  std::vector<std::uint8_t> holes(frame.depth_m.size(), 0);
  for (int v = 20; v < 40; ++v) {
    for (int u = 40; u <= 60; ++u) {
      frame.depth_m[v * 80 + u] = 0.0f;
      if (v >= 24 && v <= 35)
        holes[v * 80 + u] = u <= 45 ? kObjectHole : u >= 47 ? kBackgroundHole : 0;
    }
  }
  RegistrationView view;
  view.frame = &frame;
  const HypothesisJudge without(problem, view, 0);
  EXPECT_FALSE(without.HasColourHoles());
  EXPECT_EQ(without.ColourExplained(X_true_), 1.0);
  view.colour_holes = &holes;
  view.segment_pixels = 144;
  const HypothesisJudge judge(problem, view, 0);
  ASSERT_TRUE(judge.HasColourHoles());
  const double truth = judge.ColourExplained(X_true_);
  EXPECT_GT(truth, 0.99);
  // 1 cm is 2 px here: two of the gap's six columns uncovered, or two of the background's covered.
  EXPECT_LT(judge.ColourExplained(Moved({-0.01, 0.0, 0.0})), truth - 0.05);
  EXPECT_LT(judge.ColourExplained(Moved({0.01, 0.0, 0.0})), truth - 0.05);
  RegistrationResult refined;
  refined.X_CM = X_true_;
  refined.fitness = 1.0;
  refined.status = RegistrationStatus::kOk;
  EXPECT_DOUBLE_EQ(judge.Judge(refined), judge.Agreement(X_true_, true) * truth);
  // Holes of the background's colour alone give no evidence to weigh.
  std::vector<std::uint8_t> background = holes;
  for (std::uint8_t& label : background) label = label == kObjectHole ? 0 : label;
  view.colour_holes = &background;
  EXPECT_FALSE(HypothesisJudge(problem, view, 0).HasColourHoles());
}

// The probe is a seeded spread sample: the same seed draws the same points.
TEST_F(FastJudgeTest, ProbesComeFromTheRoundsSeed) {
  options_.probe_points = 50;
  const FastProblem problem(model_, scene_, options_, 0);
  const HypothesisJudge a(problem, RegistrationView{}, 1);
  const HypothesisJudge b(problem, RegistrationView{}, 1);
  const HypothesisJudge c(problem, RegistrationView{}, 2);
  EXPECT_EQ(a.probe(), b.probe());
  EXPECT_NE(a.probe(), c.probe());
  EXPECT_TRUE(std::is_sorted(a.probe().begin(), a.probe().end()));
}

}  // namespace
}  // namespace meshgrasp
