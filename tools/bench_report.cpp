#include "tools/bench_report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "perception/core/error.h"

namespace meshgrasp::tools {
namespace {

using nlohmann::json;

json Rect(const PixelRect& r) { return {{"x", r.x}, {"y", r.y}, {"w", r.w}, {"h", r.h}}; }

json PoseJson(const Eigen::Isometry3d& X) {
  json rotation = json::array();
  for (int k = 0; k < 9; ++k) rotation.push_back(X.linear()(k / 3, k % 3));
  const Eigen::Vector3d t_mm = X.translation() * 1000.0;
  return {{"cam_R_m2c", rotation}, {"cam_t_m2c", {t_mm.x(), t_mm.y(), t_mm.z()}}};
}

json GraspJson(const grasp::GraspOutcome& g) {
  json out = {{"attempted", g.attempted},
              {"success", g.success},
              {"failure", grasp::ToString(g.failure)},
              {"frame", g.frame},
              {"feasible_frames", g.feasible_frames},
              {"wall_ms", g.wall_ms}};
  if (!g.first_rejection.empty()) out["first_rejection"] = g.first_rejection;
  if (g.attempted) {
    const grasp::GraspAttempt& a = g.attempt;
    out["approach_collision"] = a.approach_collision;
    out["approach_detail"] = a.approach_detail;
    out["approach_push_mm"] = a.approach_push_m * 1000.0;
    out["approach_tracking_mm"] = a.approach_tracking_m * 1000.0;
    out["held_after_close"] = a.held_after_close;
    out["opening_after_close_mm"] = a.opening_after_close_m * 1000.0;
    out["grip_force_n"] = a.grip_force_n;
    out["rise_mm"] = a.rise_m * 1000.0;
    out["tilt_deg"] = a.tilt_rad * 180.0 / M_PI;
    out["touches_both_at_end"] = a.touches_both_at_end;
    out["simulated_s"] = a.simulated_s;
  }
  return out;
}

// A trial's re-view: each view's camera and what the rule found of it, the view grasped from,
// and the grasps on it.
json ReViewJson(const grasp::ReViewOutcome& r) {
  json views = json::array();
  for (const grasp::ViewRecord& v : r.views) {
    const grasp::ViewEvidence& e = v.evidence;
    views.push_back({{"camera_distance_m", v.placement.distance_m},
                     {"camera_elevation_deg", v.placement.elevation_rad * 180.0 / M_PI},
                     {"camera_azimuth_deg", v.placement.azimuth_rad * 180.0 / M_PI},
                     {"reason", v.reason},
                     {"segmented", e.segmented},
                     {"classified", e.classified},
                     {"registration_failure", e.registration_failure},
                     {"fitness", e.fitness},
                     {"segment_pixels", e.segment_pixels},
                     {"feasible_grasp", e.feasible_grasp},
                     {"region_points_confirmed", e.region_points_confirmed},
                     {"ms", v.ms},
                     {"choose_ms", v.choose_ms}});
  }
  return {{"views", static_cast<int>(r.views.size())},
          {"final_view", r.final_view},
          {"steps", views},
          {"proposed", GraspJson(r.proposed)},
          {"oracle", GraspJson(r.oracle)},
          {"extra_ms", r.extra_ms}};
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string Percent(double fraction) {
  char text[16];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
  return text;
}

// Puts trials in the table's order (the library's objects, then each object's trial index),
// refusing trials of objects the library lacks and any trial given twice.
void SortTrials(const ObjectLibrary& library, std::vector<json>* trials) {
  std::map<std::string, int> order;
  for (size_t i = 0; i < library.objects().size(); ++i) order[library.objects()[i].name] = i;
  for (const json& t : *trials) {
    if (!order.count(t["object"].get<std::string>())) {
      throw InputError(
          "", "object",
          "trial of '" + t["object"].get<std::string>() + "', which is not in the object library");
    }
  }
  std::sort(trials->begin(), trials->end(), [&order](const json& a, const json& b) {
    const int oa = order.at(a["object"].get<std::string>());
    const int ob = order.at(b["object"].get<std::string>());
    return oa != ob ? oa < ob : a["index"].get<int>() < b["index"].get<int>();
  });
  for (size_t i = 1; i < trials->size(); ++i) {
    const json& t = (*trials)[i];
    if (t["object"] == (*trials)[i - 1]["object"] && t["index"] == (*trials)[i - 1]["index"]) {
      throw InputError("", "index",
                       "trial " + t["index"].dump() + " of " + t["object"].get<std::string>() +
                           " appears twice (overlapping shards?)");
    }
  }
}

// One object's trials summed up: its entry of the JSON contract's classes, its failure counts
// and the classifier's own accuracy for the printed table.
struct ClassSummary {
  int samples = 0;
  json entry;
  std::string failures;  ///< "proposed <reason> <count>, ...; oracle ..."
  std::string re_view;   ///< the re-view's row of the printed table, "" without re-view
  std::string re_view_failures;
};

// The re_view block of a class entry (the bench re-viewed: config "re_view"): grasp success
// with re-view, the views used, the reasons the first view was not good enough, the failures
// after re-view and the extra time; and its printed row.
void SummariseReView(const std::string& name, const std::vector<const json*>& trials, int max_views,
                     const json& first_view_success, ClassSummary* summary) {
  int proposed = 0, oracle = 0, views = 0, re_viewed = 0;
  double extra_ms = 0.0, extra_re_viewed_ms = 0.0;
  std::map<std::string, int> failures, oracle_failures, reasons;
  std::vector<int> histogram(max_views, 0);
  for (const json* t : trials) {
    // A record without the block (none is written without the proposed grasp) is its first view.
    const json r = t->contains("re_view") ? t->at("re_view")
                                          : json{{"views", 1},
                                                 {"steps", json::array({json{{"reason", ""}}})},
                                                 {"extra_ms", 0.0},
                                                 {"proposed", t->at("grasp").at("proposed")},
                                                 {"oracle", t->at("grasp").at("oracle")}};
    const int used = r["views"].get<int>();
    views += used;
    if (used >= 1 && used <= max_views) ++histogram[used - 1];
    const std::string first_reason = r["steps"][0]["reason"].get<std::string>();
    if (!first_reason.empty()) ++reasons[first_reason];
    if (used > 1) {
      ++re_viewed;
      extra_re_viewed_ms += r["extra_ms"].get<double>();
    }
    extra_ms += r["extra_ms"].get<double>();
    proposed += r["proposed"]["success"].get<bool>();
    oracle += r["oracle"]["success"].get<bool>();
    if (!r["proposed"]["success"].get<bool>()) ++failures[r["proposed"]["failure"]];
    if (!r["oracle"]["success"].get<bool>()) ++oracle_failures[r["oracle"]["failure"]];
  }
  const int n = static_cast<int>(trials.size());
  if (n == 0) return;
  json hist = json::object();
  std::string hist_text;
  for (int k = 0; k < max_views; ++k) {
    hist[std::to_string(k + 1)] = histogram[k];
    hist_text += (k ? "/" : "") + std::to_string(histogram[k]);
  }
  summary->entry["re_view"] = {
      {"grasp_success",
       {{"proposed", static_cast<double>(proposed) / n},
        {"oracle", static_cast<double>(oracle) / n}}},
      {"mean_views", static_cast<double>(views) / n},
      {"views_histogram", hist},
      {"re_viewed", re_viewed},
      {"first_view_reasons", reasons},
      {"failures", failures},
      {"oracle_failures", oracle_failures},
      {"extra_ms", extra_ms / n},
      {"extra_ms_re_viewed", re_viewed > 0 ? extra_re_viewed_ms / re_viewed : 0.0}};
  char row[256];
  std::snprintf(
      row, sizeof(row), "  %-8s %10s %10s %10s %10.2f %12s %10.1f %12.1f\n", name.c_str(),
      first_view_success.is_number() ? Percent(first_view_success.get<double>()).c_str() : "-",
      Percent(static_cast<double>(proposed) / n).c_str(),
      Percent(static_cast<double>(oracle) / n).c_str(), static_cast<double>(views) / n,
      hist_text.c_str(), extra_ms / n, re_viewed > 0 ? extra_re_viewed_ms / re_viewed : 0.0);
  summary->re_view = row;
  summary->re_view_failures = "  " + name + ": proposed " + FailureList(failures) + "; oracle " +
                              FailureList(oracle_failures) + "; first view " +
                              FailureList(reasons) + "\n";
}

// The scoring rules (README, "How Table 1 is scored"): Jaccard is the mean of the methods'
// scored `jaccard` over the samples whose truth shows a region (0 for a sample the pipeline did
// not segment); the others are counted apart, and the hidden regions of the scored ones are
// counted as left out. Pose and grasp success are over every sample.
ClassSummary SummariseClass(const ObjectModel& model, const std::vector<json>& trials,
                            const std::vector<std::string>& methods, int re_view_max_views) {
  ClassSummary summary;
  int classified = 0, svm_classified = 0, scored = 0, without_region = 0, left_out = 0;
  const std::vector<std::string> graspers = GraspKeys(methods);
  std::map<std::string, double> jaccard, pose_jaccard, pose, strict, grasped;
  std::map<std::string, std::map<std::string, int>> failures;
  int paper_segmented = 0, paper_classified = 0;
  for (const json& t : trials) {
    if (t["object"] != model.name) continue;
    ++summary.samples;
    classified += t["classification"]["correct"].get<bool>();
    svm_classified +=
        t["classification"].value("svm_correct", t["classification"]["correct"].get<bool>());
    const json& g = t["grasp"];
    for (const std::string& who : graspers) {
      if (!g.contains(who)) continue;
      grasped[who] += g[who]["success"].get<bool>();
      if (!g[who]["success"].get<bool>()) ++failures[who][g[who]["failure"].get<std::string>()];
    }
    const int visible = t["truth"]["visible_regions"].get<int>();
    const bool has_region = visible > 0;
    if (has_region) {
      ++scored;
      left_out += t["truth"]["regions"].get<int>() - visible;
    } else {
      ++without_region;
    }
    for (const json& m : t["methods"]) {
      const std::string key = m["method"];
      if (has_region) {
        jaccard[key] += m["jaccard"].get<double>();
        pose_jaccard[key] += m["pose_jaccard"].get<double>();
      }
      pose[key] += m["pose_success"].get<bool>();
      strict[key] += m["strict_pose_success"].get<bool>();
      if (key == "paper") {
        paper_segmented += m["segmented"].get<bool>();
        paper_classified += m["classified"].get<bool>();
      }
    }
  }
  const int samples = summary.samples;
  if (samples == 0) return summary;
  const auto share = [](double count, int of) { return of > 0 ? count / of : 0.0; };
  json jaccard_json, pose_jaccard_json, pose_json, strict_json, grasp_json;
  for (const std::string& key : methods) {
    jaccard_json[key] = share(jaccard[key], scored);
    pose_jaccard_json[key] = share(pose_jaccard[key], scored);
    pose_json[key] = share(pose[key], samples);
    strict_json[key] = share(strict[key], samples);
  }
  for (const std::string& who : graspers) grasp_json[who] = share(grasped[who], samples);
  summary.entry = {{"name", model.name},
                   {"samples", samples},
                   {"classification_accuracy", share(classified, samples)},
                   {"svm_accuracy", share(svm_classified, samples)},
                   {"jaccard", jaccard_json},
                   {"pose_jaccard", pose_jaccard_json},
                   {"samples_scored", scored},
                   {"samples_without_visible_region", without_region},
                   {"regions_left_out", left_out},
                   {"grasp_success", grasp_json},
                   {"pose_success", pose_json},
                   {"strict_pose_success", strict_json}};
  if (std::find(methods.begin(), methods.end(), "paper") != methods.end()) {
    summary.entry["paper_pipeline"] = {
        {"segmentation_accuracy", share(paper_segmented, samples)},
        {"classification_accuracy", share(paper_classified, samples)}};
  }
  for (const std::string& who : graspers) {
    summary.failures +=
        (summary.failures.empty() ? "" : "; ") + who + " " + FailureList(failures[who]);
  }
  if (re_view_max_views > 0) {
    std::vector<const json*> re_viewed;
    for (const json& t : trials) {
      if (t["object"] == model.name) re_viewed.push_back(&t);
    }
    SummariseReView(model.name, re_viewed, re_view_max_views, grasp_json.value("proposed", json()),
                    &summary);
  }
  return summary;
}

}  // namespace

std::string FailureList(const std::map<std::string, int>& counts) {
  std::string text;
  for (const auto& [reason, count] : counts) {
    text += (text.empty() ? "" : ", ") + reason + " " + std::to_string(count);
  }
  return text.empty() ? std::string("none") : text;
}

std::vector<std::string> GraspKeys(const std::vector<std::string>& methods) {
  std::vector<std::string> keys;
  for (const char* key : {"proposed", "paper"}) {
    if (std::find(methods.begin(), methods.end(), key) != methods.end()) keys.push_back(key);
  }
  keys.push_back("oracle");
  return keys;
}

const std::vector<std::string>& BreakdownStages() {
  static const std::vector<std::string> stages = {
      "world",      "settle",         "draw",        "sensor",     "other_methods", "score",
      "grasp_plan", "grasp_approach", "grasp_close", "grasp_lift", "paper_grasp",   "oracle"};
  return stages;
}

std::vector<std::string> ClassFigures(const json& config) {
  const std::vector<std::string> methods = config.at("methods").get<std::vector<std::string>>();
  std::vector<std::string> figures = {
      "samples",        "classification_accuracy",        "svm_accuracy",
      "samples_scored", "samples_without_visible_region", "regions_left_out"};
  for (const char* block : {"jaccard", "pose_jaccard", "pose_success", "strict_pose_success"}) {
    for (const std::string& key : methods) figures.push_back(std::string(block) + "." + key);
  }
  for (const std::string& who : GraspKeys(methods)) figures.push_back("grasp_success." + who);
  if (std::find(methods.begin(), methods.end(), "paper") != methods.end()) {
    figures.push_back("paper_pipeline.segmentation_accuracy");
    figures.push_back("paper_pipeline.classification_accuracy");
  }
  if (config.contains("re_view")) {
    for (const char* figure : {"re_view.grasp_success.proposed", "re_view.grasp_success.oracle",
                               "re_view.mean_views", "re_view.extra_ms"}) {
      figures.push_back(figure);
    }
  }
  return figures;
}

namespace {

// Whether trial record `t` holds a proposed grasp that was executed (none when `--methods`
// left the proposed method out).
bool ProposedGraspAttempted(const json& t) {
  const json& grasp = t.at("grasp");
  return grasp.contains("proposed") && grasp["proposed"].at("attempted").get<bool>();
}

// The median of each stage's time over the trials (the grasp's over the trials that attempted
// one), and the trials per second of their summed trial times.
void StageTimings(const std::vector<json>& trials, json* timing, double* trials_per_second) {
  std::map<std::string, std::vector<double>> stage_ms;
  double trial_ms_sum = 0.0;
  for (const json& t : trials) {
    for (const char* stage : {"render", "segment", "classify", "register", "trial"}) {
      stage_ms[stage].push_back(t["timing_ms"][stage].get<double>());
    }
    if (ProposedGraspAttempted(t)) {
      stage_ms["grasp"].push_back(t["timing_ms"]["grasp"].get<double>());
    }
    trial_ms_sum += t["timing_ms"]["trial"].get<double>();
  }
  for (const char* stage : {"render", "segment", "classify", "register", "grasp", "trial"}) {
    (*timing)[stage] = Median(stage_ms[stage]);
  }
  // The profile's finer stages, median over the trials whose records hold them (records written
  // before the breakdown existed do not): the grasp's phases over the attempted grasps, the
  // paper's and the oracle's over the trials that ran them.
  json breakdown = json::object();
  for (const std::string& stage : BreakdownStages()) {
    std::vector<double> values;
    const bool grasp_phase = stage.rfind("grasp_", 0) == 0;
    for (const json& t : trials) {
      if (!t["timing_ms"].contains(stage)) continue;
      if (grasp_phase && !ProposedGraspAttempted(t)) continue;
      const double ms = t["timing_ms"][stage].get<double>();
      if ((stage == "oracle" || stage == "paper_grasp") && ms <= 0.0) {
        continue;
      }
      values.push_back(ms);
    }
    if (!values.empty()) breakdown[stage] = Median(values);
  }
  (*timing)["breakdown"] = breakdown;
  *trials_per_second =
      trial_ms_sum > 0.0 ? static_cast<double>(trials.size()) / (trial_ms_sum / 1000.0) : 0.0;
}

// Table 1's printed names of the method keys.
std::string ColumnName(const std::string& key) {
  static const std::map<std::string, std::string> names = {{"proposed", "Proposed"},
                                                           {"paper", "Paper"},
                                                           {"prerejective", "Prerej."},
                                                           {"icp_classic", "ICP-class"},
                                                           {"icp_withnormals", "ICP-wnorm"},
                                                           {"icp_nonlinear", "ICP-nonl"},
                                                           {"oracle", "oracle"}};
  const auto found = names.find(key);
  return found != names.end() ? found->second : key;
}

// The paper's Table 1 layout (classification accuracy, then Jaccard per method), then grasp,
// pose and strict pose success; the SVM's own accuracy, the counts the scoring leaves out, the
// failures and the stage timings below it.
std::string FormatTable(const json& table, const std::vector<std::string>& methods,
                        const std::string& failures_text) {
  const std::vector<std::string> graspers = GraspKeys(methods);
  std::string text;
  char cell[64];
  const auto row = [&text, &cell](const char* format, const auto& value, int width) {
    std::snprintf(cell, sizeof(cell), format, width, value);
    text += cell;
  };
  const auto section = [&](const std::string& title, const std::vector<std::string>& keys) {
    const int width = static_cast<int>(keys.size()) * 10;
    std::snprintf(cell, sizeof(cell), " | %-*s", width - 1, title.c_str());
    text += cell;
  };
  // Header: sections, then columns.
  std::snprintf(cell, sizeof(cell), "%-8s %7s %9s", "", "Test", "Classif.");
  text += cell;
  section("Jaccard (Eq. 4)", methods);
  section("Grasp success", graspers);
  section("Pose success (strict)", methods);
  text += "\n";
  std::snprintf(cell, sizeof(cell), "%-8s %7s %9s", "Category", "samples", "accuracy");
  text += cell;
  for (const auto* keys : {&methods, &graspers, &methods}) {
    text += " |";
    for (const std::string& key : *keys) row("%*s", ColumnName(key).c_str(), 10);
  }
  text += "\n";
  std::string counts;
  for (const json& c : table["classes"]) {
    std::snprintf(cell, sizeof(cell), "%-8s %7d %9s", c["name"].get<std::string>().c_str(),
                  c["samples"].get<int>(), Percent(c["classification_accuracy"]).c_str());
    text += cell;
    text += " |";
    for (const std::string& key : methods) row("%*.2f", c["jaccard"][key].get<double>(), 10);
    text += " |";
    for (const std::string& key : graspers) {
      row("%*s", Percent(c["grasp_success"][key]).c_str(), 10);
    }
    text += " |";
    for (const std::string& key : methods) {
      row("%*s", Percent(c["strict_pose_success"][key]).c_str(), 10);
    }
    text += "\n";
    std::snprintf(cell, sizeof(cell), "  %-8s %9s %14d %16d\n",
                  c["name"].get<std::string>().c_str(), Percent(c["svm_accuracy"]).c_str(),
                  c["regions_left_out"].get<int>(), c["samples_without_visible_region"].get<int>());
    counts += cell;
  }
  text +=
      "\nJaccard is 0 for a misclassified or unsegmented sample, over the regions the truth shows "
      "(README, \"How Table 1 is scored\").\nClassification is the SVM's class, re-decided by "
      "model fit where it hesitates (DetectorOptions::verify_margin); the paper column's is its "
      "grey-HOG SVM's. Strict pose: 5 degrees and 1 cm, symmetry-aware.\n\n"
      "  class    SVM alone  regions hidden  samples without\n" +
      counts;
  text += "\nFailures:\n" + failures_text;
  const json& timing = table["timing_ms"];
  char line[512];
  std::snprintf(line, sizeof(line),
                "\nMedian ms per trial: render %.1f, segment %.1f, classify %.1f, register %.1f, "
                "grasp %.1f, trial %.1f; %.2f trials/s per worker (1000 / the median trial)\n",
                timing["render"].get<double>(), timing["segment"].get<double>(),
                timing["classify"].get<double>(), timing["register"].get<double>(),
                timing["grasp"].get<double>(), timing["trial"].get<double>(),
                table["trials_per_second"].get<double>());
  text += line;
  const json& breakdown = timing.value("breakdown", json::object());
  if (!breakdown.empty()) {
    text += "  breakdown:";
    bool first = true;
    for (const std::string& stage : BreakdownStages()) {
      if (!breakdown.contains(stage)) continue;
      std::snprintf(line, sizeof(line), "%s %s %.1f", first ? "" : ",", stage.c_str(),
                    breakdown[stage].get<double>());
      text += line;
      first = false;
    }
    text += "\n";
  }
  return text;
}

}  // namespace

json TrialJson(const grasp::TrialResult& t, int index, const json& config) {
  json methods = json::array();
  for (const grasp::MethodOutcome& m : t.methods) {
    json regions = json::array();
    for (const grasp::RegionScore& r : m.regions) {
      regions.push_back({{"region", r.region},
                         {"predicted", Rect(r.predicted)},
                         {"truth", Rect(r.truth)},
                         {"predicted_hidden", r.predicted_hidden},
                         {"truth_hidden", r.truth_hidden},
                         {"jaccard", r.jaccard}});
    }
    json method = {{"method", MethodKey(m.method)},
                   {"segmented", m.segmented},
                   {"predicted_class_id", m.predicted_class},
                   {"classified", m.classified},
                   {"status", ToString(m.registration.status)},
                   {"fitness", m.registration.fitness},
                   {"rmse_mm", m.registration.inlier_rmse_m * 1000.0},
                   {"pose_success", m.pose_success},
                   {"strict_pose_success", m.strict_pose_success},
                   {"jaccard", m.jaccard},
                   {"pose_jaccard", m.pose_jaccard},
                   {"regions", regions},
                   {"register_ms", m.register_ms},
                   {"icp_without_correspondences", m.registration.icp_without_correspondences}};
    if (m.registration.status == RegistrationStatus::kOk) {
      method["add_s_mm"] = m.error.add_s_m * 1000.0;
      method["add_s_relative"] = m.error.add_s_relative;
      method["rotation_error_deg"] = m.error.rotation_rad * 180.0 / M_PI;
      method["translation_error_mm"] = m.error.translation_m * 1000.0;
      method["estimate"] = PoseJson(m.registration.X_CM);
    }
    methods.push_back(method);
  }
  json ranking = json::array();
  for (const ClassScore& c : t.class_ranking) {
    ranking.push_back({{"class_id", c.class_id}, {"score", c.score}});
  }
  json fits = json::array();
  for (const auto& [class_id, score] : t.class_fits) {
    fits.push_back({{"class_id", class_id}, {"fit", score}});
  }
  // The grasps of the pipelines the configuration ran (config["methods"]), and the oracle's.
  json grasp = {{"oracle", GraspJson(t.oracle)}};
  const json& run = config.at("methods");
  if (std::find(run.begin(), run.end(), "proposed") != run.end()) {
    grasp["proposed"] = GraspJson(t.proposed);
  }
  if (std::find(run.begin(), run.end(), "paper") != run.end()) grasp["paper"] = GraspJson(t.paper);
  json record = {{"object", t.object},
                 {"class_id", t.class_id},
                 {"index", index},
                 {"seed", t.seed},
                 {"config", config},
                 {"scene",
                  {{"other_objects", t.other_objects},
                   {"distractors", t.distractors},
                   {"lying", t.lying},
                   {"camera_distance_m", t.camera_distance_m},
                   {"camera_elevation_deg", t.camera_elevation_rad * 180.0 / M_PI},
                   {"visible_pixels", t.visible_pixels}}},
                 {"segmentation",
                  {{"segmented", t.segmented},
                   {"segment", t.segment},
                   {"pixels", t.segment_pixels},
                   {"purity", t.segment_purity},
                   {"merged_segments", t.merged_segments}}},
                 {"classification",
                  {{"predicted", t.predicted_name},
                   {"predicted_class_id", t.predicted_class},
                   {"score", t.class_score},
                   {"ranking", ranking},
                   {"verified", fits},
                   {"svm_correct", t.svm_classified},
                   {"pose_check",
                    {{"passed", t.pose_check.passed},
                     {"reason", t.pose_check.reason},
                     {"seen_through", t.pose_check.seen_through},
                     {"segment_extent_m", t.pose_check.segment_extent_m}}},
                   {"correct", t.classified}}},
                 {"truth", {{"regions", t.regions}, {"visible_regions", t.visible_regions}}},
                 {"methods", methods},
                 {"grasp", grasp},
                 {"timing_ms",
                  {{"render", t.timing.render_ms},
                   {"segment", t.timing.segment_ms},
                   {"classify", t.timing.classify_ms},
                   {"register", t.timing.register_ms},
                   {"grasp", t.timing.grasp_ms},
                   {"trial", t.timing.trial_ms},
                   {"world", t.timing.world_ms},
                   {"settle", t.timing.settle_ms},
                   {"draw", t.timing.draw_ms},
                   {"sensor", t.timing.sensor_ms},
                   {"other_methods", t.timing.other_methods_ms},
                   {"score", t.timing.score_ms},
                   {"grasp_plan", t.timing.grasp_plan_ms},
                   {"grasp_approach", t.timing.grasp_approach_ms},
                   {"grasp_close", t.timing.grasp_close_ms},
                   {"grasp_lift", t.timing.grasp_lift_ms},
                   {"paper_grasp", t.timing.paper_grasp_ms},
                   {"oracle", t.timing.oracle_ms}}}};
  if (t.re_view.ran) record["re_view"] = ReViewJson(t.re_view);
  return record;
}

json TrialMethodKeys(const std::vector<RegistrationMethod>& methods) {
  json keys = json::array();
  for (const RegistrationMethod method : methods) keys.push_back(MethodKey(method));
  return keys;
}

namespace {

// What every reader of trial records asks of one: an object with the keys a table is made from.
void CheckTrialRecord(const json& record, const std::string& path, const std::string& where) {
  for (const char* key : {"object", "index", "seed", "config", "methods", "grasp", "classification",
                          "truth", "timing_ms"}) {
    if (!record.is_object() || !record.contains(key)) {
      throw InputError(path, where + ": " + key, "missing: not a bench trial record");
    }
  }
  if (!record["object"].is_string() || !record["index"].is_number_integer()) {
    throw InputError(path, where + ": object", "object must be a name and index a whole number");
  }
}

}  // namespace

TrialKey KeyOf(const json& record) {
  return {record["object"].get<std::string>(), record["index"].get<int>()};
}

std::vector<json> ReadTrialLines(const std::vector<std::string>& paths) {
  std::vector<json> trials;
  json first_config;
  std::string first_path;
  for (const std::string& path : paths) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "", "cannot open the trials file");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::string where = "line " + std::to_string(number);
      json record;
      try {
        record = json::parse(line);
      } catch (const json::exception& error) {  // out_of_range too: a number beyond a double
        throw InputError(path, where, std::string("not JSON: ") + error.what());
      }
      CheckTrialRecord(record, path, where);
      if (first_path.empty()) {
        first_path = path;
        first_config = record["config"];
      } else if (record["config"] != first_config) {
        throw InputError(path, where + ": config",
                         "this trial comes from another bench configuration than " + first_path +
                             "'s first trial");
      }
      trials.push_back(std::move(record));
    }
  }
  if (trials.empty()) throw InputError(paths.empty() ? "" : paths.front(), "", "no trials");
  return trials;
}

