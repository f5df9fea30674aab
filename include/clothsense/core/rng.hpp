#pragma once
/// \file rng.hpp
/// Seeded random numbers that give the same sequence on every machine and standard library.
///
/// std::uniform_*_distribution and std::normal_distribution are implementation-defined, so the
/// same seed could give different bytes with another compiler; Rng draws its own distributions from
/// the (fully specified) std::mt19937_64 engine.

#include <cstdint>
#include <random>
#include <vector>

namespace clothsense::core {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform 64-bit integer.
  std::uint64_t next_u64() { return engine_(); }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive). Requires lo <= hi.
  int uniform_int(int lo, int hi);
  /// Normal with the given mean and standard deviation (Box-Muller, cached second value).
  double normal(double mean = 0.0, double stddev = 1.0);
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }
  /// A new independent generator derived from this one (for per-item seeds).
  Rng split() { return Rng(next_u64() ^ 0x9E3779B97F4A7C15ULL); }

  /// Fisher-Yates shuffle.
  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) {
      std::size_t j = static_cast<std::size_t>(uniform_int(0, static_cast<int>(i - 1)));
      std::swap(v[i - 1], v[j]);
    }
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Mixes a base seed with an item index into a new seed (SplitMix64), so item i of a dataset has
/// the same seed however many items are generated and in whatever order.
std::uint64_t derive_seed(std::uint64_t base_seed, std::uint64_t index);

}  // namespace clothsense::core
