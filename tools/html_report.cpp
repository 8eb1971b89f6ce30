#include "tools/html_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "tools/bench_report.h"
#include "tools/svg_plot.h"

namespace meshgrasp::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The method keys of a record's configuration as the command line spells them.
std::string FlagName(std::string key) {
  std::replace(key.begin(), key.end(), '_', '-');
  return key;
}

std::string Fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

std::string Percent(const json& fraction) {
  return fraction.is_number() ? Fixed(100.0 * fraction.get<double>(), 1) + "%" : "-";
}

// Writes an 8-bit image (RGB or BGR as OpenCV holds it) and its thumbnail.
void WritePng(const std::string& path, const cv::Mat& bgr) {
  WriteFileAtomically(
      path,
      [&bgr, &path](const std::string& temporary) {
        if (!cv::imwrite(temporary, bgr)) throw InputError(path, "", "cannot write the image");
      },
      ".png");
}

void WriteWithThumbnail(const fs::path& dir, const std::string& name, const cv::Mat& bgr,
                        const cv::Rect& crop) {
  WritePng((dir / (name + ".png")).string(), bgr);
  cv::Mat thumbnail;
  const cv::Mat part = bgr(crop);
  const double scale = 240.0 / std::max(1, part.cols);
  cv::resize(part, thumbnail, cv::Size(), scale, scale,
             scale < 1.0 ? cv::INTER_AREA : cv::INTER_NEAREST);
  WritePng((dir / (name + "_thumb.png")).string(), thumbnail);
}

// The thumbnails' window: the target's pixels with as much again around them, at the image's
// aspect ratio and at least a third of its width; the whole image where the target is unknown.
cv::Rect TargetCrop(const RgbdFrame& frame, const std::vector<std::uint16_t>* instance) {
  const cv::Rect whole(0, 0, frame.width(), frame.height());
  if (instance == nullptr || instance->size() != frame.depth_m.size()) return whole;
  int u0 = frame.width(), v0 = frame.height(), u1 = -1, v1 = -1;
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      if ((*instance)[static_cast<size_t>(v) * frame.width() + u] != 1) continue;
      u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
  }
  if (u1 < 0) return whole;
  const double aspect = static_cast<double>(frame.width()) / frame.height();
  double w = std::max({2.0 * (u1 - u0 + 1), 2.0 * (v1 - v0 + 1) * aspect, frame.width() / 3.0});
  w = std::min(w, static_cast<double>(frame.width()));
  const double h = std::min(w / aspect, static_cast<double>(frame.height()));
  const int x =
      std::clamp(static_cast<int>((u0 + u1) / 2.0 - w / 2), 0, frame.width() - static_cast<int>(w));
  const int y = std::clamp(static_cast<int>((v0 + v1) / 2.0 - h / 2), 0,
                           frame.height() - static_cast<int>(h));
  return cv::Rect(x, y, static_cast<int>(w), static_cast<int>(h)) & whole;
}

// The depth image in colour, near warm and far cold over the frame's own range; no reading black.
cv::Mat DepthPicture(const RgbdFrame& frame, cv::Mat* grey) {
  float near = 0.0f, far = 0.0f;
  bool any = false;
  for (const float z : frame.depth_m) {
    if (!IsValidDepth(z)) continue;
    near = any ? std::min(near, z) : z;
    far = any ? std::max(far, z) : z;
    any = true;
  }
  cv::Mat scaled(frame.height(), frame.width(), CV_8UC1, cv::Scalar(0));
  cv::Mat valid(frame.height(), frame.width(), CV_8UC1, cv::Scalar(0));
  const float span = std::max(1e-3f, far - near);
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      const float z = frame.Depth(u, v);
      if (!IsValidDepth(z)) continue;
      scaled.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(255.0f * (far - z) / span);
      valid.at<std::uint8_t>(v, u) = 255;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), valid == 0);
  // The model picture's background: nearer brighter, in a mid range so that the points show.
  *grey = cv::Mat(frame.height(), frame.width(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      if (valid.at<std::uint8_t>(v, u) == 0) continue;
      const std::uint8_t g =
          static_cast<std::uint8_t>(60 + scaled.at<std::uint8_t>(v, u) * 140 / 255);
      grey->at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
    }
  }
  return colour;
}

