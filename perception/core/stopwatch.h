#pragma once
// Wall-clock milliseconds for the stage timings that results report.

#include <chrono>

namespace meshgrasp {

/// Milliseconds elapsed since `start` (steady clock).
inline double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace meshgrasp
