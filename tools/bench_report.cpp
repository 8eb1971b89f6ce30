#include "tools/bench_report.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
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
  double svm_accuracy = 0.0;
};

std::string FailureList(const std::map<std::string, int>& counts) {
  std::string text;
  for (const auto& [reason, count] : counts) {
    text += (text.empty() ? "" : ", ") + reason + " " + std::to_string(count);
  }
  return text.empty() ? std::string("none") : text;
}

ClassSummary SummariseClass(const ObjectModel& model, const std::vector<json>& trials) {
  ClassSummary summary;
  int classified = 0, svm_classified = 0, grasped = 0, oracle = 0;
  std::map<std::string, double> jaccard, pose;
  std::map<std::string, int> proposed_failures, oracle_failures;
  for (const json& t : trials) {
    if (t["object"] != model.name) continue;
    ++summary.samples;
    classified += t["classification"]["correct"].get<bool>();
    svm_classified +=
        t["classification"].value("svm_correct", t["classification"]["correct"].get<bool>());
    const json& g = t["grasp"];
    grasped += g["proposed"]["success"].get<bool>();
    oracle += g["oracle"]["success"].get<bool>();
    if (!g["proposed"]["success"].get<bool>()) {
      ++proposed_failures[g["proposed"]["failure"].get<std::string>()];
    }
    if (!g["oracle"]["success"].get<bool>()) {
      ++oracle_failures[g["oracle"]["failure"].get<std::string>()];
    }
    for (const json& m : t["methods"]) {
      const std::string key = m["method"];
      jaccard[key] += m["jaccard"].get<double>();
      pose[key] += m["pose_success"].get<bool>();
    }
  }
  const int samples = summary.samples;
  if (samples == 0) return summary;
  json jaccard_json, pose_json;
  for (const RegistrationMethod method : grasp::kTrialMethods) {
    const char* key = MethodKey(method);
    jaccard_json[key] = jaccard[key] / samples;
    pose_json[key] = pose[key] / samples;
  }
  summary.entry = {{"name", model.name},
                   {"samples", samples},
                   {"classification_accuracy", static_cast<double>(classified) / samples},
                   {"jaccard", jaccard_json},
                   {"grasp_success",
                    {{"proposed", static_cast<double>(grasped) / samples},
                     {"oracle", static_cast<double>(oracle) / samples}}},
                   {"pose_success", pose_json}};
  summary.failures =
      "proposed " + FailureList(proposed_failures) + "; oracle " + FailureList(oracle_failures);
  summary.svm_accuracy = static_cast<double>(svm_classified) / samples;
  return summary;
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
    if (t["grasp"]["proposed"]["attempted"].get<bool>()) {
      stage_ms["grasp"].push_back(t["timing_ms"]["grasp"].get<double>());
    }
    trial_ms_sum += t["timing_ms"]["trial"].get<double>();
  }
  for (const char* stage : {"render", "segment", "classify", "register", "grasp", "trial"}) {
    (*timing)[stage] = Median(stage_ms[stage]);
  }
  *trials_per_second =
      trial_ms_sum > 0.0 ? static_cast<double>(trials.size()) / (trial_ms_sum / 1000.0) : 0.0;
}

