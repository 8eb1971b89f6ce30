#pragma once
// The project's one random generator. std::mt19937_64's output is fixed by the standard, but the
// <random> distributions are not; draws are made by hand from the raw bits so the same seed gives
// the same numbers with any standard library, on any platform.

#include <cmath>
#include <cstdint>
#include <random>

namespace meshgrasp {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform in [low, high).
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }
  /// Uniform integer in [0, count); count > 0.
  int Index(int count) { return static_cast<int>(Uniform() * count) % count; }
  /// Standard normal (Box-Muller; the second value is kept for the next call).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return radius * std::cos(2.0 * M_PI * u2);
  }
  /// A seed for a sub-generator, so that independent streams (noise, sampling) stay independent
  /// of how many draws each makes.
  std::uint64_t Fork() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace meshgrasp
