// Bench trial records on any bytes: `merge`'s reader and table (ReadTrialLines, AggregateTrials)
// and a resumed bench's reader (ReadFinishedTrials). Seeds: a JSONL `meshgrasp bench` wrote
// (tests/fuzz/run_fuzzers.sh runs a small one).
#include <cstdint>
#include <nlohmann/json.hpp>

#include "perception/core/error.h"
#include "perception/model/object_library.h"
#include "tests/fuzz/fuzz_support.h"
#include "tools/bench_report.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const meshgrasp::ObjectLibrary library = meshgrasp::LoadDefaultObjectLibrary();
  const std::string path = meshgrasp::fuzz::WriteInput("trials.jsonl", data, size);
  try {
    std::vector<nlohmann::json> trials = meshgrasp::tools::ReadTrialLines({path});
    const nlohmann::json config = trials.front()["config"];
    meshgrasp::tools::AggregateTrials(std::move(trials), library, config);
  } catch (const meshgrasp::InputError&) {
  }
  try {
    meshgrasp::tools::ReadFinishedTrials(path, nlohmann::json::object());
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
