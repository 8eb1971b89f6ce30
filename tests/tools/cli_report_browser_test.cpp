// The bench's HTML report in a real browser: a small bench writes it (`bench --report`), headless
// Chromium opens it, and the DOM must hold Table 1 with a row per object, every image must load,
// the console must stay free of errors, and the screenshot must not be blank. The screenshot's
// top, scaled to half, is left in the build tree for the README (report-screenshot.png).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/headless_chromium.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

using meshgrasp::testing::HeadlessChromium;
using meshgrasp::testing::RunMeshgrasp;
using nlohmann::json;

TEST(CliReportBrowserTest, TheReportOfASmallBenchReadsInABrowser) {
  if (!HeadlessChromium::Available()) {
    const char* required = std::getenv("MESHGRASP_REQUIRE_CHROMIUM");
    if (required != nullptr && std::string(required) == "1") {
      FAIL() << "MESHGRASP_REQUIRE_CHROMIUM=1 but /usr/bin/chromium is missing";
    }
    GTEST_SKIP() << "/usr/bin/chromium is missing (Debian: apt-get install chromium)";
  }
  const testing::TempDir dir;
  const auto bench = RunMeshgrasp(
      "bench --trials-per-object 1 --seed 2 --train-scenes 16 "
      "--methods proposed,icp-withnormals --jobs 2 --report " +
      dir.File("report"));
  ASSERT_EQ(bench.exit_code, 0) << bench.output;

  HeadlessChromium browser;
  browser.Navigate("file://" + dir.File("report/index.html"));
  const json dom = browser.Evaluate(R"((() => {
    const images = [...document.images];
    return {
      rows: document.querySelectorAll('#table1 tbody tr').length,
      columns: document.querySelectorAll('#table1 thead th').length,
      re_view_rows: document.querySelectorAll('#re_view tbody tr').length,
      svgs: document.querySelectorAll('svg.plot').length,
      images: images.length,
      broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
      links: [...document.querySelectorAll('figure.trial a')].map(a => a.getAttribute('href')),
      commands: [...document.querySelectorAll('figure.trial pre')].map(p => p.textContent),
    };
  })())");
  EXPECT_EQ(dom["rows"], 5) << "a row per object";
  EXPECT_EQ(dom["columns"], 5) << "category, samples, accuracy and the two columns run";
  EXPECT_EQ(dom["re_view_rows"], 5) << "the re-view's row per object";
  EXPECT_EQ(dom["svgs"], 4) << "stage times, Jaccard, distance, elevation";
  // Trial 0 of every object is kept (the successes' sample) with its three pictures.
  EXPECT_GE(dom["images"].get<int>(), 15);
  EXPECT_TRUE(dom["broken"].empty()) << dom["broken"].dump();
  EXPECT_EQ(dom["links"].size(), dom["images"].get<size_t>()) << "each thumbnail links its frame";
  for (const json& link : dom["links"]) {
    EXPECT_TRUE(std::filesystem::exists(dir.File("report/" + link.get<std::string>()))) << link;
  }
  for (const json& command : dom["commands"]) {
    EXPECT_EQ(command.get<std::string>().rfind("meshgrasp trial --object ", 0), 0u) << command;
  }
  const std::vector<std::string> errors = browser.ConsoleErrors();
  EXPECT_TRUE(errors.empty()) << errors.front();

  const std::vector<unsigned char> png = browser.ScreenshotPng();
  const cv::Mat shot = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty());
  cv::Mat grey;
  cv::cvtColor(shot, grey, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, deviation;
  cv::meanStdDev(grey, mean, deviation);
  EXPECT_GT(deviation[0], 10.0) << "a blank page";
  EXPECT_GT(cv::countNonZero(grey < 128), grey.total() / 100) << "little dark ink: text missing";
  // The README's picture: the page's top (the tables, the timings, the first plot) at half size.
  cv::Mat half;
  cv::resize(shot(cv::Rect(0, 0, shot.cols, std::min(shot.rows, 1800))), half, cv::Size(), 0.5, 0.5,
             cv::INTER_AREA);
  cv::imwrite(std::string(MESHGRASP_BUILD_DIR) + "/report-screenshot.png", half);
}

}  // namespace
}  // namespace meshgrasp
