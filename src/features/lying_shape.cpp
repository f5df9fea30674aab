#include "clothsense/features/lying_shape.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

int lying_shape_size(const SilhouetteShapeOptions& options) { return options.size() + options.hog_size() + 4; }

namespace {

// Share of the outline's points on the image's outer pixels.
double border_fraction(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t all = 0, on = 0;
  for (const auto& c : contours)
    for (const cv::Point& p : c) {
      ++all;
      on += p.x == 0 || p.y == 0 || p.x == mask.cols - 1 || p.y == mask.rows - 1;
    }
  return all > 0 ? static_cast<double>(on) / static_cast<double>(all) : 0.0;
}

double median_depth(const cv::Mat& depth_m, const cv::Mat& mask) {
  std::vector<float> z;
  for (int y = 0; y < mask.rows; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    const float* d = depth_m.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (m[x] && d[x] > 0) z.push_back(d[x]);
  }
  if (z.empty()) throw Error("lying shape", "no depth reading inside the article's mask");
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

}  // namespace

LyingShape lying_shape(const core::RgbdFrame& frame, const cv::Mat& mask_in, const SilhouetteShapeOptions& options) {
  if (auto e = options.validate()) throw Error("lying shape options", *e);
  frame.validate("lying shape frame");
  if (mask_in.type() != CV_8UC1 || mask_in.size() != frame.color.size())
    throw Error("lying shape", "the mask must be CV_8U and the frame's size");
  LyingShape out;
  const cv::Mat mask = mask_in > 0;
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0) return out;

  // Turn about the centroid so the major axis is vertical, into a canvas that holds every pixel.
  const double cx = m.m10 / m.m00, cy = m.m01 / m.m00;
  const double theta = 0.5 * std::atan2(2 * m.mu11, m.mu20 - m.mu02);  // major axis, x toward y [rad]
  const cv::Rect box = cv::boundingRect(mask);
  double reach = 0;
  for (const cv::Point2d corner : {cv::Point2d(box.x, box.y), cv::Point2d(box.br().x, box.y),
                                   cv::Point2d(box.x, box.br().y), cv::Point2d(box.br().x, box.br().y)})
    reach = std::max(reach, std::hypot(corner.x - cx, corner.y - cy));
  const int side = 2 * static_cast<int>(std::ceil(reach)) + 3;
  cv::Mat turn = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(cx), static_cast<float>(cy)),
                                         theta * 180.0 / CV_PI - 90.0, 1.0);
  turn.at<double>(0, 2) += side / 2.0 - cx;
  turn.at<double>(1, 2) += side / 2.0 - cy;
  cv::Mat gray, turned_mask, turned_gray;
  cv::cvtColor(frame.color, gray, cv::COLOR_BGR2GRAY);
  cv::warpAffine(mask, turned_mask, turn, cv::Size(side, side), cv::INTER_NEAREST);
  cv::warpAffine(gray, turned_gray, turn, cv::Size(side, side), cv::INTER_LINEAR);
  // Mirror so the third moments along (y) and across (x) the axis are >= 0.
  const cv::Moments t = cv::moments(turned_mask, true);
  if (t.mu03 < 0) {
    cv::flip(turned_mask, turned_mask, 0);
    cv::flip(turned_gray, turned_gray, 0);
  }
  if (t.mu30 < 0) {
    cv::flip(turned_mask, turned_mask, 1);
    cv::flip(turned_gray, turned_gray, 1);
  }
  out.shape = silhouette_shape_descriptor(turned_mask, options);
  out.gray_hog = silhouette_gray_hog(turned_gray, turned_mask, options);

  const double pixel_m = median_depth(frame.depth_m, mask) / frame.camera.fx;
  const double spread = std::sqrt(4 * m.mu11 * m.mu11 + (m.mu20 - m.mu02) * (m.mu20 - m.mu02));
  const double major_var = (m.mu20 + m.mu02 + spread) / (2 * m.m00);
  const double minor_var = std::max((m.mu20 + m.mu02 - spread) / (2 * m.m00), 1.0 / 12.0);  // one pixel wide at least
  out.log_area_m2 = std::log(m.m00 * pixel_m * pixel_m);
  out.log_major_m = std::log(std::sqrt(12 * major_var) * pixel_m);
  out.log_minor_m = std::log(std::sqrt(12 * minor_var) * pixel_m);
  out.border_fraction = border_fraction(mask);
  return out;
}

std::vector<double> lying_shape_vector(const LyingShape& s) {
  if (s.empty()) return {};
  std::vector<double> v = s.shape;
  v.insert(v.end(), s.gray_hog.begin(), s.gray_hog.end());
  v.insert(v.end(), {s.log_area_m2, s.log_major_m, s.log_minor_m, s.border_fraction});
  return v;
}

}  // namespace clothsense::features
