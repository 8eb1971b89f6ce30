// The bench's gates (--fail-under, --junit) and its HTML report, on trial records made from
// TrialResult values: what each gate decides, the JUnit XML, the report's tables, gallery and
// replay commands, and the pictures of a trial.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"
#include "tools/bench_gates.h"
#include "tools/bench_report.h"
#include "tools/html_report.h"

namespace meshgrasp::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Config(const std::vector<std::string>& methods) {
  return {{"seed", 3},
          {"trials_per_object", 2},
          {"camera", "realsense-f200"},
          {"max_other_objects", 1},
          {"max_distractors", 2},
          {"transfer_d_m", 0.004},
          {"surface_samples", 20000},
          {"appearance", {{"textures", true}}},
          {"baseline_start", "upright"},
          {"classifier", {{"source", "file"}, {"path", "clf.yml"}}},
          {"methods", methods},
          {"objects", {"cup", "can", "teapot", "box", "bottle"}}};
}

// A proposed-only trial of `object`: its grasp succeeded or failed, the truth shows one region.
json Record(const std::string& object, int index, bool grasped, double jaccard,
            const json& config) {
  grasp::TrialResult t;
  t.object = object;
  t.class_id = 1;
  t.seed = 1000 + index;
  t.classified = true;
  t.camera_distance_m = 0.5 + 0.1 * index;
  t.camera_elevation_rad = 0.5;
  grasp::MethodOutcome m;
  m.method = RegistrationMethod::kProposed;
  m.segmented = m.classified = true;
  m.jaccard = m.pose_jaccard = jaccard;
  m.regions.push_back({});
  t.methods.push_back(m);
  t.proposed.success = grasped;
  t.proposed.failure = grasped ? grasp::GraspFailure::kNone : grasp::GraspFailure::kSlipped;
  t.oracle.success = true;
  json record = TrialJson(t, index, config);
  record["truth"] = {{"regions", 1}, {"visible_regions", 1}};
  return record;
}

// A table of the cup (grasp 1 of 2, Jaccard 0.5 and 0.7) and the can (2 of 2, 0.9).
json Table(const json& config, std::vector<json>* trials) {
  *trials = {Record("cup", 0, true, 0.5, config), Record("cup", 1, false, 0.7, config),
             Record("can", 0, true, 0.9, config), Record("can", 1, true, 0.9, config)};
  return AggregateTrials(*trials, LoadDefaultObjectLibrary({}), config).json;
}

TEST(BenchGatesTest, ParsesShortNamesObjectsAndFloors) {
  const std::vector<Gate> gates =
      ParseGates("grasp=0.9, cup:jaccard=0.8,grasp_success.oracle=1", "--fail-under");
  ASSERT_EQ(gates.size(), 3u);
  EXPECT_EQ(gates[0].figure, "grasp_success.proposed");
  EXPECT_EQ(gates[0].object, "");
  EXPECT_DOUBLE_EQ(gates[0].floor, 0.9);
  EXPECT_EQ(gates[1].object, "cup");
  EXPECT_EQ(gates[1].figure, "jaccard.proposed");
  EXPECT_EQ(gates[2].figure, "grasp_success.oracle");
  for (const char* bad : {"grasp", "grasp=", "grasp=0.9x", "=0.5", ":grasp=1", "", "grasp=nan"}) {
    try {
      ParseGates(bad, "--fail-under");
      ADD_FAILURE() << bad;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), "--fail-under") << bad;
    }
  }
}

TEST(BenchGatesTest, RefusesFiguresTheTableWillNotHold) {
  const json config = Config({"proposed"});
  EXPECT_NO_THROW(
      ValidateGates(ParseGates("grasp=0.9,oracle=1,svm_accuracy=0.5", "f"), config, "f"));
  // Not run: the paper's column; not a figure; not an object of the bench.
  for (const char* bad : {"jaccard.paper=0.5", "grasp_success.paper=0.5", "spoon=1",
                          "mug:grasp=0.5", "jaccard=0.5,paper_pipeline.segmentation_accuracy=0"}) {
    EXPECT_THROW(ValidateGates(ParseGates(bad, "f"), config, "f"), InputError) << bad;
  }
  EXPECT_NO_THROW(
      ValidateGates(ParseGates("jaccard.paper=0.5", "f"), Config({"proposed", "paper"}), "f"));
}

TEST(BenchGatesTest, ClassFiguresAreTheTablesNumbers) {
  const json config = Config({"proposed", "icp_classic"});
  std::vector<json> trials;
  const json table = Table(config, &trials);
  std::vector<std::string> numbers;
  const json& entry = table["classes"][0];
  for (const auto& [key, value] : entry.items()) {
    if (value.is_number()) numbers.push_back(key);
    if (!value.is_object()) continue;
    for (const auto& [sub, leaf] : value.items()) {
      if (leaf.is_number()) numbers.push_back(key + "." + sub);
    }
  }
  std::vector<std::string> figures = ClassFigures(config);
  std::sort(numbers.begin(), numbers.end());
  std::sort(figures.begin(), figures.end());
  EXPECT_EQ(figures, numbers);
}

