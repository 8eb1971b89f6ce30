// The headless Chromium driver of the browser tests (tests/support/headless_chromium.h) on two
// hand-made pages, a clean one (a table, an inline SVG, an image beside it) and a broken one (a
// missing image, a console.error, an uncaught exception): what JavaScript finds in them, the
// errors reported, the screenshot, and that closing leaves no process and no file behind.
#include "tests/support/headless_chromium.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::HeadlessChromium;
using nlohmann::json;

// The image of the clean page: its size is what naturalWidth must report.
constexpr int kImageWidthPx = 24;
constexpr int kImageHeightPx = 16;

// The SVG rectangle's fill, which the screenshot must show where the rectangle is.
const cv::Vec3b kRectBgr(0x77, 0xAA, 0x22);  // #22aa77

std::string WritePng(const testing::TempDir& dir, const std::string& name) {
  cv::Mat image(kImageHeightPx, kImageWidthPx, CV_8UC3, cv::Scalar(200, 80, 30));
  image(cv::Rect(0, 0, kImageWidthPx / 2, kImageHeightPx)).setTo(cv::Scalar(30, 80, 200));
  std::vector<unsigned char> png;
  EXPECT_TRUE(cv::imencode(".png", image, png));
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  return path;
}

std::string FileUrl(const std::string& path) { return "file://" + path; }

std::string CleanPage(const testing::TempDir& dir) {
  WritePng(dir, "dot.png");
  return dir.Write("clean.html", R"(<!doctype html>
<html><head><meta charset="utf-8"><title>report</title>
<style>body { margin: 20px; font-family: sans-serif; } td, th { border: 1px solid #333; }</style>
</head><body>
<h1>Bench</h1>
<table id="results">
  <tr><th>method</th><th>success</th></tr>
  <tr><td>proposed</td><td>0.92</td></tr>
  <tr><td>icp</td><td>0.61</td></tr>
</table>
<svg id="plot" width="200" height="100"><rect width="200" height="100" fill="#22aa77"/></svg>
<img id="dot" src="dot.png">
</body></html>
)");
}

std::string BrokenPage(const testing::TempDir& dir) {
  return dir.Write("broken.html", R"(<!doctype html>
<html><head><meta charset="utf-8"><title>broken</title></head><body>
<img id="missing" src="missing.png">
<script>console.error("x");</script>
<script>throw new Error("boom");</script>
</body></html>
)");
}

// Each image of the page: whether it loaded, and its natural width.
const char kImagesScript[] = R"(Array.from(document.images, image => ({
  id: image.id, loaded: image.complete && image.naturalWidth > 0, width: image.naturalWidth})))";

// Live processes (zombies excluded) in process group `group`, or whose command line names `text`:
// Chromium's crash handler leaves the group, but its arguments name the temporary home.
std::vector<std::string> LiveProcesses(pid_t group, const std::string& text) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat_file(entry.path() / "stat");
    const std::string stat_text((std::istreambuf_iterator<char>(stat_file)),
                                std::istreambuf_iterator<char>());
    // After the command name, in parentheses: state, parent, process group.
    const size_t name_end = stat_text.rfind(')');
    if (name_end == std::string::npos) continue;
    std::istringstream fields(stat_text.substr(name_end + 1));
    char state = 0;
    long parent = 0;
    long process_group = 0;
    fields >> state >> parent >> process_group;
    std::ifstream cmdline_file(entry.path() / "cmdline");
    const std::string cmdline((std::istreambuf_iterator<char>(cmdline_file)),
                              std::istreambuf_iterator<char>());
    if (state != 'Z' && (process_group == group || cmdline.find(text) != std::string::npos)) {
      found.push_back(pid + " " + cmdline.substr(0, cmdline.find('\0')));
    }
  }
  return found;
}

class HeadlessChromiumTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (HeadlessChromium::Available()) return;
    // Where the browser tests must run (CI), a missing Chromium is a failure, not a skip.
    const char* required = std::getenv("MESHGRASP_REQUIRE_CHROMIUM");
    if (required != nullptr && std::string(required) == "1") {
      FAIL() << "MESHGRASP_REQUIRE_CHROMIUM=1 but /usr/bin/chromium is missing";
    }
    GTEST_SKIP() << "/usr/bin/chromium is missing (Debian: apt-get install chromium)";
  }
};

