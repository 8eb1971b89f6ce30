// The perception pipeline on rendered, noisy partial views from the simulator (tests may use sim;
// perception itself never does).
#include "perception/pipeline/detection_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/transfer/pose_error.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp {
namespace {

class DetectionPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new ObjectLibrary(LoadDefaultObjectLibrary());
    renderer_ = new sim::SceneRenderer();
    database_ = new ModelDatabase(DetectorOptions{});
  }
  static void TearDownTestSuite() {
    delete database_;
    delete renderer_;
    delete library_;
  }

  struct RenderedView {
    sim::SceneDescription scene;
    sim::SceneFrame frame;
  };
  static RenderedView Render(const std::vector<std::string>& objects, std::uint64_t seed) {
    sim::SceneRandomization options;
    options.objects = objects;
    RenderedView view;
    view.scene = sim::RandomScene(*library_, options,
                                  sim::LoadCameraPreset(sim::kDefaultCameraPreset), seed);
    static sim::CollisionGeometryCache geometry;  // every view's objects, built once
    view.frame = renderer_->Render(view.scene, sim::SettleScene(view.scene, *library_, &geometry),
                                   *library_);
    return view;
  }

  // The rotation error (rad) of the best detection of `object` in `view` under `options`, when it
  // registered; `result` (may be null) receives the detections.
  static std::optional<double> RotationError(const RenderedView& view, const ObjectModel& object,
                                             const DetectorOptions& options,
                                             FrameDetections* result = nullptr) {
    FrameDetections detected = DetectObject(view.frame.frame, object, database_, options);
    std::optional<double> error;
    if (!detected.detections.empty() &&
        detected.detections.front().registration.status == RegistrationStatus::kOk) {
      error = ComputePoseError(object, database_->Get(object).error_points_O,
                               detected.detections.front().registration.X_CM, view.frame.X_CO[0])
                  .rotation_rad;
    }
    if (result != nullptr) *result = std::move(detected);
    return error;
  }

  static const Segment& LargestSegment(const SegmentationResult& segmentation) {
    const Segment* largest = &segmentation.segments.front();
    for (const Segment& segment : segmentation.segments) {
      if (segment.pixel_count > largest->pixel_count) largest = &segment;
    }
    return *largest;
  }

  static ObjectLibrary* library_;
  static sim::SceneRenderer* renderer_;
  static ModelDatabase* database_;
};
ObjectLibrary* DetectionPipelineTest::library_ = nullptr;
sim::SceneRenderer* DetectionPipelineTest::renderer_ = nullptr;
ModelDatabase* DetectionPipelineTest::database_ = nullptr;

// The goal: on 20 seeded noisy partial views of each object, the proposed method's ADD-S is
// under 0.1 x diameter for at least 90%. The baselines' figures are the bench's (Table 1), on
// the same segment as the proposed method's; here they would only cost time.
TEST_F(DetectionPipelineTest, ProposedMethodLocatesEachObjectIn90PercentOfViews) {
  const int views = 20;
  const RegistrationMethod methods[] = {RegistrationMethod::kProposed};
  constexpr int kMethods = static_cast<int>(std::size(methods));
  for (const ObjectModel& object : library_->objects()) {
    int passed[kMethods] = {};
    for (int k = 0; k < views; ++k) {
      const RenderedView view = Render({object.name}, 1000 + k);
      for (int m = 0; m < kMethods; ++m) {
        DetectorOptions options;
        options.method = methods[m];
        options.ransac.seed = k;
        const FrameDetections result = DetectObject(view.frame.frame, object, database_, options);
        if (result.detections.empty()) continue;
        const Detection& best = result.detections.front();
        if (best.registration.status != RegistrationStatus::kOk) continue;
        const PoseError error = ComputePoseError(object, database_->Get(object).error_points_O,
                                                 best.registration.X_CM, view.frame.X_CO[0]);
        passed[m] += error.add_s_pass;
      }
    }
    std::printf("[ figures  ] %-7s ADD-S<0.1d in %d views:", object.name.c_str(), views);
    for (int m = 0; m < kMethods; ++m) {
      std::printf("%s %s %d", m == 0 ? "" : ",", ToString(methods[m]), passed[m]);
    }
    std::printf("\n");
    // 18 of 20 for every object.
    EXPECT_GE(passed[0], 18) << object.name;
  }
}

