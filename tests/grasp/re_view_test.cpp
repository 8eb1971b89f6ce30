// The re-view rule and the two policies' choice of the next view, on the built-in cup and can
// models without rendering: the rule's reasons in order, the simple policy's orbit and step
// closer, every choice inside the reachable set, and the next-best-view score telling the cup's
// turns apart where its handle shows, and not the can's, whose turns are the can again.
#include "grasp/re_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "perception/pipeline/detection_pipeline.h"

namespace meshgrasp::grasp {
namespace {

constexpr double kDeg = M_PI / 180.0;

ViewEvidence GoodView() {
  ViewEvidence view;
  view.segmented = true;
  view.classified = true;
  view.fitness = 0.99;
  view.segment_pixels = 5000;
  view.feasible_grasp = true;
  view.region_points_confirmed = 100;
  return view;
}

TEST(ReViewRuleTest, TheFirstUnmetConditionIsTheReason) {
  const ReViewOptions options;
  EXPECT_EQ(ReViewReason(GoodView(), options), "");
  EXPECT_EQ(ReViewConditionsMet(GoodView(), options), 7);
  ViewEvidence view = GoodView();
  view.region_points_confirmed = options.min_region_points - 1;
  EXPECT_EQ(ReViewReason(view, options), "grasp_region_unseen");
  view.feasible_grasp = false;
  EXPECT_EQ(ReViewReason(view, options), "no_feasible_grasp");
  view.segment_pixels = options.min_segment_pixels - 1;
  EXPECT_EQ(ReViewReason(view, options), "small_segment");
  view.fitness = options.min_fitness - 0.01;
  EXPECT_EQ(ReViewReason(view, options), "low_fitness");
  view.registration_failure = "needs_new_viewpoint";
  EXPECT_EQ(ReViewReason(view, options), "needs_new_viewpoint");
  view.classified = false;
  EXPECT_EQ(ReViewReason(view, options), "misclassified");
  view.segmented = false;
  EXPECT_EQ(ReViewReason(view, options), "not_segmented");
  EXPECT_EQ(ReViewConditionsMet(view, options), 0);
}

TEST(ReViewRuleTest, PoliciesAndOptionsAreChecked) {
  EXPECT_EQ(ParseReViewPolicy("simple", "--re-view"), ReViewPolicy::kSimple);
  EXPECT_EQ(ParseReViewPolicy("nbv", "--re-view"), ReViewPolicy::kNextBestView);
  EXPECT_STREQ(ToString(ReViewPolicy::kNextBestView), "nbv");
  try {
    ParseReViewPolicy("orbit", "--re-view");
    FAIL() << "an unknown policy";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("--re-view"), std::string::npos) << error.what();
  }
  ReViewOptions options;
  options.max_views = 0;
  EXPECT_THROW(options.Validate(), InputError);
  options = ReViewOptions();
  options.elevation_max_rad = M_PI / 2;
  EXPECT_THROW(options.Validate(), InputError) << "a camera straight above has no up";
  options = ReViewOptions();
  options.elevation_min_rad = -0.1;
  EXPECT_THROW(options.Validate(), InputError) << "below the table";
  EXPECT_NO_THROW(ReViewOptions().Validate());
}

sim::CameraPlacement Placement(double distance_m, double elevation_deg, double azimuth_deg) {
  sim::CameraPlacement p;
  p.distance_m = distance_m;
  p.elevation_rad = elevation_deg * kDeg;
  p.azimuth_rad = azimuth_deg * kDeg;
  return p;
}

double AzimuthDeg(const sim::CameraPlacement& p) {
  return std::remainder(p.azimuth_rad, 2.0 * M_PI) / kDeg;
}

TEST(SimplePolicyTest, OrbitsOnAlternatingSidesAndStepsCloserWhenTooSmall) {
  ReViewOptions options;
  options.policy = ReViewPolicy::kSimple;
  ViewChoice choice;
  choice.used = {Placement(0.6, 40, 10)};
  choice.reason = "low_fitness";
  sim::CameraPlacement next = NextView(choice, options);
  EXPECT_NEAR(AzimuthDeg(next), 70.0, 1e-9);
  EXPECT_DOUBLE_EQ(next.distance_m, 0.6);
  EXPECT_NEAR(next.elevation_rad, 40 * kDeg, 1e-12);
  choice.used.push_back(next);
  EXPECT_NEAR(AzimuthDeg(NextView(choice, options)), -50.0, 1e-9) << "the other side";

  choice.used = {Placement(0.9, 60, 10)};
  choice.reason = "small_segment";
  next = NextView(choice, options);
  EXPECT_NEAR(next.distance_m, 0.9 * options.closer_factor, 1e-12);
  EXPECT_NEAR(AzimuthDeg(next), 10.0, 1e-9);
  // At the nearest distance already: orbit there instead.
  choice.used = {Placement(options.distance_min_m, 60, 10)};
  next = NextView(choice, options);
  EXPECT_DOUBLE_EQ(next.distance_m, options.distance_min_m);
  EXPECT_NEAR(AzimuthDeg(next), 70.0, 1e-9);
}

TEST(SeenObstaclesTest, ASeenPointStandsForASolidBehindIt) {
  ReViewOptions options;
  options.obstacle_depth_m = 0.06;
  options.obstacle_depth_step_m = 0.02;
  ViewChoice choice;
  AddSeenObstacles({{1.0, 0.0, 0.5}}, {0.0, 0.0, 0.5}, options, &choice);
  ASSERT_EQ(choice.obstacles_W.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(choice.obstacles_W[k].isApprox(Eigen::Vector3d(1.0 + 0.02 * k, 0.0, 0.5)))
        << "away from the camera that saw it";
  }
  options.obstacle_depth_m = 0.0;
  AddSeenObstacles({{0.0, 1.0, 0.0}}, Eigen::Vector3d::Zero(), options, &choice);
  EXPECT_EQ(choice.obstacles_W.size(), 5u) << "the seen point alone";
}

class NextBestViewTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new ObjectLibrary(LoadDefaultObjectLibrary());
    database_ = new ModelDatabase(DetectorOptions{});
  }
  static void TearDownTestSuite() {
    delete database_;
    delete library_;
  }

  // The policy's knowledge of `object` standing upright at the origin of a table at z = 0, seen
  // from `current`: the estimate and its seven turns about the vertical, all left open.
  static ViewChoice Choice(const std::string& object, const sim::CameraPlacement& current) {
    const ObjectModel& model = *library_->Find(object);
    const PreparedModel& prepared = database_->Get(model);
    ViewChoice choice;
    choice.used = {current};
    choice.reason = "grasp_region_unseen";
    choice.intrinsics = sim::LoadCameraPreset(sim::kDefaultCameraPreset).intrinsics;
    choice.model_M = &prepared.features.cloud;
    const AxisAlignedBox box = ComputeBoundingBox(model.mesh);
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.translation() = Eigen::Vector3d(0, 0, -box.min.z());
    choice.look_at_W = X_WO * box.Center();
    choice.hypotheses =
        PoseHypotheses(model, prepared.features.cloud, &X_WO, choice.look_at_W, 0.0);
    choice.hypotheses.resize(8);  // the estimate and its turns
    for (const RegionSamples& region : prepared.regions) {
      choice.region_points_O.insert(choice.region_points_O.end(), region.points_O.begin(),
                                    region.points_O.end());
    }
    return choice;
  }

  // The azimuth (deg) from which the cup's handle points at the camera.
  static double HandleAzimuthDeg() {
    const PreparedModel& prepared = database_->Get(*library_->Find("cup"));
    for (const RegionSamples& region : prepared.regions) {
      if (region.name != "handle") continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& p : region.points_O) sum += p;
      return std::atan2(sum.y(), sum.x()) / kDeg;
    }
    ADD_FAILURE() << "the cup has no handle region";
    return 0.0;
  }

  static ObjectLibrary* library_;
  static ModelDatabase* database_;
};
ObjectLibrary* NextBestViewTest::library_ = nullptr;
ModelDatabase* NextBestViewTest::database_ = nullptr;

