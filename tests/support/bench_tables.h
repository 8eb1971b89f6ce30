#pragma once
// The bench table's classes as runs of the same trials must agree on them: without the figures
// that are wall times (the re-view's extra milliseconds), which differ from run to run.
#include <nlohmann/json.hpp>

namespace meshgrasp::testing {

inline nlohmann::json ClassesWithoutTimings(nlohmann::json classes) {
  for (nlohmann::json& c : classes) {
    if (!c.contains("re_view")) continue;
    c["re_view"].erase("extra_ms");
    c["re_view"].erase("extra_ms_re_viewed");
  }
  return classes;
}

}  // namespace meshgrasp::testing