// The ICP baselines' upright starts (DetectorOptions::BaselineStart::kUpright, the default) stand
// the model on the support plane turned about it: point-to-plane ICP then keeps a teapot upright
// (its axis within 10 degrees) and on the object (ADD-S) in every view, at least as often as from
// the classic centroid start (identity rotation in the camera frame). Which way round the
// teapot's handle and spout go, fitness cannot tell: that is what Algorithm 2's features are for.
// The names parse both ways.
TEST_F(DetectionPipelineTest, UprightStartsKeepTheBaselinesUpright) {
  const ObjectModel& teapot = *library_->Find("teapot");
  int upright = 0, centroid = 0, standing = 0;
  for (int k = 0; k < 4; ++k) {
    const RenderedView view = Render({"teapot"}, 1000 + k);
    for (const auto start :
         {DetectorOptions::BaselineStart::kUpright, DetectorOptions::BaselineStart::kCentroid}) {
      DetectorOptions options;
      options.method = RegistrationMethod::kIcpWithNormals;
      options.baseline_start = start;
      const FrameDetections result = DetectObject(view.frame.frame, teapot, database_, options);
      if (result.detections.empty() ||
          result.detections.front().registration.status != RegistrationStatus::kOk) {
        continue;
      }
      const PoseError error =
          ComputePoseError(teapot, database_->Get(teapot).error_points_O,
                           result.detections.front().registration.X_CM, view.frame.X_CO[0]);
      const bool is_upright = start == DetectorOptions::BaselineStart::kUpright;
      (is_upright ? upright : centroid) += error.add_s_pass;
      const Eigen::Vector3d axis =
          result.detections.front().registration.X_CM.linear() * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d true_axis = view.frame.X_CO[0].linear() * Eigen::Vector3d::UnitZ();
      if (is_upright) standing += axis.dot(true_axis) > std::cos(10.0 * M_PI / 180.0);
    }
  }
  std::printf(
      "[ figures  ] teapot ADD-S < 0.1 d in 4 views: upright %d (axis within 10 deg %d), "
      "centroid %d\n",
      upright, standing, centroid);
  EXPECT_EQ(upright, 4);
  EXPECT_EQ(standing, 4);
  EXPECT_GE(upright, centroid);
  EXPECT_EQ(ParseBaselineStart("centroid", "--baseline-start"),
            DetectorOptions::BaselineStart::kCentroid);
  EXPECT_STREQ(ToString(ParseBaselineStart("upright", "f")), "upright");
  EXPECT_THROW(ParseBaselineStart("sideways", "f"), InputError);
}

// The paper's pipeline as written is options, not code of its own: PaperPipelineOptions turns
// off every extension and selects Algorithm 2 as written.
TEST(PaperPipelineTest, OptionsAreThePapersAsWritten) {
  const DetectorOptions paper = PaperPipelineOptions(DetectorOptions{});
  EXPECT_EQ(paper.method, RegistrationMethod::kPaper);
  EXPECT_FALSE(paper.segmentation.remove_support_plane);
  EXPECT_EQ(paper.segmentation.min_region_pixels, 1);
  EXPECT_EQ(paper.verify_margin, 0.0);
  EXPECT_EQ(paper.ransac.variant, RansacOptions::Variant::kPaper);
  EXPECT_EQ(paper.ransac.paper.min_fitness, 0.0);
  EXPECT_EQ(paper.icp.variant, IcpOptions::Variant::kClassic);
  EXPECT_FALSE(paper.complete_segments);
  EXPECT_FALSE(paper.upright_prior);
  EXPECT_EQ(paper.transfer.rule, RegionTransferOptions::Rule::kProjection);
  EXPECT_NO_THROW(paper.Validate());
  EXPECT_STREQ(ToString(RegistrationMethod::kPaper), "paper");
  EXPECT_EQ(ParseRegistrationMethod("paper", "--method"), RegistrationMethod::kPaper);
}

