#include "clothsense/unfolding/discontinuity.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/unfolding/peak_ridge.hpp"

namespace clothsense::test {
namespace {

constexpr double kTh = 0.005;  // [Diss]'s th = 5, in metres

cv::Mat full_mask(int w, int h) { return cv::Mat(h, w, CV_8U, cv::Scalar(255)); }

TEST(Discontinuity, StepImageGivesDcAlongTheStepOnly) {
  // Cloth over the whole image; height 6 mm left of x = 50, 12 mm from it on (a 6 mm step > th).
  cv::Mat E(60, 100, CV_32F, cv::Scalar(0.006f));
  E.colRange(50, 100).setTo(0.012f);
  const auto d = unfolding::find_discontinuities(E, full_mask(100, 60), kTh);
  for (int y = 0; y < E.rows; ++y)
    for (int x = 0; x < E.cols; ++x) {
      const bool on_step = x == 49 || x == 50;  // the two pixels whose central difference spans the step
      EXPECT_EQ(d.dc.at<std::uint8_t>(y, x) != 0, on_step) << x << "," << y;
      EXPECT_EQ(d.b3.at<std::uint8_t>(y, x) != 0, on_step) << x << "," << y;
    }
  // The same step along y.
  const cv::Mat Et = E.t();
  const auto dt = unfolding::find_discontinuities(Et, full_mask(60, 100), kTh);
  EXPECT_EQ(cv::countNonZero(dt.dc), 2 * 60);
  EXPECT_EQ(cv::countNonZero(dt.dc.rowRange(49, 51)), 2 * 60);
}

TEST(Discontinuity, StepBelowThresholdIsNoDiscontinuity) {
  cv::Mat E(40, 40, CV_32F, cv::Scalar(0.006f));
  E.colRange(20, 40).setTo(0.006f + 0.004f);  // 4 mm < th
  const auto d = unfolding::find_discontinuities(E, full_mask(40, 40), kTh);
  EXPECT_EQ(cv::countNonZero(d.dc), 0);
  EXPECT_EQ(cv::countNonZero(d.b3), 0);
}

TEST(Discontinuity, SteepConstantSlopeIsInB3ButNotInDc) {
  // [Diss Fig. 4.4] "before and after removing steep slopes": a ramp rising 4 mm per pixel has
  // central differences of 8 mm > th (B_3x3 everywhere) but the same slope on both sides (no B_5x5).
  cv::Mat E(40, 60, CV_32F);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x) E.at<float>(y, x) = 0.01f + 0.004f * x;
  const auto d = unfolding::find_discontinuities(E, full_mask(60, 40), kTh);
  // Inside (2 px from the image border, where the edge is repeated and the slope breaks).
  const cv::Rect inner(2, 2, 56, 36);
  EXPECT_EQ(cv::countNonZero(d.b3(inner)), inner.area());
  EXPECT_EQ(cv::countNonZero(d.dc(inner)), 0);
}

TEST(Discontinuity, RaisedOutlineIsADiscontinuityAndContinuityStopsAtSteps) {
  // Two plateaus on a table: a 12 mm block beside a 6 mm block, separated by a step.
  cv::Mat E = cv::Mat::zeros(60, 100, CV_32F);
  E(cv::Rect(10, 10, 40, 40)).setTo(0.012f);
  E(cv::Rect(50, 10, 40, 40)).setTo(0.006f);
  const cv::Mat mask = E > 0;
  const auto d = unfolding::find_discontinuities(E, mask, kTh);
  EXPECT_TRUE(d.dc.at<std::uint8_t>(30, 10));   // the high block's outline next to the table
  EXPECT_FALSE(d.dc.at<std::uint8_t>(30, 30));  // its inside
  EXPECT_TRUE(d.dc.at<std::uint8_t>(30, 50));   // the step between the blocks
  EXPECT_EQ(cv::countNonZero(d.dc & ~mask), 0); // nothing off the cloth
  const auto ridge = unfolding::find_peak_ridge(E, mask, 0.9);
  EXPECT_EQ(ridge.area_px, 40 * 40);
  const cv::Mat cp = unfolding::continuity_region(ridge.mask, d.dc, mask);
  EXPECT_EQ(cv::countNonZero(cp(cv::Rect(52, 10, 38, 40))), 0);  // the low block is not reached
  EXPECT_EQ(cv::countNonZero(cp(cv::Rect(10, 10, 40, 40))), 40 * 40);
  // Without the step (the low block raised to 12 mm too) the flood reaches everything not on D_C.
  E(cv::Rect(50, 10, 40, 40)).setTo(0.012f);
  const auto d2 = unfolding::find_discontinuities(E, mask, kTh);
  const cv::Mat cp2 = unfolding::continuity_region(ridge.mask, d2.dc, mask);
  EXPECT_EQ(cv::countNonZero(cp2(cv::Rect(52, 12, 36, 36))), 36 * 36);
}

TEST(PeakRidge, IsTheComponentHoldingTheMaximum) {
  // Two bumps: 20 mm and 19 mm (both >= 0.9 · 20); only the one holding the maximum is the ridge.
  cv::Mat E = cv::Mat::zeros(50, 100, CV_32F);
  E(cv::Rect(10, 10, 20, 10)).setTo(0.020f);
  E(cv::Rect(60, 10, 20, 20)).setTo(0.019f);
  E(cv::Rect(0, 40, 100, 10)).setTo(0.003f);
  const auto r = unfolding::find_peak_ridge(E, E > 0, 0.9);
  EXPECT_EQ(r.peak_px, cv::Point(10, 10));
  EXPECT_EQ(r.area_px, 200);
  EXPECT_NEAR(r.centroid_px.x(), 19.5, 1e-9);
  EXPECT_NEAR(r.centroid_px.y(), 14.5, 1e-9);
  EXPECT_NEAR(std::abs(r.major_axis.x()), 1.0, 1e-9);  // 20 wide, 10 tall: major axis along x
  EXPECT_NEAR(r.threshold_m, 0.018, 1e-7);
  EXPECT_FALSE(unfolding::find_peak_ridge(cv::Mat::zeros(5, 5, CV_32F), cv::Mat::zeros(5, 5, CV_8U)).found());
  EXPECT_THROW(unfolding::find_peak_ridge(E, cv::Mat::zeros(5, 5, CV_8U)), Error);
}

}  // namespace
}  // namespace clothsense::test
