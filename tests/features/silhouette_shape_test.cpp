#include "clothsense/features/silhouette_shape.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

// A shirt-like outline (body, two sleeves) hanging from its top, scaled by `s` and placed at `at`.
cv::Mat shirt_mask(cv::Size size, cv::Point at, double s) {
  const std::vector<cv::Point2d> unit = {{0, 0},     {40, 10},   {90, 60}, {75, 80},  {40, 50}, {40, 160},
                                         {-40, 160}, {-40, 50},  {-75, 80}, {-90, 60}, {-40, 10}};
  std::vector<cv::Point> poly;
  for (const auto& p : unit) poly.emplace_back(at.x + static_cast<int>(std::lround(s * p.x)), at.y + static_cast<int>(std::lround(s * p.y)));
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return m;
}

// Two legs: a pants-like outline of the same height.
cv::Mat pants_mask(cv::Size size, cv::Point at, double s) {
  const std::vector<cv::Point2d> unit = {{-40, 0}, {40, 0}, {45, 160}, {10, 160}, {0, 40}, {-10, 160}, {-45, 160}};
  std::vector<cv::Point> poly;
  for (const auto& p : unit) poly.emplace_back(at.x + static_cast<int>(std::lround(s * p.x)), at.y + static_cast<int>(std::lround(s * p.y)));
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return m;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

TEST(SilhouetteShape, TranslationLeavesTheDescriptorUnchanged) {
  const cv::Size size(640, 480);
  const auto a = silhouette_shape_descriptor(shirt_mask(size, {200, 50}, 1.5));
  const auto b = silhouette_shape_descriptor(shirt_mask(size, {437, 171}, 1.5));
  ASSERT_EQ(a.size(), static_cast<std::size_t>(SilhouetteShapeOptions{}.size()));
  // The crop to the bounding box is the same image: the same bits in, the same values out.
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_DOUBLE_EQ(a[i], b[i]) << "value " << i;
}

TEST(SilhouetteShape, ScaleChangesLittleAndShapesSeparate) {
  const cv::Size size(640, 480);
  const auto shirt = silhouette_shape_descriptor(shirt_mask(size, {320, 20}, 2.5));
  const auto shirt_small = silhouette_shape_descriptor(shirt_mask(size, {300, 100}, 1.0));
  const auto pants = silhouette_shape_descriptor(pants_mask(size, {320, 20}, 2.5));
  const double same = distance(shirt, shirt_small), other = distance(shirt, pants);
  EXPECT_GT(other, 4.0 * same) << "shirt vs scaled shirt " << same << ", shirt vs pants " << other;
}

TEST(SilhouetteShape, RectangleGivesItsProportions) {
  // A w × h rectangle: every row is w wide, every column h tall, extent and solidity 1, aspect w / h.
  cv::Mat m = cv::Mat::zeros(300, 300, CV_8UC1);
  const int w = 60, h = 180;
  m(cv::Rect(100, 40, w, h)).setTo(255);
  const SilhouetteShapeOptions o;
  const auto d = silhouette_shape_descriptor(m, o);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(o.size()));
  constexpr double kTol = 1e-12;  // exact pixel counts
  std::size_t k = static_cast<std::size_t>(o.hog_size());
  for (int b = 0; b < o.profile_bins; ++b) EXPECT_NEAR(d[k++], static_cast<double>(w) / h, kTol) << "row band " << b;
  for (int b = 0; b < o.column_bins; ++b) EXPECT_NEAR(d[k++], 1.0, kTol) << "column band " << b;
  EXPECT_NEAR(d[k++], static_cast<double>(w) / h, kTol);  // aspect
  EXPECT_NEAR(d[k++], 1.0, kTol);                          // extent
  EXPECT_NEAR(d[k++], 1.0, 0.02);                          // solidity: the hull of pixel centres is 1 px smaller
  double hog = 0;
  for (int i = 0; i < o.hog_size(); ++i) hog += d[static_cast<std::size_t>(i)] * d[static_cast<std::size_t>(i)];
  EXPECT_NEAR(hog, 1.0, 1e-9);  // the HOG block is L2-normalised
}

TEST(SilhouetteShape, EmptySilhouetteAndBadInput) {
  EXPECT_TRUE(silhouette_shape_descriptor(cv::Mat::zeros(40, 40, CV_8UC1)).empty());
  EXPECT_THROW(silhouette_shape_descriptor(cv::Mat()), Error);
  EXPECT_THROW(silhouette_shape_descriptor(cv::Mat::zeros(40, 40, CV_32FC1)), Error);
  SilhouetteShapeOptions o;
  o.cell_px = 7;  // does not divide 32 × 64
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(silhouette_shape_descriptor(cv::Mat::zeros(40, 40, CV_8UC1), o), Error);
}

}  // namespace
}  // namespace clothsense::features