// The free-space test (FastRansacOptions::free_space_check) on the objects without a symmetry,
// whose fits ADD-S forgives when they are turned (a cup's handle on the far side, a teapot's handle
// and spout swapped): held against the depth image, the right turn wins. Two misses in 12 views are
// allowed: a view with the cup's handle hidden cannot tell its turn.
TEST_F(DetectionPipelineTest, FreeSpaceCheckFindsTheTurnOfObjectsWithoutSymmetry) {
  const int views = 12;
  for (const char* name : {"cup", "teapot"}) {
    const ObjectModel& object = *library_->Find(name);
    int right[2] = {0, 0};  // [without the check, with it]
    for (int k = 0; k < views; ++k) {
      const RenderedView view = Render({object.name}, 2000 + k);
      for (int check = 0; check < 2; ++check) {
        DetectorOptions options;
        options.ransac.seed = k;
        options.ransac.fast.free_space_check = check == 1;
        const std::optional<double> error = RotationError(view, object, options);
        right[check] += error && *error < 30.0 * M_PI / 180.0;
      }
    }
    std::printf(
        "[ figures  ] %-7s rotation within 30 deg in %d views: %d without the free-space "
        "check, %d with it\n",
        name, views, right[0], right[1]);
    EXPECT_GE(right[1], views - 2) << name;
    EXPECT_GE(right[1], right[0]) << name;
  }
}

// Colour where depth is missing (DetectorOptions::colour_holes): on 12 cup views a cup's handle
// often lies in the projector's shadow, where only the colour image sees it. With the colour holes
// the judge finds its turn (within 10 degrees) at least as often as without, and the segment's
// colour holes are found where the depth image has gaps beside the cup.
TEST_F(DetectionPipelineTest, ColourHolesFindAHandleInTheProjectorsShadow) {
  const int views = 12;
  const ObjectModel& cup = *library_->Find("cup");
  int right[2] = {0, 0};  // [depth alone, with the colour holes]
  int views_with_holes = 0;
  for (int k = 0; k < views; ++k) {
    const RenderedView view = Render({cup.name}, 2000 + k);
    for (int colour = 0; colour < 2; ++colour) {
      DetectorOptions options;
      options.ransac.seed = k;
      options.colour_holes = colour == 1;
      FrameDetections result;
      const std::optional<double> error = RotationError(view, cup, options, &result);
      if (!error) continue;
      if (colour == 1) {
        const Detection& detection = result.detections.front();
        const std::vector<std::uint8_t> holes =
            ColourSupportedHoles(view.frame.frame, result.segmentation.segments[detection.segment]);
        views_with_holes += std::count(holes.begin(), holes.end(), kObjectHole) > 0;
      }
      right[colour] += *error < 10.0 * M_PI / 180.0;
    }
  }
  std::printf(
      "[ figures  ] cup rotation within 10 deg in %d views: %d by depth alone, %d with the "
      "colour holes (%d views have some)\n",
      views, right[0], right[1], views_with_holes);
  EXPECT_GE(right[1], right[0]);
  EXPECT_GT(views_with_holes, 0);
}

TEST_F(DetectionPipelineTest, SegmentationSeparatesThreeObjectsOnATable) {
  const RenderedView view = Render({"can", "box", "bottle"}, 5);
  const SegmentationResult segmentation = SegmentDepth(view.frame.frame, SegmentationOptions{});
  // Each object's visible pixels lie mostly (>= 80%) in one segment, and no two objects share it.
  std::vector<int> owner;
  for (int instance = 1; instance <= 3; ++instance) {
    int best_segment = -1, best_count = 0, total = 0;
    for (size_t i = 0; i < view.frame.instance.size(); ++i) {
      total += view.frame.instance[i] == instance && view.frame.frame.depth_m[i] > 0.0f;
    }
    for (size_t s = 0; s < segmentation.segments.size(); ++s) {
      int count = 0;
      for (size_t i = 0; i < view.frame.instance.size(); ++i) {
        count += view.frame.instance[i] == instance && segmentation.segments[s].mask[i] &&
                 view.frame.frame.depth_m[i] > 0.0f;
      }
      if (count > best_count) {
        best_count = count;
        best_segment = static_cast<int>(s);
      }
    }
    ASSERT_GT(total, 0) << "object " << instance << " not in view";
    EXPECT_GE(best_count, 0.8 * total) << "object " << instance;
    for (int other : owner) EXPECT_NE(other, best_segment) << "objects share a segment";
    owner.push_back(best_segment);
  }
}