std::vector<json> ReadFinishedTrials(const std::string& path, const json& config) {
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "cannot open the trials file to resume it");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::vector<json> trials;
  std::set<TrialKey> seen;
  std::size_t pos = 0, whole = 0;  // `whole`: the end of the last complete record
  for (int number = 1; pos < text.size(); ++number) {
    const std::size_t newline = text.find('\n', pos);
    const bool last = newline == std::string::npos;
    const std::string line = text.substr(pos, last ? std::string::npos : newline - pos);
    const std::size_t next = last ? text.size() : newline + 1;
    const std::string where = "line " + std::to_string(number);
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      pos = whole = next;
      continue;
    }
    json record;
    try {
      record = json::parse(line);
    } catch (const json::exception& error) {  // out_of_range too: a number beyond a double
      if (last) break;                        // the kill cut this record short
      throw InputError(path, where, std::string("not JSON: ") + error.what());
    }
    if (last) break;  // JSON, but its newline was never written: run again
    CheckTrialRecord(record, path, where);
    if (record["config"] != config) {
      throw InputError(path, where + ": config",
                       "this file holds trials of another bench configuration; resume with the "
                       "same flags, or write to another --jsonl");
    }
    const TrialKey key = KeyOf(record);
    if (!seen.insert(key).second) {
      throw InputError(path, where,
                       "trial " + key.first + " " + std::to_string(key.second) + " appears twice");
    }
    trials.push_back(std::move(record));
    pos = whole = next;
  }
  if (whole < text.size()) std::filesystem::resize_file(path, whole);
  return trials;
}

