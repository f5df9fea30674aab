#include "clothsense/core/rng.hpp"

#include <gtest/gtest.h>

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

TEST(Rng, DeriveSeedIsStableAndSpreads) {
  EXPECT_EQ(derive_seed(1, 0), derive_seed(1, 0));
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
}

}  // namespace
}  // namespace clothsense::core