TEST(BenchGatesTest, VerdictsAndJunit) {
  const json config = Config({"proposed"});
  std::vector<json> trials;
  const json table = Table(config, &trials);
  const std::vector<Gate> gates = ParseGates("grasp=0.9,cup:jaccard=0.55,bottle:grasp=0.5", "f");
  const std::vector<GateVerdict> verdicts = ApplyGates(gates, table);
  // grasp on cup and can, jaccard on the cup, and the bottle, which has no trials.
  ASSERT_EQ(verdicts.size(), 4u);
  EXPECT_FALSE(verdicts[0].passed);
  EXPECT_EQ(verdicts[0].object, "cup");
  EXPECT_DOUBLE_EQ(verdicts[0].value, 0.5);
  EXPECT_EQ(verdicts[0].message, "cup grasp_success.proposed 0.500 is under 0.900 (2 samples)");
  EXPECT_TRUE(verdicts[1].passed);
  EXPECT_TRUE(verdicts[2].passed) << verdicts[2].message;  // mean of 0.5 and 0.7
  EXPECT_FALSE(verdicts[3].passed) << "a gate on an object without trials holds nothing";

  const std::string xml = JunitXml(verdicts, "meshgrasp bench");
  EXPECT_NE(xml.find("<testsuite name=\"meshgrasp bench\" tests=\"4\" failures=\"2\""),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("classname=\"meshgrasp.bench.cup\" name=\"grasp_success.proposed &gt;= "
                     "0.900\">"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<failure message=\"cup grasp_success.proposed 0.500 is under 0.900"),
            std::string::npos);
  EXPECT_NE(xml.find("classname=\"meshgrasp.bench.can\" name=\"grasp_success.proposed &gt;= "
                     "0.900\"/>"),
            std::string::npos);
}

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int Count(const std::string& text, const std::string& what) {
  int count = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

// A cup trial whose first view was (`first_grasped`) or was not grasped, re-viewed over `views`
// views, the last one grasped (`re_grasped`) or missed.
json ReViewedRecord(int index, bool first_grasped, int views, bool re_grasped, const json& config) {
  grasp::TrialResult t;
  t.object = "cup";
  t.class_id = 1;
  t.seed = 2000 + index;
  t.classified = true;
  grasp::MethodOutcome m;
  m.method = RegistrationMethod::kProposed;
  m.segmented = m.classified = true;
  t.methods.push_back(m);
  t.proposed.success = first_grasped;
  t.proposed.failure = first_grasped ? grasp::GraspFailure::kNone : grasp::GraspFailure::kSlipped;
  t.oracle.success = true;
  t.re_view.ran = true;
  for (int v = 0; v < views; ++v) {
    grasp::ViewRecord view;
    view.reason = v + 1 < views ? "small_segment" : "";
    view.placement.distance_m = 0.9 - 0.2 * v;
    t.re_view.views.push_back(view);
  }
  t.re_view.final_view = views - 1;
  t.re_view.proposed.success = re_grasped;
  t.re_view.proposed.failure =
      re_grasped ? grasp::GraspFailure::kNone : grasp::GraspFailure::kMissed;
  t.re_view.oracle.success = true;
  t.re_view.extra_ms = views > 1 ? 400.0 : 0.5;
  json record = TrialJson(t, index, config);
  record["truth"] = {{"regions", 1}, {"visible_regions", 1}};
  return record;
}

TEST(BenchReportTest, TheReViewBlockSumsTheTrialsViews) {
  json config = Config({"proposed"});
  config["re_view"] = {{"max_views", 3}, {"policy", "nbv"}};
  const std::vector<json> trials = {ReViewedRecord(0, true, 1, true, config),
                                    ReViewedRecord(1, false, 3, false, config),
                                    ReViewedRecord(2, false, 2, true, config)};
  ASSERT_EQ(trials[1]["re_view"]["steps"].size(), 3u);
  EXPECT_EQ(trials[1]["re_view"]["steps"][0]["reason"], "small_segment");
  const BenchTable table = AggregateTrials(trials, LoadDefaultObjectLibrary({}), config);
  const json& c = table.json["classes"][0];
  EXPECT_NEAR(c["grasp_success"]["proposed"].get<double>(), 1.0 / 3, 1e-12) << "the first view's";
  const json& r = c.at("re_view");
  EXPECT_NEAR(r["grasp_success"]["proposed"].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(r["grasp_success"]["oracle"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r["mean_views"].get<double>(), 2.0);
  EXPECT_EQ(r["views_histogram"], json({{"1", 1}, {"2", 1}, {"3", 1}}));
  EXPECT_EQ(r["failures"], json({{"missed", 1}}));
  EXPECT_EQ(r["first_view_reasons"], json({{"small_segment", 2}}));
  EXPECT_EQ(r["re_viewed"], 2);
  EXPECT_NEAR(r["extra_ms"].get<double>(), 800.5 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(r["extra_ms_re_viewed"].get<double>(), 400.0);
  EXPECT_NE(table.text.find("With re-view (policy nbv, at most 3 views"), std::string::npos)
      << table.text;
  // Its figures are gated like the others, and the replay commands re-view as the bench did.
  const std::vector<std::string> figures = ClassFigures(config);
  EXPECT_NE(std::find(figures.begin(), figures.end(), "re_view.grasp_success.proposed"),
            figures.end());
  EXPECT_NO_THROW(ValidateGates(ParseGates("re_view_grasp=0.9", "f"), config, "f"));
  EXPECT_THROW(ValidateGates(ParseGates("re_view_grasp=0.9", "f"), Config({"proposed"}), "f"),
               InputError)
      << "a bench without re-view has no such figure";
  EXPECT_NE(ReplayCommand(trials[1]).find(" --max-views 3 --re-view nbv"), std::string::npos);
  const json one_view = Config({"proposed"});
  EXPECT_NE(ReplayCommand(Record("cup", 0, true, 0.5, one_view)).find(" --max-views 1"),
            std::string::npos);
}

TEST(HtmlReportTest, TablesGalleryAndReplayCommands) {
  const testing::TempDir dir;
  const json config = Config({"proposed"});
  std::vector<json> trials;
  const json table = Table(config, &trials);
  EXPECT_EQ(GalleryFailure(trials[1]), "proposed: slipped");
  EXPECT_EQ(GalleryFailure(trials[0]), "");
  EXPECT_TRUE(ReportKeepsFrames(trials[0])) << "index 0: the successes' sample";
  EXPECT_TRUE(ReportKeepsFrames(trials[1])) << "a failure";
  EXPECT_FALSE(ReportKeepsFrames(trials[3]));

  const std::string command = ReplayCommand(trials[1]);
  for (const char* part : {"meshgrasp trial --object cup --seed 1001 ", " --methods proposed",
                           " --max-other-objects 1", " --max-distractors 2", " --textures",
                           " --classifier clf.yml", " --save replay-cup-1"}) {
    EXPECT_NE(command.find(part), std::string::npos) << part << " in " << command;
  }
  EXPECT_EQ(command.find("--extra-lights"), std::string::npos) << command;

  // The failed cup's frames are saved; the report shows them, and says where others are missing.
  RgbdFrame frame;
  frame.intrinsics = {64, 48, 60, 60, 32, 24};
  frame.color_rgb.assign(64 * 48 * 3, 128);
  frame.depth_m.assign(64 * 48, 0.6f);
  frame.depth_m[0] = 0.0f;
  TrialPictures pictures;
  pictures.frame = &frame;
  pictures.overlay_rgb = frame.color_rgb;
  pictures.model_points = {{0, 0, 0}, {0.01, 0, 0}};
  pictures.X_CO_truth.translation() = Eigen::Vector3d(0, 0, 0.6);
  const std::vector<std::uint16_t> instance(64 * 48, 1);
  pictures.instance = &instance;
  const fs::path frames = fs::path(dir.path()) / TrialFramesPath(trials[1]);
  WriteTrialPictures(frames.string(), pictures);
  for (const char* name : {"overlay", "depth", "model"}) {
    const cv::Mat full = cv::imread((frames / (std::string(name) + ".png")).string());
    const cv::Mat thumb = cv::imread((frames / (std::string(name) + "_thumb.png")).string());
    EXPECT_EQ(full.cols, 64) << name;
    EXPECT_EQ(thumb.cols, 240) << name;
  }
  const cv::Mat model = cv::imread((frames / "model.png").string());
  EXPECT_EQ(model.at<cv::Vec3b>(24, 32), cv::Vec3b(255, 0, 255)) << "the truth's point";

  WriteHtmlReport(dir.path(), table, trials, {});
  const std::string html = Read(fs::path(dir.path()) / "index.html");
  const size_t body = html.find("<table id=\"table1\">");
  ASSERT_NE(body, std::string::npos);
  const size_t rows = html.find("<tbody>", body);
  const std::string table1 = html.substr(rows, html.find("</table>", body) - rows);
  EXPECT_EQ(Count(table1, "<tr>"), 2) << "a row per object with trials";
  EXPECT_NE(html.find("proposed: slipped (1)"), std::string::npos);
  EXPECT_NE(html.find("src=\"trials/cup-1/overlay_thumb.png\""), std::string::npos);
  EXPECT_NE(html.find("href=\"trials/cup-1/model.png\""), std::string::npos);
  EXPECT_NE(html.find("meshgrasp trial --object cup --seed 1001"), std::string::npos);
  EXPECT_EQ(Count(html, "<svg"), 4) << "stage times, Jaccard, distance, elevation";
  EXPECT_EQ(html.find("<script"), std::string::npos) << "read without JavaScript";
  EXPECT_EQ(Count(html, "http"), Count(html, "http://www.w3.org/2000/svg")) << "no network";
}

}  // namespace
}  // namespace meshgrasp::tools