void DrawPoints(const RgbdFrame& frame, const std::vector<Eigen::Vector3d>& points_O,
                const Eigen::Isometry3d& X_CO, const cv::Scalar& bgr, cv::Mat* image) {
  for (const Eigen::Vector3d& p_O : points_O) {
    const Eigen::Vector3d p_C = X_CO * p_O;
    if (p_C.z() <= 1e-3) continue;
    const Eigen::Vector2d uv = frame.intrinsics.Project(p_C);
    const cv::Point pixel(static_cast<int>(std::lround(uv.x())),
                          static_cast<int>(std::lround(uv.y())));
    if (pixel.x < 0 || pixel.y < 0 || pixel.x >= image->cols || pixel.y >= image->rows) continue;
    cv::circle(*image, pixel, 1, bgr, cv::FILLED);
  }
}

// The per-class figures of a method block as table cells, in the table's column order.
std::string Cells(const json& block, const std::vector<std::string>& keys, bool percent) {
  std::string html;
  for (const std::string& key : keys) {
    const json value = block.contains(key) ? block[key] : json();
    html +=
        "<td>" + (percent ? Percent(value) : (value.is_number() ? Fixed(value, 2) : "-")) + "</td>";
  }
  return html;
}

std::string HeaderCells(const std::vector<std::string>& keys) {
  std::string html;
  for (const std::string& key : keys) html += "<th>" + EscapeHtml(key) + "</th>";
  return html;
}

std::string TablesHtml(const json& table, const std::vector<std::string>& methods) {
  const std::vector<std::string> graspers = GraspKeys(methods);
  std::string html =
      "<h2>Table 1</h2><p>Jaccard (Eq. 4) of the grasp regions per method: 0 for a misclassified "
      "or unsegmented sample, over the regions the truth shows.</p>"
      "<table id=\"table1\"><thead><tr><th>Category</th><th>Test samples</th>"
      "<th>Classification accuracy</th>" +
      HeaderCells(methods) + "</tr></thead><tbody>";
  for (const json& c : table["classes"]) {
    html += "<tr><th>" + EscapeHtml(c["name"].get<std::string>()) + "</th><td>" +
            std::to_string(c["samples"].get<int>()) + "</td><td>" +
            Percent(c["classification_accuracy"]) + "</td>" + Cells(c["jaccard"], methods, false) +
            "</tr>";
  }
  html += "</tbody></table>";
  html +=
      "<h2>Grasp and pose success</h2><table id=\"success\"><thead><tr><th rowspan=\"2\">"
      "Category</th><th colspan=\"" +
      std::to_string(graspers.size()) + "\">Grasp success</th><th colspan=\"" +
      std::to_string(methods.size()) + "\">Pose success, strict (5&deg;, 1 cm)</th><th colspan=\"" +
      std::to_string(methods.size()) + "\">Pose success, ADD-S &lt; 0.1 d</th></tr><tr>" +
      HeaderCells(graspers) + HeaderCells(methods) + HeaderCells(methods) + "</tr></thead><tbody>";
  for (const json& c : table["classes"]) {
    html += "<tr><th>" + EscapeHtml(c["name"].get<std::string>()) + "</th>" +
            Cells(c["grasp_success"], graspers, true) +
            Cells(c["strict_pose_success"], methods, true) +
            Cells(c["pose_success"], methods, true) + "</tr>";
  }
  html += "</tbody></table>";
  html +=
      "<h2>What the scoring left out</h2><table id=\"counts\"><thead><tr><th>Category</th>"
      "<th>SVM alone</th><th>Regions hidden</th><th>Samples without a visible region</th>"
      "</tr></thead><tbody>";
  for (const json& c : table["classes"]) {
    html += "<tr><th>" + EscapeHtml(c["name"].get<std::string>()) + "</th><td>" +
            Percent(c["svm_accuracy"]) + "</td><td>" +
            std::to_string(c["regions_left_out"].get<int>()) + "</td><td>" +
            std::to_string(c["samples_without_visible_region"].get<int>()) + "</td></tr>";
  }
  html += "</tbody></table>";
  if (!table["config"].contains("re_view")) return html;
  const json& re_view = table["config"]["re_view"];
  html += "<h2>With re-view</h2><p>The proposed grasp when the camera may look again (policy " +
          EscapeHtml(re_view.value("policy", "")) + ", at most " +
          std::to_string(re_view.value("max_views", 1)) +
          " views) while a view is not good enough to grasp from.</p><table id=\"re_view\">"
          "<thead><tr><th>Category</th><th>First view</th><th>Re-view</th><th>Oracle</th>"
          "<th>Mean views</th><th>Views used (1/2/...)</th><th>Extra ms per trial</th>"
          "<th>Failures after re-view</th></tr></thead><tbody>";
  for (const json& c : table["classes"]) {
    if (!c.contains("re_view")) continue;
    const json& r = c["re_view"];
    std::string histogram;
    for (int views = 1; views <= re_view.value("max_views", 1); ++views) {
      histogram += (views > 1 ? "/" : "") +
                   std::to_string(r["views_histogram"].value(std::to_string(views), 0));
    }
    const std::string failures = FailureList(r["failures"].get<std::map<std::string, int>>());
    html += "<tr><th>" + EscapeHtml(c["name"].get<std::string>()) + "</th><td>" +
            (c["grasp_success"].contains("proposed") ? Percent(c["grasp_success"]["proposed"])
                                                     : std::string("-")) +
            "</td><td>" + Percent(r["grasp_success"]["proposed"]) + "</td><td>" +
            Percent(r["grasp_success"]["oracle"]) + "</td><td>" +
            Fixed(r["mean_views"].get<double>(), 2) + "</td><td>" + histogram + "</td><td>" +
            Fixed(r["extra_ms"].get<double>(), 1) + "</td><td>" + EscapeHtml(failures) +
            "</td></tr>";
  }
  return html + "</tbody></table>";
}

