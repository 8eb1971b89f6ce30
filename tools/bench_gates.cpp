#include "tools/bench_gates.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "perception/core/error.h"
#include "tools/bench_report.h"
#include "tools/svg_plot.h"

namespace meshgrasp::tools {
namespace {

using nlohmann::json;

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t") - begin + 1);
}

// The short names a user types for the figures gated most.
std::string ExpandShortName(const std::string& name) {
  static const std::map<std::string, std::string> names = {
      {"grasp", "grasp_success.proposed"},
      {"oracle", "grasp_success.oracle"},
      {"jaccard", "jaccard.proposed"},
      {"pose", "pose_success.proposed"},
      {"strict_pose", "strict_pose_success.proposed"},
      {"accuracy", "classification_accuracy"},
      {"re_view_grasp", "re_view.grasp_success.proposed"}};
  const auto found = names.find(name);
  return found != names.end() ? found->second : name;
}

// The figure at dotted `path` in a class entry, or null.
const json* Lookup(const json& entry, const std::string& path) {
  const json* node = &entry;
  std::stringstream parts(path);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
  }
  return node->is_number() ? node : nullptr;
}

std::string Format(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", value);
  return text;
}

}  // namespace

std::vector<Gate> ParseGates(const std::string& text, const std::string& flag) {
  std::vector<Gate> gates;
  std::stringstream entries(text);
  std::string entry;
  while (std::getline(entries, entry, ',')) {
    entry = Trim(entry);
    if (entry.empty()) continue;
    const size_t equals = entry.find('=');
    if (equals == std::string::npos) {
      throw InputError("", flag, "'" + entry + "' is not NAME=FLOOR (e.g. grasp=0.9)");
    }
    Gate gate;
    gate.spec = entry;
    std::string name = Trim(entry.substr(0, equals));
    const size_t colon = name.find(':');
    if (colon != std::string::npos) {
      gate.object = Trim(name.substr(0, colon));
      name = Trim(name.substr(colon + 1));
      if (gate.object.empty()) throw InputError("", flag, "'" + entry + "' has an empty object");
    }
    if (name.empty()) throw InputError("", flag, "'" + entry + "' has no figure name");
    gate.figure = ExpandShortName(name);
    const std::string value = Trim(entry.substr(equals + 1));
    char* end = nullptr;
    errno = 0;
    gate.floor = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || errno != 0 ||
        !std::isfinite(gate.floor)) {
      throw InputError("", flag, "'" + entry + "': the floor '" + value + "' is not a number");
    }
    gates.push_back(gate);
  }
  if (gates.empty()) throw InputError("", flag, "no gate given (e.g. grasp=0.9,jaccard=0.8)");
  return gates;
}

void ValidateGates(const std::vector<Gate>& gates, const json& config, const std::string& flag) {
  const std::vector<std::string> figures = ClassFigures(config);
  const std::vector<std::string> objects = config.at("objects").get<std::vector<std::string>>();
  for (const Gate& gate : gates) {
    if (std::find(figures.begin(), figures.end(), gate.figure) == figures.end()) {
      std::string known;
      for (const std::string& figure : figures) known += (known.empty() ? "" : ", ") + figure;
      throw InputError("", flag,
                       "'" + gate.spec + "': this bench's table has no figure '" + gate.figure +
                           "' (short names: grasp, oracle, jaccard, pose, strict_pose, accuracy; "
                           "figures: " +
                           known + ")");
    }
    if (!gate.object.empty() &&
        std::find(objects.begin(), objects.end(), gate.object) == objects.end()) {
      throw InputError("", flag,
                       "'" + gate.spec + "': '" + gate.object + "' is not one of the objects");
    }
  }
}

std::vector<GateVerdict> ApplyGates(const std::vector<Gate>& gates, const json& table) {
  std::vector<GateVerdict> verdicts;
  for (const Gate& gate : gates) {
    bool applied = false;
    for (const json& entry : table.at("classes")) {
      const std::string object = entry.at("name");
      if (!gate.object.empty() && gate.object != object) continue;
      applied = true;
      GateVerdict verdict;
      verdict.gate = &gate;
      verdict.object = object;
      verdict.samples = entry.value("samples", 0);
      const json* figure = Lookup(entry, gate.figure);
      if (figure == nullptr) {
        verdict.message = object + " " + gate.figure + ": not in the table";
      } else {
        verdict.value = figure->get<double>();
        verdict.passed = verdict.value >= gate.floor;
        verdict.message = object + " " + gate.figure + " " + Format(verdict.value) +
                          (verdict.passed ? " is at least " : " is under ") + Format(gate.floor) +
                          " (" + std::to_string(verdict.samples) + " samples)";
      }
      verdicts.push_back(verdict);
    }
    if (!applied) {
      // A gate on an object with no trials (a shard without it) holds nothing: a failure, not a
      // silent pass.
      GateVerdict verdict;
      verdict.gate = &gate;
      verdict.object = gate.object.empty() ? "(any object)" : gate.object;
      verdict.message = verdict.object + " " + gate.figure + ": no trials of it in the table";
      verdicts.push_back(verdict);
    }
  }
  return verdicts;
}

std::string JunitXml(const std::vector<GateVerdict>& verdicts, const std::string& suite_name) {
  const long failures = std::count_if(verdicts.begin(), verdicts.end(),
                                      [](const GateVerdict& v) { return !v.passed; });
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml += "<testsuites tests=\"" + std::to_string(verdicts.size()) + "\" failures=\"" +
         std::to_string(failures) + "\">\n";
  xml += "  <testsuite name=\"" + EscapeHtml(suite_name) + "\" tests=\"" +
         std::to_string(verdicts.size()) + "\" failures=\"" + std::to_string(failures) +
         "\" errors=\"0\" skipped=\"0\">\n";
  for (const GateVerdict& v : verdicts) {
    xml += "    <testcase classname=\"meshgrasp.bench." + EscapeHtml(v.object) + "\" name=\"" +
           EscapeHtml(v.gate->figure + " >= " + Format(v.gate->floor)) + "\"";
    if (v.passed) {
      xml += "/>\n";
    } else {
      xml += ">\n      <failure message=\"" + EscapeHtml(v.message) + "\">" +
             EscapeHtml(v.message) + "</failure>\n    </testcase>\n";
    }
  }
  xml += "  </testsuite>\n</testsuites>\n";
  return xml;
}

}  // namespace meshgrasp::tools
