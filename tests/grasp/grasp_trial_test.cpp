// A real trial through the library, with the target's class given (no classifier): the same
// seed gives the same trial, another seed another scene, and a trial's outcome fields agree with
// each other.
#include "grasp/grasp_trial.h"

#include <gtest/gtest.h>

#include <iterator>
#include <string>
#include <utility>

#include "grasp/bench.h"
#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/object_library.h"

namespace meshgrasp::grasp {
namespace {

class GraspTrialTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new ObjectLibrary(LoadDefaultObjectLibrary());
    runner_ = new TrialRunner(*library_, nullptr, TrialOptions{});
  }
  static void TearDownTestSuite() {
    delete runner_;
    delete library_;
  }

  // Trial `index` of `object` in a bench seeded with 5.
  static std::uint64_t Seed(const std::string& object, int index) {
    return BenchTrialSeed(5, library_->Find(object)->class_id, index);
  }

  static ObjectLibrary* library_;
  static TrialRunner* runner_;
};
ObjectLibrary* GraspTrialTest::library_ = nullptr;
TrialRunner* GraspTrialTest::runner_ = nullptr;

void ExpectSameGrasp(const GraspOutcome& a, const GraspOutcome& b, const char* who) {
  EXPECT_EQ(a.attempted, b.attempted) << who;
  EXPECT_EQ(a.success, b.success) << who;
  EXPECT_EQ(a.failure, b.failure) << who;
  EXPECT_EQ(a.frame, b.frame) << who;
  EXPECT_EQ(a.feasible_frames, b.feasible_frames) << who;
  EXPECT_EQ(a.attempt.rise_m, b.attempt.rise_m) << who;
  EXPECT_EQ(a.attempt.grip_force_n, b.attempt.grip_force_n) << who;
  EXPECT_EQ(a.attempt.tilt_rad, b.attempt.tilt_rad) << who;
}

// Everything but the timings, exactly: a trial is a pure function of its seed.
void ExpectSameTrial(const TrialResult& a, const TrialResult& b) {
  EXPECT_EQ(a.other_objects, b.other_objects);
  EXPECT_EQ(a.distractors, b.distractors);
  EXPECT_EQ(a.camera_distance_m, b.camera_distance_m);
  EXPECT_EQ(a.visible_pixels, b.visible_pixels);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.segment_pixels, b.segment_pixels);
  EXPECT_EQ(a.merged_segments, b.merged_segments);
  EXPECT_EQ(a.predicted_class, b.predicted_class);
  ASSERT_EQ(a.methods.size(), b.methods.size());
  for (size_t m = 0; m < a.methods.size(); ++m) {
    const MethodOutcome &x = a.methods[m], &y = b.methods[m];
    EXPECT_EQ(x.registration.status, y.registration.status) << m;
    EXPECT_TRUE(x.registration.X_CM.matrix() == y.registration.X_CM.matrix()) << m;
    EXPECT_EQ(x.registration.fitness, y.registration.fitness) << m;
    EXPECT_EQ(x.jaccard, y.jaccard) << m;
    EXPECT_EQ(x.pose_jaccard, y.pose_jaccard) << m;
    EXPECT_EQ(x.segmented, y.segmented) << m;
    EXPECT_EQ(x.error.add_s_m, y.error.add_s_m) << m;
  }
  EXPECT_EQ(a.visible_regions, b.visible_regions);
  ExpectSameGrasp(a.proposed, b.proposed, "proposed");
  ExpectSameGrasp(a.paper, b.paper, "paper");
  ExpectSameGrasp(a.oracle, b.oracle, "oracle");
  EXPECT_EQ(a.re_view.ran, b.re_view.ran);
  ASSERT_EQ(a.re_view.views.size(), b.re_view.views.size());
  for (size_t v = 0; v < a.re_view.views.size(); ++v) {
    EXPECT_EQ(a.re_view.views[v].reason, b.re_view.views[v].reason) << v;
    EXPECT_EQ(a.re_view.views[v].placement.azimuth_rad, b.re_view.views[v].placement.azimuth_rad);
    EXPECT_EQ(a.re_view.views[v].evidence.fitness, b.re_view.views[v].evidence.fitness) << v;
  }
  EXPECT_EQ(a.re_view.final_view, b.re_view.final_view);
  ExpectSameGrasp(a.re_view.proposed, b.re_view.proposed, "re-view proposed");
  ExpectSameGrasp(a.re_view.oracle, b.re_view.oracle, "re-view oracle");
}