// MakeSegmentCloud computes FPFH only at the RegistrationPoints when the proposed method's fast
// form is all that will read them; a method that reads every point (PCL's prerejective) still
// gets them all from RegisterModel, so it registers as on a cloud made for it.
TEST_F(DetectionPipelineTest, SegmentFeaturesSuitTheMethodThatReadsThem) {
  const RenderedView view = Render({"box"}, 1003);
  DetectorOptions proposed;
  const SegmentationResult segmentation = SegmentDepth(view.frame.frame, proposed.segmentation);
  ASSERT_FALSE(segmentation.segments.empty());
  const Segment& largest = LargestSegment(segmentation);
  const SegmentCloud thin = MakeSegmentCloud(view.frame.frame, largest, proposed);
  ASSERT_GT(thin.cloud.size(), static_cast<size_t>(proposed.ransac.fast.max_scene_points));
  EXPECT_EQ(thin.points, RegistrationPoints(static_cast<int>(thin.cloud.size()), proposed.ransac));
  DetectorOptions prerejective = proposed;
  prerejective.method = RegistrationMethod::kPrerejective;
  prerejective.ransac.prerejective.max_iterations = 2000;
  const SegmentCloud full = MakeSegmentCloud(view.frame.frame, largest, prerejective);
  EXPECT_FALSE(full.thinned());
  const PreparedModel& model = database_->Get(*library_->Find("box"));
  const RegistrationResult a = RegisterModel(model, thin, RegistrationMethod::kPrerejective,
                                             prerejective, {&view.frame.frame});
  const RegistrationResult b = RegisterModel(model, full, RegistrationMethod::kPrerejective,
                                             prerejective, {&view.frame.frame});
  EXPECT_EQ(a.status, b.status);
  EXPECT_TRUE(a.X_CM.isApprox(b.X_CM, 1e-9));
}

// DetectInSegment is the step DetectObject takes on each segment (and the trial on its target's):
// the same registration and regions, and the segments completion joined; with completion off
// none are.
TEST_F(DetectionPipelineTest, DetectInSegmentIsThePipelinesStepOnOneSegment) {
  const RenderedView view = Render({"cup"}, 1001);
  const RgbdFrame& frame = view.frame.frame;
  DetectorOptions options;
  options.ransac.seed = 3;
  const ObjectModel& cup = *library_->Find("cup");
  const FrameDetections all = DetectObject(frame, cup, database_, options);
  ASSERT_FALSE(all.detections.empty());
  const Detection& best = all.detections.front();
  ASSERT_EQ(best.registration.status, RegistrationStatus::kOk);
  const Segment& segment = all.segmentation.segments[best.segment];
  const SegmentCloud cloud = MakeSegmentCloud(frame, segment, options);
  const PreparedModel& model = database_->Get(cup);
  DetectionTiming timing;
  std::vector<int> merged = {-1};
  const Detection one = DetectInSegment(frame, all.segmentation, best.segment, cloud, model,
                                        RegistrationMethod::kProposed, options, &timing, &merged);
  EXPECT_TRUE(one.registration.X_CM.isApprox(best.registration.X_CM, 1e-12));
  EXPECT_EQ(one.score, best.score);
  ASSERT_EQ(one.regions.size(), best.regions.size());
  for (size_t r = 0; r < one.regions.size(); ++r) {
    EXPECT_EQ(one.regions[r].rect.x, best.regions[r].rect.x) << r;
    EXPECT_EQ(one.regions[r].rect.w, best.regions[r].rect.w) << r;
  }
  for (const int part : merged) {
    EXPECT_GE(part, 0) << "a segment of the frame";
    EXPECT_NE(part, best.segment) << "split off the target's segment, not the segment itself";
  }
  EXPECT_GT(timing.register_ms, 0.0);

  DetectorOptions alone = options;
  alone.complete_segments = false;
  const Detection plain = DetectInSegment(frame, all.segmentation, best.segment, cloud, model,
                                          RegistrationMethod::kProposed, alone, nullptr, &merged);
  EXPECT_TRUE(merged.empty());
  EXPECT_EQ(plain.registration.status == RegistrationStatus::kOk, !plain.regions.empty());
}

