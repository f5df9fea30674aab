#include "clothsense/features/boundary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A rasterised outline is within a pixel of the true one; the ray sampling adds 0.25 px.
constexpr double kRadiusTolPx = 1.3;

TEST(Boundary, CircleHas16EqualRadii) {
  cv::Mat mask = cv::Mat::zeros(300, 400, CV_8U);
  cv::circle(mask, {190, 160}, 80, cv::Scalar(255), cv::FILLED);
  const BoundaryResult r = boundary_radii(mask);
  ASSERT_EQ(r.radii_px.size(), static_cast<std::size_t>(kBoundaryRadii));
  EXPECT_NEAR(r.centroid_px.x, 190.0, 0.01);
  EXPECT_NEAR(r.centroid_px.y, 160.0, 0.01);
  for (double d : r.radii_px) EXPECT_NEAR(d, 80.0, kRadiusTolPx);
}

TEST(Boundary, TwoToOneEllipseStartsAtTheLongRadius) {
  for (double angle_deg : {0.0, 30.0, 115.0}) {
    cv::Mat mask = cv::Mat::zeros(400, 400, CV_8U);
    cv::ellipse(mask, {200, 200}, {120, 60}, angle_deg, 0, 360, cv::Scalar(255), cv::FILLED);
    const BoundaryResult r = boundary_radii(mask);
    // Radius 0 and 8 (180 deg) along the major axis, 4 and 12 (90, 270 deg) along the minor one.
    EXPECT_NEAR(r.radii_px[0], 120.0, kRadiusTolPx) << angle_deg;
    EXPECT_NEAR(r.radii_px[8], 120.0, kRadiusTolPx) << angle_deg;
    EXPECT_NEAR(r.radii_px[4], 60.0, kRadiusTolPx) << angle_deg;
    EXPECT_NEAR(r.radii_px[12], 60.0, kRadiusTolPx) << angle_deg;
    // The start lies on the major axis (mod 180 deg).
    const double d = std::remainder(r.start_angle_rad - angle_deg * kPi / 180.0, kPi);
    EXPECT_NEAR(d, 0.0, 0.01) << angle_deg;
    // The ellipse's radius at 45 deg: ab / sqrt((b cos)^2 + (a sin)^2).
    const double t = kPi / 4;
    EXPECT_NEAR(r.radii_px[2], 120.0 * 60.0 / std::hypot(60.0 * std::cos(t), 120.0 * std::sin(t)), kRadiusTolPx);
  }
}

TEST(Boundary, StartsAtTheFartherEndOfTheAxis) {
  // A long ellipse plus a disc near its right end: the centroid moves right, so the left end of the
  // major axis is the farther one.
  cv::Mat mask = cv::Mat::zeros(300, 400, CV_8U);
  cv::ellipse(mask, {200, 150}, {120, 40}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::circle(mask, {280, 150}, 50, cv::Scalar(255), cv::FILLED);
  const BoundaryResult r = boundary_radii(mask);
  EXPECT_NEAR(std::cos(r.start_angle_rad), -1.0, 1e-3);  // the left end is farther from the centroid
  EXPECT_GT(r.radii_px[0], r.radii_px[8]);
}

TEST(Boundary, EmptyMaskGivesZerosAndWrongTypeThrows) {
  const auto f = boundary_feature(cv::Mat::zeros(10, 10, CV_8U));
  ASSERT_EQ(f.size(), static_cast<std::size_t>(kBoundaryRadii));
  for (double d : f) EXPECT_EQ(d, 0.0);
  EXPECT_THROW(boundary_feature(cv::Mat::zeros(10, 10, CV_32F)), Error);
}

}  // namespace
}  // namespace clothsense::features
