#include "clothsense/core/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace clothsense::core {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs |= x != c.normal();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, EngineMatchesTheStandardsCheckValue) {
  // mt19937_64 is fully specified by the standard: its 10000th output for the default seed is
  // 9981545732273789042; our uniform() takes the top 53 bits.
  std::mt19937_64 ref(5489u);
  ref.discard(9999);
  EXPECT_EQ(ref(), 9981545732273789042ULL);
  Rng r(5489u);
  for (int i = 0; i < 9999; ++i) r.next_u64();
  EXPECT_EQ(r.next_u64(), 9981545732273789042ULL);
}

TEST(Rng, Seed7NormalMomentsWithin3Sigma) {
  Rng r(7);
  constexpr int kN = 200000;
  double s = 0, s2 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = r.normal(2.0, 3.0);
    s += x;
    s2 += x * x;
  }
  const double mean = s / kN, var = s2 / kN - mean * mean;
  EXPECT_NEAR(mean, 2.0, 3 * 3.0 / std::sqrt(kN));
  EXPECT_NEAR(std::sqrt(var), 3.0, 0.02);  // sd of the sd estimate ≈ 3/sqrt(2N) = 0.005
}

TEST(Rng, Seed9UniformIntCoversRangeInclusive) {
  Rng r(9);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 5000; ++i) {
    const int v = r.uniform_int(-2, 2);
    ASSERT_GE(v, -2);
    ASSERT_LE(v, 2);
    ++counts[v + 2];
  }
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);  // 1000 ± ~5 sigma
}

TEST(NoiseRng, SameSeedSameSequence) {
  NoiseRng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs |= x != c.normal();
  }
  EXPECT_TRUE(differs);
}

// The batch draw is the sequence of single draws: 2e5 normals in blocks of every length 0 .. 63 pass through the
// slow path (wedges and tail, ~1 % of draws) thousands of times, and the state afterwards is the same.
TEST(NoiseRng, Seed11NormalsInBlocksEqualSingleDrawsOver2e5Draws) {
  NoiseRng single(11), batch(11);
  std::vector<double> block(64);
  int slow = 0;
  for (std::size_t drawn = 0, len = 0; drawn < 200000; drawn += len, len = (len + 1) % 64) {
    batch.normals(block.data(), len);
    for (std::size_t i = 0; i < len; ++i) {
      const double x = single.normal();
      ASSERT_EQ(x, block[i]) << "draw " << drawn + i;
      slow += std::abs(x) > 2.0;  // beyond the innermost layers' edges: some came from the slow path
    }
  }
  EXPECT_GT(slow, 1000);
  EXPECT_EQ(single.next_u64(), batch.next_u64());
}

TEST(NoiseRng, Seed5UniformMomentsOver1e6Draws) {
  NoiseRng r(5);
  constexpr int kN = 1000000;
  double s = 0, s2 = 0, lo = 1, hi = 0;
  for (int i = 0; i < kN; ++i) {
    const double u = r.uniform();
    s += u;
    s2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  const double mean = s / kN, var = s2 / kN - mean * mean;
  EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / kN));
  EXPECT_NEAR(var, 1.0 / 12, 1e-3);  // sd of the variance estimate ≈ 0.3e-4
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
}

// The ziggurat against the normal distribution it claims to draw: moments over 1e6 draws, and the
// probability mass beyond ±1, ±2, ±3, beyond the ziggurat's tail start R = 3.654 and beyond 4,
// each against P(|Z| > a) = erfc(a / √2) within 4 binomial standard deviations.
TEST(NoiseRng, Seed7ZigguratMatchesTheNormalDistributionOver1e6Draws) {
  NoiseRng r(7);
  constexpr int kN = 1000000;
  const double cuts[] = {0.5, 1.0, 2.0, 3.0, 3.6541528853610088, 4.0};
  int beyond[6] = {0, 0, 0, 0, 0, 0};
  int positive = 0;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = r.normal(2.0, 3.0);
    const double z = (x - 2.0) / 3.0;
    s += x;
    s2 += (x - 2.0) * (x - 2.0);
    s4 += z * z * z * z;
    positive += z > 0;
    for (int k = 0; k < 6; ++k) beyond[k] += std::abs(z) > cuts[k];
  }
  EXPECT_NEAR(s / kN, 2.0, 4 * 3.0 / std::sqrt(kN));
  EXPECT_NEAR(std::sqrt(s2 / kN), 3.0, 4 * 3.0 / std::sqrt(2.0 * kN));
  EXPECT_NEAR(s4 / kN, 3.0, 4 * std::sqrt(96.0 / kN));  // E z⁴ = 3, Var z⁴ = 105 - 9 = 96
  EXPECT_NEAR(positive, kN / 2, 4 * std::sqrt(kN / 4.0));
  for (int k = 0; k < 6; ++k) {
    const double p = std::erfc(cuts[k] / std::sqrt(2.0));
    EXPECT_NEAR(beyond[k], p * kN, 4 * std::sqrt(kN * p * (1 - p)) + 1) << "beyond " << cuts[k];
  }
}

TEST(NoiseRng, Seed3TailDrawsReachBeyondR) {
  // The tail sampler must produce values beyond R = 3.654 on both sides (~2.6e-4 of all draws).
  NoiseRng r(3);
  double lo = 0, hi = 0;
  for (int i = 0; i < 200000; ++i) {
    const double z = r.normal();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  EXPECT_GT(hi, 3.66);
  EXPECT_LT(lo, -3.66);
}

TEST(Rng, DeriveSeedIsStableAndSpreads) {
  EXPECT_EQ(derive_seed(1, 0), derive_seed(1, 0));
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
}

}  // namespace
}  // namespace clothsense::core
