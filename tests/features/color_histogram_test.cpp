#include "clothsense/features/color_histogram.hpp"

#include <gtest/gtest.h>

#include <numeric>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kSumTol = 1e-12;  // sums of fractions of a few thousand pixels

double sum(const std::vector<double>& h, int begin, int end) {
  return std::accumulate(h.begin() + begin, h.begin() + end, 0.0);
}

TEST(ColorHistogram, HsvOfPrimariesFollowsEquations) {
  EXPECT_DOUBLE_EQ(rgb_to_hsv(255, 0, 0).hue_deg, 0.0);
  EXPECT_DOUBLE_EQ(rgb_to_hsv(0, 255, 0).hue_deg, 120.0);
  EXPECT_DOUBLE_EQ(rgb_to_hsv(0, 0, 255).hue_deg, 240.0);
  EXPECT_DOUBLE_EQ(rgb_to_hsv(255, 0, 255).hue_deg, 300.0);  // M = R, (G - B)/C = -1 mod 6 = 5
  const Hsv h = rgb_to_hsv(200, 100, 50);  // M = R = 200, C = 150: H = 60 * 50/150 = 20 deg
  EXPECT_NEAR(h.hue_deg, 20.0, 1e-12);
  EXPECT_NEAR(h.saturation, 150.0 / 200.0, 1e-12);
  EXPECT_NEAR(h.value, 200.0 / 255.0, 1e-12);
  EXPECT_TRUE(std::isnan(rgb_to_hsv(90, 90, 90).hue_deg));  // C = 0: undefined
  EXPECT_EQ(hue_bin(std::nan("")), 0);
  EXPECT_EQ(hue_bin(359.9), kColorHueBins - 1);
  EXPECT_EQ(hue_bin(120.0), 5);  // 24 deg per bin
}

TEST(ColorHistogram, PureRedPatchHasItsMassInTheRedHueBin) {
  cv::Mat img(60, 80, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8U);
  img(cv::Rect(10, 10, 40, 30)).setTo(cv::Scalar(0, 0, 255));  // BGR red
  mask(cv::Rect(10, 10, 40, 30)).setTo(255);
  const auto h = color_histogram(img, mask);
  ASSERT_EQ(h.size(), static_cast<std::size_t>(kColorHistogramSize));
  EXPECT_DOUBLE_EQ(h[0], 1.0);                                        // hue 0 deg: bin 0
  EXPECT_DOUBLE_EQ(h[kColorHueBins + kColorSaturationBins - 1], 1.0);  // S = 1: last saturation bin
  EXPECT_DOUBLE_EQ(h[kColorHistogramSize - 1], 1.0);                   // V = 1: last value bin
  EXPECT_NEAR(sum(h, 0, kColorHistogramSize), 3.0, kSumTol);
}

TEST(ColorHistogram, GrayGoesToFirstHueBinAndHalvesAreCounted) {
  cv::Mat img(20, 20, CV_8UC3, cv::Scalar(128, 128, 128));
  img(cv::Rect(10, 0, 10, 20)).setTo(cv::Scalar(0, 255, 0));  // right half green
  const cv::Mat mask(img.size(), CV_8U, cv::Scalar(255));
  const auto h = color_histogram(img, mask);
  EXPECT_DOUBLE_EQ(h[0], 0.5);                 // undefined hue of the gray half
  EXPECT_DOUBLE_EQ(h[hue_bin(120.0)], 0.5);    // green half
  EXPECT_DOUBLE_EQ(h[kColorHueBins + 0], 0.5);  // gray: S = 0
  EXPECT_DOUBLE_EQ(h[kColorHueBins + kColorSaturationBins + 5], 0.5);  // V = 128/255 = 0.502
  for (int part : {0, 1, 2}) {
    const int b = part == 0 ? 0 : part == 1 ? kColorHueBins : kColorHueBins + kColorSaturationBins;
    const int e = part == 0 ? kColorHueBins : part == 1 ? kColorHueBins + kColorSaturationBins : kColorHistogramSize;
    EXPECT_NEAR(sum(h, b, e), 1.0, kSumTol);
  }
}

TEST(ColorHistogram, EmptyMaskIsZerosAndBadInputThrows) {
  const cv::Mat img(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  const auto h = color_histogram(img, cv::Mat::zeros(img.size(), CV_8U));
  EXPECT_DOUBLE_EQ(sum(h, 0, kColorHistogramSize), 0.0);
  EXPECT_THROW(color_histogram(img, cv::Mat::zeros(5, 5, CV_8U)), Error);
  EXPECT_THROW(color_histogram(cv::Mat::zeros(10, 10, CV_8U), cv::Mat::zeros(10, 10, CV_8U)), Error);
}

}  // namespace
}  // namespace clothsense::features
