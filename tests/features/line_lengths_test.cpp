#include "clothsense/features/line_lengths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kLengthTol = 1e-12;  // closed-form lengths

TEST(LineLengths, KimuraFormula) {
  // [Diss Eq. 3.21] L = [N_d^2 + (N_d + N_o/2)^2]^(1/2) + N_o/2
  EXPECT_NEAR(kimura_length(0, 10), 10.0, kLengthTol);
  EXPECT_NEAR(kimura_length(10, 0), 10.0 * std::sqrt(2.0), kLengthTol);
  EXPECT_NEAR(kimura_length(3, 4), std::sqrt(9.0 + 25.0) + 2.0, kLengthTol);
}

TEST(LineLengths, DiagonalRunMatchesFormula) {
  cv::Mat e = cv::Mat::zeros(100, 100, CV_8U);
  for (int i = 0; i < 41; ++i) e.at<std::uint8_t>(10 + i, 20 + i) = 255;  // 41 pixels, 40 diagonal moves
  const auto edges = edge_lengths(e);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].pixels, 41);
  EXPECT_EQ(edges[0].n_diagonal, 40);
  EXPECT_EQ(edges[0].n_isothetic, 0);
  EXPECT_NEAR(edges[0].length_px, kimura_length(40, 0), kLengthTol);
  EXPECT_NEAR(edges[0].length_px, 40.0 * std::sqrt(2.0), kLengthTol);
}

TEST(LineLengths, MixedRunCountsBothMoves) {
  // Slope 1/2 as a chain: right, diagonal-down-right, repeated 15 times (31 pixels).
  cv::Mat e = cv::Mat::zeros(60, 80, CV_8U);
  int x = 5, y = 5;
  e.at<std::uint8_t>(y, x) = 255;
  for (int i = 0; i < 15; ++i) {
    e.at<std::uint8_t>(y, ++x) = 255;
    e.at<std::uint8_t>(++y, ++x) = 255;
  }
  const auto edges = edge_lengths(e);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].n_isothetic, 15);
  EXPECT_EQ(edges[0].n_diagonal, 15);
  EXPECT_NEAR(edges[0].length_px, kimura_length(15, 15), kLengthTol);
  // The true length of a slope-1/2 segment over dx = 30 is 30 * sqrt(1.25) = 33.54 px; the
  // estimate of Eq. 3.21, sqrt(15^2 + 22.5^2) + 7.5 = 34.54 px, is within 3.5% of it.
  EXPECT_NEAR(edges[0].length_px, 30.0 * std::sqrt(1.25), 0.035 * 30.0 * std::sqrt(1.25));
}

TEST(LineLengths, StraightHundredPixelLineFallsInBin2) {
  // 101 pixels in a row: N_o = 100 moves, L = 100 px, bin floor(100 / 50) = 2 ([100, 150) px).
  cv::Mat e = cv::Mat::zeros(50, 200, CV_8U);
  cv::line(e, {20, 25}, {120, 25}, cv::Scalar(255));
  const auto edges = edge_lengths(e);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_NEAR(edges[0].length_px, 100.0, kLengthTol);
  const auto h = line_length_histogram(edges);
  ASSERT_EQ(h.size(), static_cast<std::size_t>(kLineLengthBins));
  EXPECT_DOUBLE_EQ(h[2], 1.0);
  EXPECT_DOUBLE_EQ(std::accumulate(h.begin(), h.end(), 0.0), 1.0);
}

TEST(LineLengths, LongEdgesGoToTheLastBin) {
  const auto h = line_length_histogram({EdgeLength{0, 0, 0, 2500.0}, EdgeLength{0, 0, 0, 999.9}});
  EXPECT_DOUBLE_EQ(h[kLineLengthBins - 1], 2.0);
}

TEST(LineLengths, UniformArticleHasNoEdgesAndAStepHasOneInBin2) {
  // A uniform ellipse on black: the boundary's Canny edges are removed by the eroded mask.
  cv::Mat img = cv::Mat::zeros(240, 320, CV_8UC3);
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8U);
  cv::ellipse(mask, {160, 120}, {120, 90}, 15, 0, 360, cv::Scalar(255), cv::FILLED);
  img.setTo(cv::Scalar(90, 150, 210), mask);
  auto h = histogram_of_line_lengths(img, mask);
  EXPECT_DOUBLE_EQ(std::accumulate(h.begin(), h.end(), 0.0), 0.0);
  // A vertical step in brightness across a rectangle, 120 px tall: one interior edge of about
  // 120 - 2 px (the eroded mask trims its ends), in bin 2 = [100, 150) px.
  img = cv::Mat::zeros(240, 320, CV_8UC3);
  mask = cv::Mat::zeros(img.size(), CV_8U);
  mask(cv::Rect(60, 60, 200, 120)).setTo(255);
  img(cv::Rect(60, 60, 100, 120)).setTo(cv::Scalar(60, 60, 60));
  img(cv::Rect(160, 60, 100, 120)).setTo(cv::Scalar(200, 200, 200));
  const auto edges = edge_lengths(article_edges(img, mask));
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_GE(edges[0].length_px, 110.0);
  EXPECT_LE(edges[0].length_px, 120.0);
  h = histogram_of_line_lengths(img, mask);
  EXPECT_DOUBLE_EQ(h[2], 1.0);
}

TEST(LineLengths, BadInputThrows) {
  LineLengthOptions o;
  o.bins = 0;
  EXPECT_THROW(line_length_histogram({}, o), Error);
  EXPECT_THROW(edge_lengths(cv::Mat::zeros(3, 3, CV_32F)), Error);
  EXPECT_THROW(histogram_of_line_lengths(cv::Mat::zeros(3, 3, CV_8UC3), cv::Mat::zeros(4, 3, CV_8U)), Error);
}

}  // namespace
}  // namespace clothsense::features
