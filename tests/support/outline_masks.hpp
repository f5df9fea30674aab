#pragma once
// Test support: garment outlines drawn as filled polygons (a shirt with sleeves, a pair of pants, a
// rectangle), turned by an angle and scaled about a centre, and a flat frame that sees them.

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::testing {

enum class Outline { kShirt, kPants, kRectangle };

/// The outline's polygon in unit coordinates (about 160 units tall, centred near the origin).
inline std::vector<cv::Point2d> outline_polygon(Outline o) {
  switch (o) {
    case Outline::kShirt:
      return {{0, -80}, {40, -70}, {90, -20}, {75, 0}, {40, -30}, {40, 80}, {-40, 80}, {-40, -30}, {-75, 0}, {-90, -20}, {-40, -70}};
    case Outline::kPants:
      return {{-40, -80}, {40, -80}, {45, 80}, {10, 80}, {0, -40}, {-10, 80}, {-45, 80}};
    case Outline::kRectangle:
      return {{-60, -80}, {60, -80}, {60, 80}, {-60, 80}};
  }
  return {};
}

/// The outline filled into a CV_8U mask of `size`: unit point p goes to centre + s R(angle) p, mirrored
/// left-right first when `mirror`.
inline cv::Mat outline_mask(Outline o, cv::Size size, cv::Point2d centre, double s, double angle_rad, bool mirror = false) {
  std::vector<cv::Point> poly;
  const double c = std::cos(angle_rad), n = std::sin(angle_rad);
  for (cv::Point2d p : outline_polygon(o)) {
    if (mirror) p.x = -p.x;
    poly.emplace_back(static_cast<int>(std::lround(centre.x + s * (c * p.x - n * p.y))),
                      static_cast<int>(std::lround(centre.y + s * (n * p.x + c * p.y))));
  }
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return m;
}

/// A 640 × 480 frame of a flat surface at depth `z_m`, grey where `mask` is set and black elsewhere.
inline core::RgbdFrame flat_frame(const cv::Mat& mask, double z_m) {
  core::RgbdFrame f;
  f.color = cv::Mat(mask.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  f.color.setTo(cv::Scalar(150, 120, 90), mask);
  f.depth_m = cv::Mat(mask.size(), CV_32F, cv::Scalar(static_cast<float>(z_m)));
  return f;
}

}  // namespace clothsense::testing