std::string TimingHtml(const json& table) {
  const json& timing = table["timing_ms"];
  std::string html = "<h2>Timings</h2><table id=\"timing\"><thead><tr>";
  const char* stages[] = {"render", "segment", "classify", "register", "grasp", "trial"};
  for (const char* stage : stages) html += std::string("<th>") + stage + "</th>";
  html += "</tr></thead><tbody><tr>";
  for (const char* stage : stages) html += "<td>" + Fixed(timing.value(stage, 0.0), 1) + "</td>";
  html += "</tr></tbody></table><p>Median milliseconds per trial; " +
          Fixed(table.value("trials_per_second", 0.0), 2) + " trials per second per worker.</p>";
  // The breakdown in the order a trial runs (the JSON's keys are sorted).
  std::vector<std::pair<std::string, double>> parts;
  const json breakdown = timing.value("breakdown", json::object());
  for (const std::string& stage : BreakdownStages()) {
    if (breakdown.contains(stage)) parts.push_back({stage, breakdown[stage].get<double>()});
  }
  if (!parts.empty()) {
    html += "<figure>" + StackedBarSvg("Median stage times of a trial", "ms", parts) + "</figure>";
  }
  return html;
}

// Jaccard per method and object, over the samples whose truth shows a region.
std::string JaccardPlot(const json& table, const std::vector<json>& trials,
                        const std::vector<std::string>& methods) {
  std::vector<std::string> objects;
  for (const json& c : table["classes"]) objects.push_back(c["name"]);
  std::vector<SvgSeries> series;
  for (size_t k = 0; k < methods.size(); ++k) series.push_back({methods[k], SeriesColor(k)});
  std::vector<std::vector<std::vector<double>>> values(
      objects.size(), std::vector<std::vector<double>>(methods.size()));
  for (const json& t : trials) {
    if (t["truth"]["visible_regions"].get<int>() == 0) continue;
    const auto object = std::find(objects.begin(), objects.end(), t["object"].get<std::string>());
    if (object == objects.end()) continue;
    for (const json& m : t["methods"]) {
      const auto method = std::find(methods.begin(), methods.end(), m["method"].get<std::string>());
      if (method == methods.end()) continue;
      values[object - objects.begin()][method - methods.begin()].push_back(m["jaccard"]);
    }
  }
  return BoxPlotSvg("Jaccard per object and method", "Jaccard", 0.0, 1.0, objects, series, values);
}