TEST_F(GraspTrialTest, TheSameSeedGivesTheSameTrialAndAnotherSeedAnotherScene) {
  const std::uint64_t seed = Seed("can", 0);
  const TrialResult first = runner_->Run("can", seed);
  ASSERT_TRUE(first.segmented) << "a can alone in its segment";
  ExpectSameTrial(first, runner_->Run("can", seed));
  // A fresh runner prepares its models anew and still gives the same trial.
  TrialRunner fresh(*library_, nullptr, TrialOptions{});
  ExpectSameTrial(first, fresh.Run("can", seed));
  EXPECT_EQ(first.seed, seed);

  const TrialResult other = runner_->Run("can", Seed("can", 1));
  EXPECT_NE(other.camera_distance_m, first.camera_distance_m) << "another seed, another camera";
}

// What a trial reports holds together: success and failure exclude each other, an attempt names
// its frame, the methods come in kTrialMethods' order and score within [0, 1], and a given class
// is the target's.
TEST_F(GraspTrialTest, OutcomeFieldsAgreeWithEachOther) {
  for (const char* object : {"box", "can"}) {
    for (int index = 0; index < 2; ++index) {
      const TrialResult t = runner_->Run(object, Seed(object, index));
      SCOPED_TRACE(std::string(object) + " trial " + std::to_string(index));
      EXPECT_EQ(t.object, object);
      EXPECT_GT(t.visible_pixels, 0);
      EXPECT_TRUE(t.classified) << "the class is given";
      EXPECT_TRUE(t.svm_classified);
      EXPECT_EQ(t.predicted_name, object);
      EXPECT_TRUE(t.class_ranking.empty());
      ASSERT_TRUE(t.segmented);
      EXPECT_GE(t.segment_purity, TrialOptions{}.min_target_fraction);
      EXPECT_EQ(t.regions, static_cast<int>(library_->Find(object)->grasp_regions.size()));
      EXPECT_LE(t.visible_regions, t.regions);
      ASSERT_EQ(t.methods.size(), std::size(kTrialMethods));
      for (size_t m = 0; m < t.methods.size(); ++m) {
        const MethodOutcome& method = t.methods[m];
        EXPECT_EQ(method.method, kTrialMethods[m]);
        const bool ok = method.registration.status == RegistrationStatus::kOk;
        EXPECT_EQ(method.pose_success, ok && method.error.add_s_pass) << m;
        EXPECT_EQ(method.strict_pose_success, ok && method.error.strict_pass) << m;
        EXPECT_EQ(method.regions.empty(), !ok) << m;
        EXPECT_GE(method.pose_jaccard, 0.0) << m;
        EXPECT_LE(method.pose_jaccard, 1.0) << m;
        // The paper's rule: a wrong class scores 0, a right one the pose's figure.
        EXPECT_EQ(method.jaccard, method.classified ? method.pose_jaccard : 0.0) << m;
        int shown = 0;
        for (const RegionScore& r : method.regions) {
          shown += !r.truth_hidden;
          if (r.truth_hidden) {
            EXPECT_EQ(r.jaccard, 0.0) << "a hidden region is not scored";
          }
        }
        if (ok) {
          EXPECT_EQ(shown, t.visible_regions) << m;
        }
        if (method.method != RegistrationMethod::kPaper) {
          EXPECT_TRUE(method.segmented) << m;
          EXPECT_TRUE(method.classified) << "the class is given";
        }
      }
      for (const GraspOutcome* g : {&t.proposed, &t.paper, &t.oracle}) {
        EXPECT_EQ(g->success, g->failure == GraspFailure::kNone);
        EXPECT_EQ(g->attempted, !g->frame.empty());
        if (g->attempted) {
          EXPECT_GT(g->feasible_frames, 0);
          EXPECT_EQ(g->success, g->attempt.success);
          EXPECT_EQ(g->failure, g->attempt.failure);
          EXPECT_EQ(g->success, g->attempt.rise_m >= GraspMotion{}.success_height_m &&
                                    g->attempt.touches_both_at_end);
        } else {
          EXPECT_FALSE(g->success);
        }
      }
      // The proposed grasp is attempted exactly when its registration found a pose.
      const bool registered = t.methods.front().registration.status == RegistrationStatus::kOk;
      if (!registered) {
        EXPECT_EQ(t.proposed.failure, RegistrationFailure(t.methods.front().registration.status));
      } else if (!t.proposed.attempted) {
        EXPECT_EQ(t.proposed.failure, GraspFailure::kNoFeasibleGrasp);
      }
      EXPECT_GE(t.timing.trial_ms, t.timing.render_ms + t.timing.register_ms);
    }
  }
}