TEST_F(NextBestViewTest, TheCupsTurnsDifferWhereItsHandleShowsAndTheCansNowhere) {
  const double handle = HandleAzimuthDeg();
  const sim::CameraPlacement behind = Placement(0.6, 25, handle + 180.0);
  const sim::CameraPlacement beside = Placement(0.6, 25, handle + 90.0);
  const ReViewOptions options;
  // The cup's eighth-turns move its handle: from beside they look different.
  const ViewChoice cup = Choice("cup", behind);
  const ViewpointScore from_beside = ScoreViewpoint(beside, cup, options);
  EXPECT_GT(from_beside.disagreement, 0.15);
  EXPECT_GT(from_beside.region, 0.0);
  EXPECT_GT(from_beside.size, 0.0);
  // A can's turns about its axis are the can again, from anywhere.
  const ViewChoice can = Choice("can", behind);
  for (const sim::CameraPlacement& view : {behind, beside, Placement(0.4, 60, 33)}) {
    const double can_disagreement = ScoreViewpoint(view, can, options).disagreement;
    EXPECT_LT(can_disagreement, 0.5 * from_beside.disagreement) << can_disagreement;
  }
  // Nearer, the cup fills more pixels.
  EXPECT_GE(ScoreViewpoint(Placement(0.4, 25, handle + 90.0), cup, options).size,
            ScoreViewpoint(Placement(0.9, 25, handle + 90.0), cup, options).size);

  // The policy moves to a viewpoint it scores at least as well as the one it leaves.
  const sim::CameraPlacement next = NextView(cup, options);
  EXPECT_GE(ScoreViewpoint(next, cup, options).score, ScoreViewpoint(behind, cup, options).score);
}