// One browser per test: each start costs 1 to 2 s, so the checks of one page share one.
TEST_F(HeadlessChromiumTest, ACleanPageLoadsWithoutErrorsAndItsScreenshotShowsIt) {
  const testing::TempDir dir;
  const std::string page = CleanPage(dir);
  HeadlessChromium browser;
  browser.Navigate(FileUrl(page));
  EXPECT_EQ(browser.Evaluate("document.querySelectorAll('#results tr').length"), 3);
  EXPECT_EQ(browser.Evaluate("document.querySelectorAll('svg#plot rect').length"), 1);
  const json images = browser.Evaluate(kImagesScript);
  ASSERT_EQ(images.size(), 1u) << images.dump();
  EXPECT_EQ(images[0].at("loaded"), true) << images.dump();
  EXPECT_EQ(images[0].at("width"), kImageWidthPx) << images.dump();
  EXPECT_TRUE(browser.ConsoleErrors().empty()) << ::testing::PrintToString(browser.ConsoleErrors());

  const json rect = browser.Evaluate(
      "(() => { const r = document.querySelector('#plot').getBoundingClientRect();"
      " return {x: Math.round(r.x + r.width / 2), y: Math.round(r.y + r.height / 2)}; })()");
  const std::vector<unsigned char> png = browser.ScreenshotPng();
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << png.size() << " bytes that do not decode as an image";
  EXPECT_EQ(image.cols, 1280);  // --window-size
  cv::Scalar mean;
  cv::Scalar deviation;
  cv::meanStdDev(image, mean, deviation);
  // A blank page is one colour (deviation 0); the rectangle alone, 0.8 % of the 1280x2000 page,
  // makes the channels' deviations add up to about 40.
  EXPECT_GT(deviation[0] + deviation[1] + deviation[2], 3.0);
  // At device scale 1 a CSS pixel is a screenshot pixel; the tolerance allows for rounding in
  // the colour conversion, not for another colour.
  const cv::Vec3b centre = image.at<cv::Vec3b>(rect.at("y").get<int>(), rect.at("x").get<int>());
  for (int channel = 0; channel < 3; ++channel) {
    EXPECT_NEAR(centre[channel], kRectBgr[channel], 3) << "channel " << channel;
  }
}

TEST_F(HeadlessChromiumTest, AMissingImageAndAConsoleErrorAreReported) {
  const testing::TempDir dir;
  const std::string page = BrokenPage(dir);
  HeadlessChromium browser;
  browser.Navigate(FileUrl(page));
  const json images = browser.Evaluate(kImagesScript);
  ASSERT_EQ(images.size(), 1u) << images.dump();
  EXPECT_EQ(images[0].at("loaded"), false) << images.dump();
  EXPECT_EQ(images[0].at("width"), 0) << images.dump();
  // Exactly these three, each once: the console.error and the exception (from Runtime), the
  // failed load (from Log, source network).
  const std::vector<std::string> errors = browser.ConsoleErrors();
  const std::string all = ::testing::PrintToString(errors);
  EXPECT_EQ(errors.size(), 3u) << all;
  EXPECT_NE(all.find("console.error: x"), std::string::npos) << all;
  EXPECT_NE(all.find("Uncaught Error: boom"), std::string::npos) << all;
  EXPECT_NE(all.find("missing.png"), std::string::npos) << all;
}

// Closing after a command that timed out (its answer never comes) is the hard case of the
// destructor, so the shutdown checks run on this browser.
TEST_F(HeadlessChromiumTest, ErrorsAndTimeoutsThrowAndClosingLeavesNothing) {
  pid_t pid = -1;
  std::string temp_dir;
  {
    HeadlessChromium browser;
    pid = browser.pid();
    temp_dir = browser.temp_dir();
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(LiveProcesses(pid, temp_dir).empty());
    try {
      browser.Evaluate("undefinedFunction()");
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& error) {
      EXPECT_NE(std::string(error.what()).find("undefinedFunction is not defined"),
                std::string::npos)
          << error.what();
    }
    EXPECT_THROW(browser.Evaluate("Promise.reject(new Error('no'))"), std::runtime_error);
    EXPECT_THROW(browser.Send("No.suchMethod"), std::runtime_error);
    EXPECT_THROW(browser.Navigate("file:///nonexistent/page.html"), std::runtime_error);
    EXPECT_EQ(browser.Evaluate("6 * 7"), 42);
    browser.SetTimeout(0.5);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_THROW(browser.Evaluate("new Promise(() => {})"), std::runtime_error);
    // Bounded by the timeout, with room for a loaded machine: never a hang.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
    browser.SetTimeout(30);
    EXPECT_EQ(browser.Evaluate("6 * 7"), 42);
  }
  EXPECT_FALSE(std::filesystem::exists(temp_dir)) << temp_dir;
  // The crash handler, outside the group, exits when it sees the browser go: allow it a moment.
  std::vector<std::string> left = LiveProcesses(pid, temp_dir);
  for (int i = 0; i < 50 && !left.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    left = LiveProcesses(pid, temp_dir);
  }
  EXPECT_TRUE(left.empty()) << ::testing::PrintToString(left);
}

TEST(HeadlessChromiumMissingTest, AMissingBinaryThrowsAndNamesIt) {
  EXPECT_FALSE(HeadlessChromium::Available("/nonexistent/chromium"));
  try {
    HeadlessChromium browser("/nonexistent/chromium");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/chromium"), std::string::npos)
        << error.what();
  }
}

TEST(HeadlessChromiumMissingTest, ABrowserThatExitsThrowsWithItsStatus) {
  // /bin/false stands in for a browser that dies at start.
  if (!HeadlessChromium::Available("/bin/false")) GTEST_SKIP() << "no /bin/false";
  try {
    HeadlessChromium browser("/bin/false", 10);
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("exited with status 1"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace meshgrasp