// Every stream is forked from the trial's seed in the documented order: the same seed gives the
// same streams, no two streams share a seed, and a neighbouring trial seed shares none of them.
// --methods: any subset, in Table 1's order whatever the list's; unknown, repeated and empty names
// are refused naming the flag.
TEST(TrialMethodsTest, ParsedInTableOrder) {
  using M = RegistrationMethod;
  EXPECT_EQ(ParseTrialMethods("all", "--methods"),
            std::vector<M>(std::begin(kTrialMethods), std::end(kTrialMethods)));
  EXPECT_EQ(ParseTrialMethods("icp-classic,proposed", "--methods"),
            (std::vector<M>{M::kProposed, M::kIcpClassic}));
  EXPECT_EQ(ParseTrialMethods("prerejective,paper", "--methods"),
            (std::vector<M>{M::kPaper, M::kPrerejective}));
  for (const char* bad : {"proposed,proposed", "", "proposed,,paper", "icp"}) {
    try {
      ParseTrialMethods(bad, "--methods");
      FAIL() << bad;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), "--methods") << bad;
    }
  }
  TrialOptions options;
  options.methods.clear();
  EXPECT_THROW(options.Validate(), InputError);
}

// A trial runs only the methods it is given: the proposed alone grasps, the rest are not run.
TEST_F(GraspTrialTest, OnlyTheChosenMethodsRun) {
  TrialOptions options;
  options.methods = {RegistrationMethod::kProposed};
  TrialRunner runner(*library_, nullptr, options);
  const TrialResult t = runner.Run("box", Seed("box", 0));
  ASSERT_EQ(t.methods.size(), 1u);
  EXPECT_EQ(t.methods[0].method, RegistrationMethod::kProposed);
  EXPECT_FALSE(t.paper.attempted);
  EXPECT_EQ(t.paper.failure, GraspFailure::kNone) << "not run, not failed";
  EXPECT_TRUE(t.proposed.attempted || t.proposed.failure != GraspFailure::kNone);
}