TEST_F(NextBestViewTest, EveryChoiceStaysInTheReachableSetAndIsDeterministic) {
  ReViewOptions options;
  options.distances_m = {0.1, 0.5, 2.0};         // beyond the shell on both sides
  options.elevations_deg = {-30.0, 45.0, 89.0};  // below the table and overhead
  for (const char* object : {"cup", "teapot", "box"}) {
    for (double azimuth = 0; azimuth < 360; azimuth += 90) {
      const ViewChoice choice = Choice(object, Placement(0.8, 60, azimuth));
      const sim::CameraPlacement next = NextView(choice, options);
      EXPECT_GE(next.distance_m, options.distance_min_m) << object;
      EXPECT_LE(next.distance_m, options.distance_max_m) << object;
      EXPECT_GE(next.elevation_rad, options.elevation_min_rad) << object;
      EXPECT_LE(next.elevation_rad, options.elevation_max_rad) << object;
      const sim::CameraPlacement again = NextView(choice, options);
      EXPECT_EQ(next.azimuth_rad, again.azimuth_rad);
      EXPECT_EQ(next.distance_m, again.distance_m);
    }
  }
}

TEST_F(NextBestViewTest, HypothesesHoldTheEstimateItsTurnsAndTheUprightTurns) {
  const ObjectModel& cup = *library_->Find("cup");
  const PointCloud& cloud = database_->Get(cup).features.cloud;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
  const std::vector<PoseHypothesis> h =
      PoseHypotheses(cup, cloud, &X_WO, Eigen::Vector3d::Zero(), 0.0);
  ASSERT_EQ(h.size(), 16u);
  EXPECT_TRUE(h[0].X_WO.isApprox(X_WO));
  // Every hypothesis turns about one vertical: the turn centre's x, y stay.
  const Eigen::Vector3d centre_O = TurnCentre(cup, cloud);
  const Eigen::Vector3d centre = X_WO * centre_O;
  for (const PoseHypothesis& turned : h) {
    const Eigen::Vector3d c = turned.X_WO * centre_O;
    EXPECT_NEAR(c.x(), centre.x(), 1e-9);
    EXPECT_NEAR(c.y(), centre.y(), 1e-9);
  }
  for (size_t k = 8; k < h.size(); ++k) {
    EXPECT_NEAR((h[k].X_WO.linear() * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12) << "upright";
    const Eigen::Vector3d lowest = h[k].X_WO * ComputeBoundingBox(cup.mesh).min;
    EXPECT_NEAR(lowest.z(), 0.0, 1e-9) << "on the table";
  }
  EXPECT_EQ(PoseHypotheses(cup, cloud, nullptr, centre, 0.0).size(), 8u) << "without an estimate";
}

}  // namespace
}  // namespace meshgrasp::grasp