// Grasp success (each grasping pipeline's) against a scene quantity, in five equal-width bins.
std::string SuccessByPlot(const json& table, const std::vector<json>& trials,
                          const std::string& field, const std::string& label) {
  if (trials.empty()) return "";
  double low = trials.front()["scene"][field].get<double>(), high = low;
  for (const json& t : trials) {
    low = std::min(low, t["scene"][field].get<double>());
    high = std::max(high, t["scene"][field].get<double>());
  }
  const int bins = 5;
  high = std::max(high, low + 1e-6);
  std::vector<double> edges;
  for (int k = 0; k <= bins; ++k) edges.push_back(low + (high - low) * k / bins);
  const std::vector<std::string> graspers =
      GraspKeys(table.at("config").at("methods").get<std::vector<std::string>>());
  std::vector<SvgSeries> series;
  for (size_t k = 0; k < graspers.size(); ++k) series.push_back({graspers[k], SeriesColor(k)});
  std::vector<int> totals(bins, 0);
  std::vector<std::vector<int>> hits(graspers.size(), std::vector<int>(bins, 0));
  for (const json& t : trials) {
    const double value = t["scene"][field].get<double>();
    const int bin = std::clamp(static_cast<int>((value - low) / (high - low) * bins), 0, bins - 1);
    ++totals[bin];
    for (size_t s = 0; s < graspers.size(); ++s) {
      const json& grasp = t["grasp"];
      if (grasp.contains(graspers[s]) && grasp[graspers[s]]["success"].get<bool>()) ++hits[s][bin];
    }
  }
  return RateByBinSvg("Grasp success against " + label, label, edges, totals, series, hits);
}

std::string TrialCaption(const json& t) {
  std::string caption =
      EscapeHtml(t["object"].get<std::string>()) + " #" + std::to_string(t["index"].get<int>()) +
      ", camera " + Fixed(t["scene"]["camera_distance_m"], 2) + " m at " +
      Fixed(t["scene"]["camera_elevation_deg"], 0) + "&deg;, " +
      std::to_string(t["scene"]["visible_pixels"].get<int>()) + " px visible; classified " +
      EscapeHtml(t["classification"]["predicted"].get<std::string>()) + "<br>";
  for (const json& m : t["methods"]) {
    caption += EscapeHtml(m["method"].get<std::string>()) + ": " +
               EscapeHtml(m["status"].get<std::string>()) + ", Jaccard " + Fixed(m["jaccard"], 2);
    if (m.contains("rotation_error_deg")) {
      caption += ", " + Fixed(m["rotation_error_deg"], 1) + "&deg; / " +
                 Fixed(m["translation_error_mm"], 1) + " mm";
    }
    caption += "<br>";
  }
  for (const auto& [who, g] : t["grasp"].items()) {
    caption += "grasp " + EscapeHtml(who) + ": " +
               (g["success"].get<bool>() ? std::string("success")
                                         : EscapeHtml(g["failure"].get<std::string>())) +
               " ";
  }
  return caption;
}

std::string TrialCard(const fs::path& dir, const json& t, const HtmlReportOptions& options) {
  const std::string frames = TrialFramesPath(t);
  std::string html =
      "<figure class=\"trial\" id=\"" + EscapeHtml(fs::path(frames).filename().string()) + "\">";
  if (fs::exists(dir / frames / "overlay.png")) {
    html += "<div class=\"pictures\">";
    for (const char* name : {"overlay", "depth", "model"}) {
      const std::string full = frames + "/" + name + ".png";
      html += "<a href=\"" + EscapeHtml(full) + "\"><img src=\"" +
              EscapeHtml(frames + "/" + name + "_thumb.png") + "\" alt=\"" + name +
              "\" width=\"240\"></a>";
    }
    html += "</div>";
  } else {
    html += "<p class=\"muted\">Frames not saved: the replay below renders them.</p>";
  }
  html += "<figcaption>" + TrialCaption(t) + "<pre>" +
          EscapeHtml(ReplayCommand(t, options.classifier, options.paper_classifier)) +
          "</pre></figcaption></figure>";
  return html;
}