// A cup seen far and from above (bench seed 5's cup trial 19) registers with a fitness under the
// rule's: the trial looks again, from a reachable viewpoint, grasps from the view that was good
// enough, and keeps the first view's own outcome apart; with one view at most it does not.
TEST_F(GraspTrialTest, ATrialLooksAgainWhenTheFirstViewIsNotGoodEnough) {
  TrialOptions options;
  options.methods = {RegistrationMethod::kProposed};
  for (const ReViewPolicy policy : {ReViewPolicy::kNextBestView, ReViewPolicy::kSimple}) {
    options.re_view.policy = policy;
    TrialRunner runner(*library_, nullptr, options);
    TrialArtifacts artifacts;
    const TrialResult t = runner.Run("cup", Seed("cup", 19), &artifacts);
    const ReViewOutcome& r = t.re_view;
    ASSERT_TRUE(r.ran);
    ASSERT_GE(r.views.size(), 2u) << "the first view's fitness was 0.65";
    EXPECT_EQ(r.views[0].reason, "low_fitness");
    EXPECT_LE(r.views.size(), 3u);
    EXPECT_EQ(artifacts.views.size(), r.views.size() - 1);
    for (size_t v = 1; v < r.views.size(); ++v) {
      const sim::CameraPlacement& p = r.views[v].placement;
      EXPECT_GE(p.distance_m, options.re_view.distance_min_m - 1e-12) << v;
      EXPECT_LE(p.distance_m, options.re_view.distance_max_m + 1e-12) << v;
      EXPECT_GE(p.elevation_rad, options.re_view.elevation_min_rad - 1e-12) << v;
      EXPECT_LE(p.elevation_rad, options.re_view.elevation_max_rad + 1e-12) << v;
      EXPECT_GT(artifacts.views[v - 1].X_WC.translation().z(), 0.1) << "above the table";
    }
    EXPECT_EQ(r.views[r.final_view].reason, "");
    EXPECT_GT(r.final_view, 0);
    EXPECT_TRUE(r.proposed.success) << ToString(r.proposed.failure);
    EXPECT_FALSE(t.proposed.success) << "the first view's grasp stays the first view's";
  }
  options.re_view.max_views = 1;
  TrialRunner one_view(*library_, nullptr, options);
  EXPECT_FALSE(one_view.Run("cup", Seed("cup", 19)).re_view.ran);
}

TEST(TrialSeedsTest, EveryStreamIsForkedFromTheTrialSeed) {
  const std::uint64_t seed = 13310672014091455266ULL;
  const TrialSeeds seeds = TrialSeeds::From(seed);
  Random streams(seed);
  EXPECT_EQ(seeds.scene, streams.Fork());
  EXPECT_EQ(seeds.composition, streams.Fork());
  EXPECT_EQ(seeds.segmentation, streams.Fork());
  EXPECT_EQ(seeds.registration, streams.Fork());
  EXPECT_EQ(seeds.views, streams.Fork());
  const TrialSeeds again = TrialSeeds::From(seed), next = TrialSeeds::From(seed + 1);
  const std::uint64_t all[] = {seeds.scene, seeds.composition, seeds.segmentation,
                               seeds.registration, seeds.views};
  const std::uint64_t all_again[] = {again.scene, again.composition, again.segmentation,
                                     again.registration, again.views};
  const std::uint64_t all_next[] = {next.scene, next.composition, next.segmentation,
                                    next.registration, next.views};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(all[i], all_again[i]) << i;
    for (int j = 0; j < 5; ++j) {
      if (j != i) {
        EXPECT_NE(all[i], all[j]) << i << " " << j;
      }
      EXPECT_NE(all[i], all_next[j]) << i << " " << j;
    }
  }
}

TEST(GraspFailureTest, ToStringGivesTheRecordsStrings) {
  const std::pair<GraspFailure, const char*> expected[] = {
      {GraspFailure::kNone, ""},
      {GraspFailure::kNotSegmented, "not_segmented"},
      {GraspFailure::kMisclassified, "misclassified"},
      {GraspFailure::kNeedsNewViewpoint, "needs_new_viewpoint"},
      {GraspFailure::kTooFewPoints, "too_few_points"},
      {GraspFailure::kDiverged, "diverged"},
      {GraspFailure::kNoFeasibleGrasp, "no_feasible_grasp"},
      {GraspFailure::kCollisionOnApproach, "collision_on_approach"},
      {GraspFailure::kMissed, "missed"},
      {GraspFailure::kSlipped, "slipped"}};
  for (const auto& [failure, text] : expected) EXPECT_STREQ(ToString(failure), text);
  EXPECT_EQ(RegistrationFailure(RegistrationStatus::kNeedsNewViewpoint),
            GraspFailure::kNeedsNewViewpoint);
  EXPECT_EQ(RegistrationFailure(RegistrationStatus::kTooFewPoints), GraspFailure::kTooFewPoints);
  EXPECT_EQ(RegistrationFailure(RegistrationStatus::kDiverged), GraspFailure::kDiverged);
  EXPECT_THROW(RegistrationFailure(RegistrationStatus::kOk), InternalError);
}

}  // namespace
}  // namespace meshgrasp::grasp
