#include "clothsense/core/rng.hpp"

#include <cassert>
#include <cmath>

namespace clothsense::core {

int Rng::uniform_int(int lo, int hi) {
  assert(lo <= hi);
  const std::uint64_t range = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  // Rejection sampling: unbiased and fully specified.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
  std::uint64_t r;
  do {
    r = engine_();
  } while (r >= limit);
  return static_cast<int>(lo + static_cast<std::int64_t>(r % range));
}

double Rng::normal(double mean, double stddev) {
  if (has_spare_) {
    has_spare_ = false;
    return mean + stddev * spare_;
  }
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * M_PI * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return mean + stddev * r * std::cos(a);
}

namespace {

// The 256-layer ziggurat of exp(-x²/2) [Marsaglia00]: every layer (the base strip with the tail
// beyond R included) has area V. x_1 = R, f(x_{i+1}) = f(x_i) + V / x_i, x_0 = V / f(R), x_256 = 0.
constexpr int kZigLayers = 256;
constexpr double kZigR = 3.6541528853610088;

struct Ziggurat {
  double x[kZigLayers + 1];
  double f[kZigLayers + 1];
  Ziggurat() {
    auto pdf = [](double v) { return std::exp(-0.5 * v * v); };
    const double V = kZigR * pdf(kZigR) + std::sqrt(M_PI / 2) * std::erfc(kZigR / std::sqrt(2.0));
    x[0] = V / pdf(kZigR);
    x[1] = kZigR;
    for (int i = 1; i < kZigLayers - 1; ++i) x[i + 1] = std::sqrt(-2.0 * std::log(V / x[i] + pdf(x[i])));
    x[kZigLayers] = 0.0;
    for (int i = 0; i <= kZigLayers; ++i) f[i] = pdf(x[i]);
  }
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

NoiseRng::NoiseRng(std::uint64_t seed) : zig_x_(ziggurat().x), zig_f_(ziggurat().f) {
  std::uint64_t state = seed;
  for (auto& w : s_) w = splitmix64(state);
}

void NoiseRng::normals(double* out, std::size_t n) {
  std::uint64_t s[4] = {s_[0], s_[1], s_[2], s_[3]};
  auto store = [&](std::uint64_t* to, const std::uint64_t* from) {  // element by element: s stays in registers
    for (int k = 0; k < 4; ++k) to[k] = from[k];
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t bits = step(s);
    double x;
    if (!core_draw(bits, x)) {
      store(s_, s);  // the slow path draws from *this
      x = normal_slow(static_cast<int>(bits & 0xff), x);
      store(s, s_);
    }
    out[i] = x;
  }
  store(s_, s);
}

double NoiseRng::normal_slow(int layer, double x) {
  for (;;) {
    if (layer == 0) {
      // The tail |x| > R [Marsaglia64]: x = -ln(u1) / R, y = -ln(u2), accept when 2y > x²; u in (0, 1].
      double t, y;
      do {
        t = -std::log(static_cast<double>((next_u64() >> 11) + 1) * 0x1.0p-53) / kZigR;
        y = -std::log(static_cast<double>((next_u64() >> 11) + 1) * 0x1.0p-53);
      } while (y + y < t * t);
      return x < 0 ? -(kZigR + t) : kZigR + t;
    }
    // The wedge between the core rectangle and the curve: y uniform in [f(x_i), f(x_{i+1})].
    const double y = zig_f_[layer] + (zig_f_[layer + 1] - zig_f_[layer]) * uniform();
    if (y < std::exp(-0.5 * x * x)) return x;
    const std::uint64_t bits = next_u64();
    layer = static_cast<int>(bits & 0xff);
    x = (static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0) * zig_x_[layer];
    if (std::abs(x) < zig_x_[layer + 1]) return x;
  }
}

std::uint64_t derive_seed(std::uint64_t base_seed, std::uint64_t index) {
  std::uint64_t z = base_seed + 0x9E3779B97F4A7C15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace clothsense::core