std::string GalleryHtml(const fs::path& dir, const json& table, const std::vector<json>& trials,
                        const HtmlReportOptions& options) {
  std::string html = "<h2 id=\"failures\">Failures</h2>";
  std::string successes;
  int failures = 0;
  for (const json& c : table["classes"]) {
    const std::string object = c["name"];
    std::map<std::string, std::vector<const json*>> by_reason;
    for (const json& t : trials) {
      if (t["object"] != object) continue;
      const std::string reason = GalleryFailure(t);
      if (!reason.empty()) {
        by_reason[reason].push_back(&t);
      } else if (fs::exists(dir / TrialFramesPath(t) / "overlay.png")) {
        successes += TrialCard(dir, t, options);
      }
    }
    if (by_reason.empty()) continue;
    html += "<h3>" + EscapeHtml(object) + "</h3>";
    for (const auto& [reason, list] : by_reason) {
      html += "<h4>" + EscapeHtml(reason) + " (" + std::to_string(list.size()) +
              ")</h4><div class=\"gallery\">";
      for (const json* t : list) html += TrialCard(dir, *t, options);
      html += "</div>";
      failures += static_cast<int>(list.size());
    }
  }
  if (failures == 0) html += "<p>No trial failed.</p>";
  html += "<h2 id=\"successes\">Successes (a sample)</h2>";
  html +=
      successes.empty() ? "<p>None saved.</p>" : "<div class=\"gallery\">" + successes + "</div>";
  return html;
}

constexpr const char* kStyle =
    "body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1400px}"
    "table{border-collapse:collapse;margin:8px 0 16px}th,td{border:1px solid #ccc;padding:3px 8px;"
    "text-align:right}thead th{background:#f3f3f3;text-align:center}tbody th{text-align:left}"
    ".muted{color:#777}.title{font-weight:600}svg text{font:11px sans-serif}"
    "svg .title{font:600 13px sans-serif}.gallery{display:flex;flex-wrap:wrap;gap:12px}"
    "figure.trial{border:1px solid #ddd;padding:8px;margin:0;max-width:760px}"
    ".pictures{display:flex;gap:4px}pre{white-space:pre-wrap;word-break:break-all;"
    "background:#f6f6f6;padding:4px;font-size:12px}";

}  // namespace

std::string GalleryFailure(const json& record) {
  const json& grasp = record.at("grasp");
  for (const char* who : {"proposed", "paper", "oracle"}) {
    if (!grasp.contains(who)) continue;
    const json& g = grasp[who];
    return g.at("success").get<bool>()
               ? ""
               : std::string(who) + ": " + g.at("failure").get<std::string>();
  }
  return "";
}

bool ReportKeepsFrames(const json& record) {
  return !GalleryFailure(record).empty() || record.at("index").get<int>() % 10 == 0;
}

std::string TrialFramesPath(const json& record) {
  return "trials/" + record.at("object").get<std::string>() + "-" +
         std::to_string(record.at("index").get<int>());
}

std::optional<Eigen::Isometry3d> RecordedEstimate(const json& record) {
  const json* chosen = nullptr;
  for (const json& m : record.at("methods")) {
    if (!m.contains("estimate")) continue;
    if (chosen == nullptr || m["method"] == "proposed") chosen = &m;
  }
  if (chosen == nullptr) return std::nullopt;
  const json& estimate = (*chosen)["estimate"];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 9; ++k) X.linear()(k / 3, k % 3) = estimate["cam_R_m2c"][k].get<double>();
  for (int k = 0; k < 3; ++k) X.translation()[k] = estimate["cam_t_m2c"][k].get<double>() / 1000.0;
  return X;
}

void WriteTrialPictures(const std::string& dir, const TrialPictures& pictures) {
  const RgbdFrame& frame = *pictures.frame;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw InputError(dir, "", "cannot create the folder: " + error.message());
  cv::Mat rgb(frame.height(), frame.width(), CV_8UC3,
              const_cast<std::uint8_t*>(pictures.overlay_rgb.data()));
  cv::Mat overlay;
  cv::cvtColor(rgb, overlay, cv::COLOR_RGB2BGR);
  const cv::Rect crop = TargetCrop(frame, pictures.instance);
  WriteWithThumbnail(dir, "overlay", overlay, crop);
  cv::Mat model;
  WriteWithThumbnail(dir, "depth", DepthPicture(frame, &model), crop);
  DrawPoints(frame, pictures.model_points, pictures.X_CO_truth, cv::Scalar(255, 0, 255), &model);
  if (pictures.X_CO_estimate) {
    DrawPoints(frame, pictures.model_points, *pictures.X_CO_estimate, cv::Scalar(0, 220, 0),
               &model);
  }
  WriteWithThumbnail(dir, "model", model, crop);
}