// A classifier that answers a fixed ranking, to drive DecideClass.
class FixedRanking : public SegmentClassifier {
 public:
  explicit FixedRanking(std::vector<ClassScore> ranking) : ranking_(std::move(ranking)) {}
  ClassScore Classify(const RgbdFrame&, const Segment&) const override { return ranking_.front(); }
  std::vector<ClassScore> Rank(const RgbdFrame&, const Segment&) const override { return ranking_; }

 private:
  std::vector<ClassScore> ranking_;
};

// Verification by model fit: where the classifier ranks a rival object first by less than
// verify_margin, registering both models gives the class back to the object in view, the
// confusion the bench shows (a bottle seen end-on read as a can, and the other way round); past
// the margin, with background first, or with verification off, the classifier's answer stands.
TEST_F(DetectionPipelineTest, ModelFitDecidesBetweenCloseClasses) {
  const int can = library_->Find("can")->class_id, bottle = library_->Find("bottle")->class_id;
  int right = 0, views = 0;
  for (const auto& [object, rival] : {std::pair{bottle, can}, std::pair{can, bottle}}) {
    for (std::uint64_t seed : {1000, 1001, 1002}) {
      const RenderedView view = Render({library_->FindClass(object)->name}, seed);
      DetectorOptions options;
      options.ransac.seed = seed;
      const SegmentationResult segmentation = SegmentDepth(view.frame.frame, options.segmentation);
      ASSERT_FALSE(segmentation.segments.empty());
      const SegmentCloud cloud =
          MakeSegmentCloud(view.frame.frame, LargestSegment(segmentation), options);
      const std::vector<ClassScore> ranking = {{rival, 0.4}, {object, -0.2}, {0, -0.5}};
      const ClassDecision decision = DecideClass(ranking, view.frame.frame, segmentation, cloud,
                                                 *library_, database_, options);
      EXPECT_EQ(decision.classifier.class_id, rival);
      ASSERT_EQ(decision.fits.size(), 2u);
      EXPECT_EQ(decision.fits[0].first, rival);
      EXPECT_EQ(decision.fits[1].first, object);
      ++views;
      right += decision.class_id == object;
      // The classifier's score of the class decided.
      EXPECT_DOUBLE_EQ(decision.score, decision.class_id == object ? -0.2 : 0.4);
      std::printf("[ figures  ] %s view %d: fit %.3f as %s, %.3f as %s\n",
                  library_->FindClass(object)->name.c_str(), static_cast<int>(seed),
                  decision.fits[1].second, library_->FindClass(object)->name.c_str(),
                  decision.fits[0].second, library_->FindClass(rival)->name.c_str());

      // Past the margin, behind background, or with verification off: no registration.
      DetectorOptions narrow = options;
      narrow.verify_margin = 0.5;
      EXPECT_TRUE(
          DecideClass(ranking, view.frame.frame, segmentation, cloud, *library_, database_, narrow)
              .fits.empty());
      // A rival needs a fit that explains the view: past any fit, the classifier's class stands.
      DetectorOptions strict = options;
      strict.verify_min_score = 1.0;
      const ClassDecision kept =
          DecideClass(ranking, view.frame.frame, segmentation, cloud, *library_, database_, strict);
      EXPECT_EQ(kept.class_id, rival);
      EXPECT_EQ(kept.fits.size(), 2u);
      DetectorOptions off = options;
      off.verify_margin = 0.0;
      const ClassDecision alone =
          DecideClass(ranking, view.frame.frame, segmentation, cloud, *library_, database_, off);
      EXPECT_EQ(alone.class_id, rival);
      EXPECT_TRUE(alone.fits.empty());
      const ClassDecision background =
          DecideClass({{0, 0.1}, {rival, 0.0}, {object, -0.1}}, view.frame.frame, segmentation,
                      cloud, *library_, database_, options);
      EXPECT_EQ(background.class_id, 0);
      EXPECT_TRUE(background.fits.empty());
    }
  }
  EXPECT_EQ(right, views);

  // DetectWithClassifier decides the same way.
  const RenderedView view = Render({"bottle"}, 1000);
  const FixedRanking classifier({{can, 0.4}, {bottle, -0.2}, {0, -0.5}});
  const FrameDetections detections =
      DetectWithClassifier(view.frame.frame, *library_, classifier, database_, DetectorOptions{});
  ASSERT_FALSE(detections.detections.empty());
  for (const Detection& detection : detections.detections) {
    if (detection.registration.status != RegistrationStatus::kOk) continue;
    const Segment& segment = detections.segmentation.segments[detection.segment];
    int bottle_pixels = 0;
    for (size_t i = 0; i < segment.mask.size(); ++i) {
      bottle_pixels += segment.mask[i] && view.frame.instance[i] == 1;
    }
    if (bottle_pixels > segment.pixel_count / 2) {
      EXPECT_EQ(detection.class_id, bottle);
    }
  }
}

