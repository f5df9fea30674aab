#include "clothsense/features/lying_shape.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/features/color_histogram.hpp"

namespace clothsense::features {

int lying_shape_size(const SilhouetteShapeOptions& options) {
  return options.size() + options.hog_size() + 4 + kColorHistogramSize + kLyingTextureSize;
}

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

// The garment's surface texture inside its mask, eroded so the outline's own edge is left out: the spread of
// L*, a*, b*; the mean grey gradient magnitude at three scales (relative to the mean grey); the gradient
// orientations' magnitude-weighted histogram (8 bins, turned so its largest bin comes first: stripes have one
// strong direction, plaid two); and the uniform local binary patterns of radius 1 and 2 (10 bins each).
std::vector<double> texture_descriptor(const cv::Mat& bgr, const cv::Mat& mask) {
  std::vector<double> out(kLyingTextureSize, 0.0);
  cv::Mat inner;
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  if (cv::countNonZero(inner) < 16) return out;
  cv::Mat lab, gray;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(lab, mean, sd, inner);
  std::size_t k = 0;
  for (int c = 0; c < 3; ++c) out[k++] = sd[c] / 255.0;
  const double grey_mean = std::max(cv::mean(gray, inner)[0], 1.0);
  cv::Mat gx, gy, mag, angle;
  for (double sigma : {1.0, 2.0, 4.0}) {
    cv::Mat g;
    cv::GaussianBlur(gray, g, cv::Size(0, 0), sigma);
    cv::Sobel(g, gx, CV_32F, 1, 0);
    cv::Sobel(g, gy, CV_32F, 0, 1);
    cv::cartToPolar(gx, gy, mag, angle);
    out[k++] = cv::mean(mag, inner)[0] / grey_mean;
  }
  // Orientations (mod 180 deg) at the finest scale.
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::cartToPolar(gx, gy, mag, angle);
  std::array<double, 8> hist{};
  double total = 0;
  for (int y = 0; y < inner.rows; ++y)
    for (int x = 0; x < inner.cols; ++x)
      if (inner.at<std::uint8_t>(y, x)) {
        const double a = std::fmod(angle.at<float>(y, x), static_cast<float>(CV_PI));
        const int b = std::min(7, static_cast<int>(a / CV_PI * 8));
        hist[static_cast<std::size_t>(b)] += mag.at<float>(y, x);
        total += mag.at<float>(y, x);
      }
  const std::size_t top = static_cast<std::size_t>(std::max_element(hist.begin(), hist.end()) - hist.begin());
  for (std::size_t b = 0; b < 8; ++b) out[k++] = total > 0 ? hist[(top + b) % 8] / total : 0.0;
  // Uniform LBP (8 neighbours; 9 uniform codes by their count of ones, 1 bin for the rest) at radius 1 and 2.
  for (int r : {1, 2}) {
    std::array<double, 10> lbp{};
    double n = 0;
    for (int y = r; y < gray.rows - r; ++y)
      for (int x = r; x < gray.cols - r; ++x) {
        if (!inner.at<std::uint8_t>(y, x)) continue;
        const float c = gray.at<float>(y, x);
        static const int dx[8] = {1, 1, 0, -1, -1, -1, 0, 1}, dy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
        int bits[8], ones = 0, changes = 0;
        for (int i = 0; i < 8; ++i) ones += bits[i] = gray.at<float>(y + r * dy[i], x + r * dx[i]) >= c + 2.0f;
        for (int i = 0; i < 8; ++i) changes += bits[i] != bits[(i + 1) % 8];
        lbp[changes <= 2 ? static_cast<std::size_t>(ones) : 9] += 1;
        n += 1;
      }
    for (double v : lbp) out[k++] = n > 0 ? v / n : 0.0;
  }
  return out;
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
  out.color = color_histogram(frame.color, mask);
  out.texture = texture_descriptor(frame.color, mask);
  return out;
}

std::vector<double> lying_shape_vector(const LyingShape& s) {
  if (s.empty()) return {};
  std::vector<double> v = s.shape;
  v.insert(v.end(), s.gray_hog.begin(), s.gray_hog.end());
  v.insert(v.end(), {s.log_area_m2, s.log_major_m, s.log_minor_m, s.border_fraction});
  v.insert(v.end(), s.color.begin(), s.color.end());
  v.insert(v.end(), s.texture.begin(), s.texture.end());
  return v;
}

}  // namespace clothsense::features
