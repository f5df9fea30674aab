#pragma once
/// \file rng.hpp
/// Seeded random numbers that give the same sequence on every machine and standard library.
///
/// std::uniform_*_distribution and std::normal_distribution are implementation-defined, so the
/// same seed could give different bytes with another compiler; Rng draws its own distributions from
/// the (fully specified) std::mt19937_64 engine.

#include <cmath>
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

/// A fast generator for bulk noise (a sensor image draws about a million normals per frame), seeded
/// once per image row or frame from an Rng. Same seed, same sequence on every machine.
///
/// Engine: xoshiro256++ [Blackman18], state filled by SplitMix64 from the seed. Normals: the
/// 256-layer ziggurat [Marsaglia00] (one 64-bit draw for 99 % of variates, the tail beyond
/// R = 3.654 by Marsaglia's exponential rejection), so no log/sin/cos on the common path.
class NoiseRng {
 public:
  explicit NoiseRng(std::uint64_t seed);

  /// Uniform 64-bit integer (xoshiro256++).
  std::uint64_t next_u64() { return step(s_); }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Standard normal N(0, 1) (ziggurat).
  double normal() {
    const std::uint64_t bits = next_u64();
    double x;
    if (core_draw(bits, x)) return x;
    return normal_slow(static_cast<int>(bits & 0xff), x);
  }
  /// n standard normals into out[0 .. n): the values of n calls of normal(), leaving the same state, with the
  /// generator's state held in registers between the rare draws that leave the layers' core rectangles.
  void normals(double* out, std::size_t n);
  /// Normal with the given mean and standard deviation.
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  /// One xoshiro256++ step of the state s[0 .. 4); returns the output.
  static std::uint64_t step(std::uint64_t* s) {
    const std::uint64_t result = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
  /// The ziggurat's common case from one draw: x = u · x_layer, u uniform in [-1, 1) from the top 53 bits
  /// (independent of the layer's low 8 bits); true when x lies inside the layer's core rectangle (|x| < x_layer+1).
  bool core_draw(std::uint64_t bits, double& x) const {
    const int layer = static_cast<int>(bits & 0xff);
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;
    const double v = u * zig_x_[layer];
    x = v;
    return std::fabs(v) < zig_x_[layer + 1];  // fabs, not a branch on the sign (half the draws would mispredict)
  }
  double normal_slow(int layer, double x);
  std::uint64_t s_[4];
  const double* zig_x_;  ///< 257 layer edges x_0 > x_1 = R > ... > x_256 = 0
  const double* zig_f_;  ///< exp(-x_i² / 2)
};

/// Mixes a base seed with an item index into a new seed (SplitMix64), so item i of a dataset has
/// the same seed however many items are generated and in whatever order.
std::uint64_t derive_seed(std::uint64_t base_seed, std::uint64_t index);

}  // namespace clothsense::core