// Segment completion picks the segments that touch the target's and lie in the posed model's
// bounding sphere: B (beside it, 2 cm deeper) joins, and F (in the sphere, across 8 px without
// depth: a sensor's shadow) joins; C (in the sphere, across 2 px of seen background), D
// (touching, 40 cm behind) and E (touching, half of it out of the sphere) do not.
TEST(SegmentCompletionTest, SplitOffSegmentsTouchAndLieInTheSphere) {
  RgbdFrame frame;
  frame.intrinsics = {100, 100, 100.0, 100.0, 50.0, 50.0};
  frame.color_rgb.assign(100 * 100 * 3, 0);
  frame.depth_m.assign(100 * 100, 1.0f);  // a background 1 m away, in no segment
  SegmentationResult segmentation;
  const auto add = [&](int u0, int u1, int v0, int v1, float z) {
    Segment segment;
    segment.mask.assign(100 * 100, 0);
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        segment.mask[v * 100 + u] = 1;
        frame.depth_m[v * 100 + u] = z;
        ++segment.pixel_count;
      }
    }
    segment.x = u0, segment.y = v0, segment.w = u1 - u0 + 1, segment.h = v1 - v0 + 1;
    segmentation.segments.push_back(segment);
  };
  add(20, 40, 20, 40, 0.5f);   // A, the target: 5 mm per pixel
  add(41, 45, 20, 40, 0.52f);  // B
  add(14, 17, 25, 35, 0.5f);   // C: columns 18 and 19 between
  add(20, 40, 41, 44, 0.9f);   // D
  add(41, 60, 41, 45, 0.5f);   // E: reaches 150 mm from A's centre
  add(26, 34, 10, 11, 0.5f);   // F: rows 12-19 between, without depth
  for (int v = 12; v <= 19; ++v) {
    for (int u = 20; u <= 40; ++u) frame.depth_m[v * 100 + u] = 0.0f;
  }
  PreparedModel model;
  for (int k = 0; k < 200; ++k) {  // points on a 10 cm sphere about the origin
    const double a = 2.0 * M_PI * k / 200.0, b = std::acos(1.0 - 2.0 * (k + 0.5) / 200.0);
    model.features.cloud.points.emplace_back(0.1 * std::sin(b) * std::cos(a),
                                             0.1 * std::sin(b) * std::sin(a), 0.1 * std::cos(b));
  }
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.translation() = frame.intrinsics.BackProject(30, 30, 0.5);
  EXPECT_EQ(SplitOffSegments(frame, segmentation, 0, model, X_CM), (std::vector<int>{1, 5}));
  // With depth in F's gap (the table seen there), F is apart.
  for (int v = 12; v <= 19; ++v) {
    for (int u = 20; u <= 40; ++u) frame.depth_m[v * 100 + u] = 1.0f;
  }
  EXPECT_EQ(SplitOffSegments(frame, segmentation, 0, model, X_CM), std::vector<int>{1});
  // Posed 40 cm away, nothing is in its sphere.
  X_CM.translation().z() += 0.4;
  EXPECT_TRUE(SplitOffSegments(frame, segmentation, 0, model, X_CM).empty());
}

TEST_F(DetectionPipelineTest, BlackDepthGivesNoDetections) {
  RgbdFrame frame;
  frame.intrinsics = sim::LoadCameraPreset(sim::kDefaultCameraPreset).intrinsics;
  frame.color_rgb.assign(640 * 480 * 3, 0);
  frame.depth_m.assign(640 * 480, 0.0f);
  const FrameDetections result =
      DetectObject(frame, *library_->Find("can"), database_, DetectorOptions{});
  EXPECT_TRUE(result.detections.empty());
}

}  // namespace
}  // namespace meshgrasp
