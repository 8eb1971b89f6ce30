// `meshgrasp detect` on real RGB-D frames (tests/data/real-rgbd, README there) with a classifier
// trained only on synthetic data that datagen and train make here: what is sure of those frames.
// The single objects on a wooden table are named (the cracker box "box", the blue mug "cup"), the
// white bowl is none of the five, and on the cluttered frames each object the depth separates
// from its neighbours has a segment of its own (points on each object picked by eye).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "perception/core/json_file.h"
#include "perception/frame/frame_io.h"
#include "tests/support/run_command.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

const std::set<std::string> kFiveClasses = {"cup", "can", "teapot", "box", "bottle"};

std::string FrameDir(const std::string& name) {
  return std::string(MESHGRASP_REAL_FRAMES) + "/" + name;
}

struct Detected {
  json detections;
  std::vector<std::uint16_t> segments;  // detect --segments: k + 1 in main segment k
  int width = 0, height = 0;
};

class RealFramesTest : public ::testing::Test {
 public:
  // One synthetic classifier for every test: 120 scenes seen by the RealSense D435 preset, the
  // camera class the single-object frames come from. (TempDir needs a running test, so the suite
  // makes its own directory.)
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() /
           ("meshgrasp_RealFramesTest_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const std::string data = File("synthetic");
    const auto datagen =
        RunMeshgrasp("datagen --out " + data + " --scenes 120 --seed 3 --camera realsense-d435");
    ASSERT_EQ(datagen.exit_code, 0) << datagen.output;
    const auto train = RunMeshgrasp("train --data " + data + " --out " + File("classifier.yml"));
    ASSERT_EQ(train.exit_code, 0) << train.output;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static std::string File(const std::string& name) { return (dir_ / name).string(); }

  static Detected Detect(const std::string& frame) {
    const std::string dir = FrameDir(frame);
    const std::string out = File(frame + ".json");
    const std::string labels = File(frame + "_segments.png");
    const auto run =
        RunMeshgrasp("detect --color " + dir + "/color.png --depth " + dir +
                     "/depth.png --camera " + dir + "/camera.json --classifier " +
                     File("classifier.yml") + " --json " + out + " --segments " + labels);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    Detected detected;
    if (run.exit_code != 0) return detected;
    detected.detections = ReadJsonFile(out)["detections"];
    detected.segments = ReadLabelPng(labels, &detected.width, &detected.height);
    return detected;
  }

 private:
  static std::filesystem::path dir_;
};
std::filesystem::path RealFramesTest::dir_;

// The registered classes of the detections whose segment lies mostly (over half its pixels) on
// the frame's rough object mask.
std::vector<std::string> NamesOnObject(const Detected& detected, const std::string& frame) {
  int width = 0, height = 0;
  const std::vector<std::uint16_t> mask =
      ReadLabelPng(FrameDir(frame) + "/object_mask.png", &width, &height);
  EXPECT_EQ(width, detected.width);
  EXPECT_EQ(height, detected.height);
  std::map<int, int> on_mask, pixels;
  for (size_t i = 0; i < detected.segments.size() && i < mask.size(); ++i) {
    const int label = detected.segments[i];
    if (label == 0) continue;
    ++pixels[label - 1];
    on_mask[label - 1] += mask[i] != 0;
  }
  std::vector<std::string> names;
  for (const json& d : detected.detections) {
    if (d["status"] != "ok") continue;
    const int segment = d["segment"]["index"].get<int>();
    if (2 * on_mask[segment] > pixels[segment]) names.push_back(d["class"].get<std::string>());
  }
  return names;
}

TEST_F(RealFramesTest, CrackerBoxIsNamedBox) {
  const std::vector<std::string> names = NamesOnObject(Detect("6dofgn_cheezit"), "6dofgn_cheezit");
  ASSERT_FALSE(names.empty()) << "no registered detection on the box";
  for (const std::string& name : names) EXPECT_EQ(name, "box");
}

TEST_F(RealFramesTest, BlueMugIsNamedCup) {
  const std::vector<std::string> names =
      NamesOnObject(Detect("6dofgn_blue_mug"), "6dofgn_blue_mug");
  ASSERT_FALSE(names.empty()) << "no registered detection on the mug";
  for (const std::string& name : names) EXPECT_EQ(name, "cup");
}

// A bowl is none of the five: no registered detection anywhere in the frame names one of them.
TEST_F(RealFramesTest, BowlIsNoneOfTheFive) {
  const Detected detected = Detect("6dofgn_white_bowl");
  for (const json& d : detected.detections) {
    if (d["status"] != "ok") continue;
    EXPECT_EQ(kFiveClasses.count(d["class"].get<std::string>()), 0u) << d.dump();
  }
}

// Each object on a chair seat or desk above the floor has a segment of its own: the seat or desk
// is a support surface (SegmentationOptions::further_support_planes), not part of one segment
// with everything on it. (u, v) points on each object, picked by eye.
void ExpectOwnSegments(const std::string& frame,
                       const std::map<std::string, std::pair<int, int>>& points) {
  const Detected detected = RealFramesTest::Detect(frame);
  ASSERT_FALSE(detected.segments.empty());
  std::map<int, std::string> owner;
  for (const auto& [object, uv] : points) {
    const int label = detected.segments[static_cast<size_t>(uv.second) * detected.width + uv.first];
    EXPECT_NE(label, 0) << frame << ": " << object << " is in no segment";
    if (label == 0) continue;
    const auto [it, fresh] = owner.emplace(label, object);
    EXPECT_TRUE(fresh) << frame << ": " << object << " shares segment " << label - 1 << " with "
                       << it->second;
  }
}

TEST_F(RealFramesTest, ObjectsOnADeskEachHaveASegment) {
  ExpectOwnSegments(
      "posecnn_ycbv_demo_000004",
      {{"pitcher", {300, 250}}, {"mustard bottle", {390, 380}}, {"tuna can", {270, 390}}});
}

TEST_F(RealFramesTest, ObjectsOnAChairSeatEachHaveASegment) {
  ExpectOwnSegments(
      "posecnn_ycbv_demo_000003",
      {{"potted meat can", {220, 255}}, {"soup can", {225, 400}}, {"bowl", {380, 300}}});
}

}  // namespace
}  // namespace meshgrasp
