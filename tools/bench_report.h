#pragma once
// The bench's records and its table. A trial becomes one JSON line (JSONL) carrying everything
// needed to understand it; the table (the paper's Table 1 with grasp success, pose success and
// stage timings) is always aggregated from those lines, so `bench` and `merge` of its shards
// give the same table by construction.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "grasp/grasp_trial.h"
#include "perception/model/object_library.h"

namespace meshgrasp::tools {

/// One trial as a JSONL record. `config` is the bench configuration (without the shard), copied
/// into every line so that merge can check that shards belong together; its "methods"
/// (TrialMethodKeys) say which pipelines' grasps the record holds. `index` is the trial's number
/// within its object (0..N-1).
nlohmann::json TrialJson(const grasp::TrialResult& trial, int index, const nlohmann::json& config);

/// The keys of the methods a trial scores (TrialOptions::methods, MethodKey), for the bench's
/// configuration: its "methods", which the table's columns follow.
nlohmann::json TrialMethodKeys(const std::vector<RegistrationMethod>& methods);

/// Reads JSONL files of trials (from `bench --jsonl`). Throws InputError naming the file and line
/// for a line that is not a trial record, and for records of different configurations.
std::vector<nlohmann::json> ReadTrialLines(const std::vector<std::string>& paths);

/// A trial record's (object, index): which trial of the bench it is.
using TrialKey = std::pair<std::string, int>;
TrialKey KeyOf(const nlohmann::json& record);

/// The trials a stopped or killed `bench --jsonl PATH` finished, for resuming it: every complete
/// line of PATH, each a trial record of `config`, no (object, index) twice (InputError naming the
/// line otherwise). A last line the kill cut short (no newline, or not JSON) is dropped and cut
/// from the file, so that appending goes on after the last whole record.
std::vector<nlohmann::json> ReadFinishedTrials(const std::string& path,
                                               const nlohmann::json& config);

struct BenchTable {
  nlohmann::json config;
  nlohmann::json json;  ///< the bench JSON contract: config, classes, timing_ms, trials_per_second
  std::string text;     ///< the printed table
};

/// Aggregates trial records (any order; duplicates refused) into the table. Classes appear in
/// the library's order; objects with no trials are left out.
BenchTable AggregateTrials(std::vector<nlohmann::json> trials, const ObjectLibrary& library,
                           const nlohmann::json& config);

/// The pipelines that grasp in a bench of `methods` (its configuration's "methods"): proposed and
/// paper where they ran, then the oracle; the grasp_success block's keys, in the table's order.
std::vector<std::string> GraspKeys(const std::vector<std::string>& methods);

/// Failure counts as the printed table shows them: "reason count, ..." in the reasons' order,
/// or "none".
std::string FailureList(const std::map<std::string, int>& counts);

/// A trial's profile stages in the order a trial runs them (TrialTiming): the keys of a record's
/// timing_ms beyond the six stages, and of the table's timing_ms.breakdown.
const std::vector<std::string>& BreakdownStages();

/// The numeric figures of a class entry of the table for a bench of `config` (its "methods"),
/// as dotted paths ("jaccard.proposed", "grasp_success.oracle", "svm_accuracy").
std::vector<std::string> ClassFigures(const nlohmann::json& config);

}  // namespace meshgrasp::tools