// The paper's Table 1 layout, then grasp and pose success; the classifier's own accuracy, the
// failures and the stage timings below it.
std::string FormatTable(const json& table, const std::string& svm_text,
                        const std::string& failures_text) {
  std::string text;
  char line[512];
  std::snprintf(line, sizeof(line), "%-8s %7s %9s | %-41s | %-15s | %s\n", "", "Test", "Classif.",
                "Jaccard (Eq. 4)", "Grasp success", "Pose success (ADD-S < 0.1 d)");
  text += line;
  std::snprintf(line, sizeof(line),
                "%-8s %7s %9s | %8s %10s %10s %9s | %7s %7s | %8s %8s %8s %8s\n", "Category",
                "samples", "accuracy", "Proposed", "ICP-classic", "ICP-wnorm", "ICP-nonl",
                "propos.", "oracle", "propos.", "classic", "wnormals", "nonlin.");
  text += line;
  const char* proposed = MethodKey(grasp::kTrialMethods[0]);
  const char* classic = MethodKey(grasp::kTrialMethods[1]);
  const char* normals = MethodKey(grasp::kTrialMethods[2]);
  const char* nonlinear = MethodKey(grasp::kTrialMethods[3]);
  for (const json& c : table["classes"]) {
    std::snprintf(
        line, sizeof(line),
        "%-8s %7d %9s | %8.2f %10.2f %10.2f %9.2f | %7s %7s | %8s %8s %8s %8s\n",
        c["name"].get<std::string>().c_str(), c["samples"].get<int>(),
        Percent(c["classification_accuracy"]).c_str(), c["jaccard"][proposed].get<double>(),
        c["jaccard"][classic].get<double>(), c["jaccard"][normals].get<double>(),
        c["jaccard"][nonlinear].get<double>(), Percent(c["grasp_success"]["proposed"]).c_str(),
        Percent(c["grasp_success"]["oracle"]).c_str(), Percent(c["pose_success"][proposed]).c_str(),
        Percent(c["pose_success"][classic]).c_str(), Percent(c["pose_success"][normals]).c_str(),
        Percent(c["pose_success"][nonlinear]).c_str());
    text += line;
  }
  text +=
      "\nClassification is the SVM's class, re-decided by model fit where it hesitates between "
      "objects\n(DetectorOptions::verify_margin). The SVM alone: " +
      svm_text + "\n";
  text += "\nFailures:\n" + failures_text;
  const json& timing = table["timing_ms"];
  std::snprintf(line, sizeof(line),
                "\nMedian ms per trial: render %.1f, segment %.1f, classify %.1f, register %.1f, "
                "grasp %.1f, trial %.1f; %.2f trials/s (single thread)\n",
                timing["render"].get<double>(), timing["segment"].get<double>(),
                timing["classify"].get<double>(), timing["register"].get<double>(),
                timing["grasp"].get<double>(), timing["trial"].get<double>(),
                table["trials_per_second"].get<double>());
  text += line;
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
                   {"status", ToString(m.registration.status)},
                   {"fitness", m.registration.fitness},
                   {"rmse_mm", m.registration.inlier_rmse_m * 1000.0},
                   {"pose_success", m.pose_success},
                   {"jaccard", m.jaccard},
                   {"regions", regions},
                   {"register_ms", m.register_ms}};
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
  return {{"object", t.object},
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
            {"correct", t.classified}}},
          {"methods", methods},
          {"grasp", {{"proposed", GraspJson(t.proposed)}, {"oracle", GraspJson(t.oracle)}}},
          {"timing_ms",
           {{"render", t.timing.render_ms},
            {"segment", t.timing.segment_ms},
            {"classify", t.timing.classify_ms},
            {"register", t.timing.register_ms},
            {"grasp", t.timing.grasp_ms},
            {"trial", t.timing.trial_ms}}}};
}

json TrialMethodKeys() {
  json keys = json::array();
  for (const RegistrationMethod method : grasp::kTrialMethods) keys.push_back(MethodKey(method));
  return keys;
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
      } catch (const json::parse_error& error) {
        throw InputError(path, where, std::string("not JSON: ") + error.what());
      }
      for (const char* key : {"object", "index", "seed", "config", "methods", "grasp",
                              "classification", "timing_ms"}) {
        if (!record.is_object() || !record.contains(key)) {
          throw InputError(path, where + ": " + key, "missing: not a bench trial record");
        }
      }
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

BenchTable AggregateTrials(std::vector<json> trials, const ObjectLibrary& library,
                           const json& config) {
  SortTrials(library, &trials);
  json classes = json::array();
  std::string failures_text, svm_text;
  for (const ObjectModel& model : library.objects()) {
    const ClassSummary summary = SummariseClass(model, trials);
    if (summary.samples == 0) continue;
    classes.push_back(summary.entry);
    failures_text += "  " + model.name + ": " + summary.failures + "\n";
    svm_text += (svm_text.empty() ? "" : ", ") + model.name + " " + Percent(summary.svm_accuracy);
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
  table.text = FormatTable(table.json, svm_text, failures_text);
  return table;
}

}  // namespace meshgrasp::tools
