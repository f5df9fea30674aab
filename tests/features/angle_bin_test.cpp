#include "clothsense/features/angle_bin.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/rng.hpp"

namespace clothsense::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Directions every 2 pi / 2^20 rad (and off the grid by a seeded jitter), at lengths from 1e-20 to 1e20.
TEST(Atan2Approx, StaysWithinItsBoundOfTheLibrarysAtan2Seed3) {
  core::Rng rng(3);
  double worst = 0.0;
  constexpr int kSteps = 1 << 20;
  for (int k = 0; k < kSteps; ++k) {
    const double angle = -kPi + 2.0 * kPi * (k + rng.uniform(0.0, 1.0)) / kSteps;
    const double length = std::pow(10.0, rng.uniform(-20.0, 20.0));
    const float y = static_cast<float>(length * std::sin(angle)), x = static_cast<float>(length * std::cos(angle));
    worst = std::max(worst, std::fabs(static_cast<double>(atan2_approx(y, x)) - std::atan2(y, x)));
  }
  EXPECT_LE(worst, kAtan2ApproxBoundRad);
  EXPECT_LE(worst, 1.25e-5);  // the polynomial's 1.15e-5 (at t = 0.396) and float rounding under 1e-6
  EXPECT_GT(worst, 1.0e-5);   // the grid reaches the polynomial's worst t
}

TEST(Atan2Approx, AxesDiagonalsAndZerosAreTheLibrarysValues) {
  for (float y : {0.0f, -0.0f, 1.0f, -1.0f, 3.5f}) {
    for (float x : {0.0f, -0.0f, 1.0f, -1.0f, 3.5f}) {
      const float a = atan2_approx(y, x), e = std::atan2(y, x);
      EXPECT_NEAR(a, e, kAtan2ApproxBoundRad) << y << " " << x;
      EXPECT_EQ(std::signbit(a), std::signbit(e)) << y << " " << x;  // -pi and -0 keep their sign
    }
  }
  EXPECT_EQ(atan2_approx(0.0f, -1.0f), std::atan2(0.0f, -1.0f));  // pi, not -pi
}

TEST(AngleBin, EdgesAndEnds) {
  EXPECT_EQ(angle_bin(static_cast<float>(-kPi), 11), 0);
  EXPECT_EQ(angle_bin(static_cast<float>(kPi), 11), 10);  // pi into the last bin
  EXPECT_EQ(angle_bin(0.0f, 11), 5);
  EXPECT_EQ(angle_bin(static_cast<float>(-kPi + 2 * kPi / 11 + 1e-4), 11), 1);
  EXPECT_EQ(angle_bin(static_cast<float>(-kPi + 2 * kPi / 11 - 1e-4), 11), 0);
  EXPECT_EQ(angle_bin(-4.0f, 11), 0);
}

// The bin from the polynomial is the library's bin: random directions, and directions a few float steps either
// side of every bin edge, where the two arctangents straddle the edge.
TEST(Atan2Bin, IsTheBinOfTheLibrarysAtan2Seed4) {
  core::Rng rng(4);
  for (int k = 0; k < 200000; ++k) {
    const float y = static_cast<float>(rng.normal()), x = static_cast<float>(rng.normal());
    ASSERT_EQ(atan2_bin(y, x, 11), angle_bin(std::atan2(y, x), 11)) << y << " " << x;
  }
  int near_edge = 0;
  for (int edge = 0; edge <= 11; ++edge) {
    const double a = -kPi + 2.0 * kPi * edge / 11;
    for (int step = -2000; step <= 2000; ++step) {
      const double angle = a + step * 1e-8;
      const float y = static_cast<float>(std::sin(angle)), x = static_cast<float>(std::cos(angle));
      const int expect = angle_bin(std::atan2(y, x), 11);
      ASSERT_EQ(atan2_bin(y, x, 11), expect) << "edge " << edge << " step " << step;
      near_edge += angle_bin(atan2_approx(y, x), 11) != expect;  // where the polynomial alone would be wrong
    }
  }
  EXPECT_GT(near_edge, 0);  // the test reaches the cases the fallback is for
}

}  // namespace
}  // namespace clothsense::features