std::string ReplayCommand(const json& record, const std::string& classifier,
                          const std::string& paper_classifier) {
  const json& config = record.at("config");
  std::string command = "meshgrasp trial --object " + record.at("object").get<std::string>() +
                        " --seed " + std::to_string(record.at("seed").get<std::uint64_t>()) +
                        " --camera " + config.value("camera", std::string("realsense-f200"));
  std::string methods;
  bool proposed = false;
  for (const json& key : config.value("methods", json::array())) {
    methods += (methods.empty() ? "" : ",") + FlagName(key.get<std::string>());
    proposed = proposed || key == "proposed";
  }
  if (!methods.empty()) command += " --methods " + methods;
  if (config.contains("baseline_start")) {
    command += " --baseline-start " + config["baseline_start"].get<std::string>();
  }
  if (config.contains("max_other_objects")) {
    command += " --max-other-objects " + std::to_string(config["max_other_objects"].get<int>());
  }
  if (config.contains("max_distractors")) {
    command += " --max-distractors " + std::to_string(config["max_distractors"].get<int>());
  }
  if (config.contains("transfer_d_m")) {
    command += " --transfer-d " + config["transfer_d_m"].dump();
  }
  if (config.contains("surface_samples")) {
    command += " --surface-samples " + config["surface_samples"].dump();
  }
  if (config.value("split_wall_sides", false)) command += " --split-wall-sides";
  if (config.value("upright_prior", false)) command += " --upright-prior";
  if (config.value("stable_poses", false)) command += " --stable-poses";
  if (config.value("colour_holes", false)) command += " --colour-holes";
  if (config.contains("re_view")) {
    command += " --max-views " + std::to_string(config["re_view"].value("max_views", 1)) +
               " --re-view " + config["re_view"].value("policy", std::string("nbv"));
  } else if (proposed) {
    command += " --max-views 1";  // a bench without re-view (or from before it)
  }
  const json appearance = config.value("appearance", json::object());
  for (const auto& [field, flag] :
       std::map<std::string, std::string>{{"textures", "--textures"},
                                          {"lights", "--extra-lights"},
                                          {"camera_effects", "--camera-effects"},
                                          {"room", "--room"}}) {
    if (appearance.value(field, false)) command += " " + flag;
  }
  const json source = config.value("classifier", json::object());
  std::string model = classifier, paper_model = paper_classifier;
  if (model.empty() && source.value("source", "") == "file") model = source.value("path", "");
  if (paper_model.empty() && source.value("source", "") == "file") {
    paper_model = source.value("paper_path", "");
  }
  // A trained classifier must be the one the bench saved (--save-classifier).
  command += " --classifier " + (model.empty() ? std::string("CLASSIFIER.yml") : model);
  if (!paper_model.empty()) command += " --paper-classifier " + paper_model;
  return command + " --save replay-" + record.at("object").get<std::string>() + "-" +
         std::to_string(record.at("index").get<int>());
}

void WriteHtmlReport(const std::string& dir, const json& table, const std::vector<json>& trials,
                     const HtmlReportOptions& options) {
  const json& config = table.at("config");
  const std::vector<std::string> methods = config.at("methods").get<std::vector<std::string>>();
  std::string html =
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
      EscapeHtml(options.title) + "</title><style>" + kStyle + "</style></head><body><h1>" +
      EscapeHtml(options.title) + "</h1><p>" + std::to_string(trials.size()) + " trials, seed " +
      config["seed"].dump() + ", camera " + EscapeHtml(config.value("camera", std::string("?"))) +
      ", columns " + EscapeHtml(config["methods"].dump()) +
      (options.renderer.empty() ? "" : ", renderer " + EscapeHtml(options.renderer)) +
      ". <a href=\"#failures\">Failures</a> &middot; <a href=\"#successes\">"
      "Successes</a></p>";
  html += TablesHtml(table, methods);
  html += TimingHtml(table);
  html += "<h2>Distributions</h2><figure>" + JaccardPlot(table, trials, methods) + "</figure>";
  html += "<figure>" + SuccessByPlot(table, trials, "camera_distance_m", "camera distance (m)") +
          "</figure><figure>" +
          SuccessByPlot(table, trials, "camera_elevation_deg", "camera elevation (deg)") +
          "</figure>";
  html += GalleryHtml(dir, table, trials, options);
  html += "<h2>Configuration</h2><pre>" + EscapeHtml(config.dump(2)) + "</pre></body></html>\n";
  WriteTextFileAtomically((fs::path(dir) / "index.html").string(), html);
}

}  // namespace meshgrasp::tools
