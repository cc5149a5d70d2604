#pragma once
// std::mt19937's output sequence is fixed by the standard, but the std:: distributions are not, so clips
// and traces would differ between standard libraries. These draws use only the raw engine output.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace workzone::synth {

class Random {
 public:
  explicit Random(std::uint32_t seed) : engine_(seed) {}
  /// Independent streams from one user seed (layout, noise, ...), so adding draws to one stream does not
  /// change the others.
  static Random stream(std::uint32_t seed, std::uint32_t stream_id) {
    return Random(seed * 0x9E3779B1U ^ (stream_id * 0x85EBCA77U + 0x165667B1U));
  }

  /// Uniform in [0, 1) with 53 bits.
  double uniform() {
    const std::uint64_t hi = engine_() >> 5;  // 27 bits
    const std::uint64_t lo = engine_() >> 6;  // 26 bits
    return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Integer in [lo, hi].
  int integer(int lo, int hi) {
    return lo + static_cast<int>(std::floor(uniform() * static_cast<double>(hi - lo + 1)));
  }
  bool bernoulli(double p) { return uniform() < p; }
  /// Box-Muller; one value per call keeps the stream position independent of caching.
  double normal(double mean, double stddev) {
    const double u1 = 1.0 - uniform();  // (0, 1], log is finite
    const double u2 = uniform();
    return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// Knuth's method; fine for the small means used here (false positives per frame).
  int poisson(double mean) {
    if (mean <= 0.0) return 0;
    const double limit = std::exp(-mean);
    int k = 0;
    double p = uniform();
    while (p > limit) {
      ++k;
      p *= uniform();
    }
    return k;
  }
  std::uint32_t bits() { return static_cast<std::uint32_t>(engine_()); }

 private:
  std::mt19937 engine_;
};

}  // namespace workzone::synth