BenchTable AggregateTrials(std::vector<json> trials, const ObjectLibrary& library,
                           const json& config) {
  SortTrials(library, &trials);
  std::vector<std::string> methods;
  if (!config.contains("methods") || !config["methods"].is_array()) {
    throw InputError("", "config.methods", "missing: not a bench configuration");
  }
  for (const json& key : config["methods"]) methods.push_back(key.get<std::string>());
  const int re_view_max_views =
      config.contains("re_view") ? config["re_view"].at("max_views").get<int>() : 0;
  json classes = json::array();
  std::string failures_text, re_view_text, re_view_failures;
  for (const ObjectModel& model : library.objects()) {
    const ClassSummary summary = SummariseClass(model, trials, methods, re_view_max_views);
    if (summary.samples == 0) continue;
    classes.push_back(summary.entry);
    failures_text += "  " + model.name + ": " + summary.failures + "\n";
    re_view_text += summary.re_view;
    re_view_failures += summary.re_view_failures;
  }
  json timing;
  double trials_per_second = 0.0;
  StageTimings(trials, &timing, &trials_per_second);
  BenchTable table;
  table.config = config;
  table.json = {{"config", config},
                {"classes", classes},
                {"timing_ms", timing},
                {"trials_per_second", trials_per_second}};
  table.text = FormatTable(table.json, methods, failures_text);
  if (!re_view_text.empty()) {
    char head[256];
    std::snprintf(head, sizeof(head),
                  "\nWith re-view (policy %s, at most %d views; the proposed grasp):\n"
                  "  %-8s %10s %10s %10s %10s %12s %10s %12s\n",
                  config["re_view"].value("policy", "").c_str(), re_view_max_views, "class",
                  "1st view", "re-view", "oracle", "mean views", "views 1/2/..", "extra ms",
                  "ms/re-view");
    table.text += head + re_view_text + "Failures after re-view:\n" + re_view_failures;
  }
  return table;
}

}  // namespace meshgrasp::tools
