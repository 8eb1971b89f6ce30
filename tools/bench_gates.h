#pragma once
// Gates on the bench's table for a user's CI: `--fail-under grasp=0.9,jaccard=0.8` holds every
// object's figure to a floor, and `--junit FILE` writes the verdicts as JUnit XML (a test case
// per object and gate) so that CI systems show them natively.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace meshgrasp::tools {

/// One floor: `figure` is a path into a class entry of the table JSON ("grasp_success.proposed",
/// "svm_accuracy"); `object` restricts it to one object (empty: every object).
struct Gate {
  std::string spec;  ///< as the user wrote it ("grasp=0.9", "cup:jaccard=0.8")
  std::string object;
  std::string figure;
  double floor = 0.0;
};

/// Parses `--fail-under`'s value: comma-separated `[OBJECT:]NAME=FLOOR`. NAME is a figure of the
/// table's class entries, dotted ("grasp_success.oracle", "paper_pipeline.segmentation_accuracy"),
/// or a short name: grasp, oracle, jaccard, pose, strict_pose (the proposed column's) and
/// accuracy (classification_accuracy). Throws InputError naming `flag` for a malformed entry.
std::vector<Gate> ParseGates(const std::string& text, const std::string& flag);

/// Refuses, before any trial runs, a gate whose figure the table of `config` (its "methods" and
/// "objects") will not hold, or whose object is not one of the bench's. InputError names `flag`
/// and the figures that exist.
void ValidateGates(const std::vector<Gate>& gates, const nlohmann::json& config,
                   const std::string& flag);

/// A gate applied to one object's class entry.
struct GateVerdict {
  const Gate* gate = nullptr;
  std::string object;
  double value = 0.0;
  int samples = 0;
  bool passed = false;
  std::string
      message;  ///< one line: "cup grasp_success.proposed 0.867 is under 0.900 (30 samples)"
};

/// Applies every gate to every class of `table` (the bench JSON) it concerns.
std::vector<GateVerdict> ApplyGates(const std::vector<Gate>& gates, const nlohmann::json& table);

/// The verdicts as JUnit XML: one testsuite, one testcase per object and gate (classname
/// "meshgrasp.bench.OBJECT", name "FIGURE >= FLOOR"), a <failure> with the message where it failed.
std::string JunitXml(const std::vector<GateVerdict>& verdicts, const std::string& suite_name);

}  // namespace meshgrasp::tools
