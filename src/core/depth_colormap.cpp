#include "clothsense/core/depth_colormap.hpp"

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

cv::Mat colorize_depth(const cv::Mat& depth_m, const DepthColormapOptions& options) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("colorize_depth", "expected CV_32F depth in metres");
  const cv::Mat valid = depth_m > 0;
  double lo = options.min_m, hi = options.max_m;
  if (lo == hi) {
    if (cv::countNonZero(valid) > 0) {
      cv::minMaxLoc(depth_m, &lo, &hi, nullptr, nullptr, valid);
    } else {
      lo = 0.0;
      hi = 1.0;
    }
  }
  if (hi <= lo) hi = lo + 1e-3;
  cv::Mat scaled;
  depth_m.convertTo(scaled, CV_8U, 255.0 / (hi - lo), -255.0 * lo / (hi - lo));
  cv::Mat colored;
  cv::applyColorMap(scaled, colored, cv::COLORMAP_TURBO);
  colored.setTo(cv::Scalar(0, 0, 0), ~valid);
  if (!options.legend) return colored;

  // Colour bar with labels on the right: near (lo) at the bottom, far (hi) at the top.
  const int bar_w = 24, pad = 8, label_w = 72;
  const int h = std::max(colored.rows, 120);  // room for the bar and its five labels beside a small image
  cv::Mat out(h, colored.cols + pad + bar_w + label_w, CV_8UC3, cv::Scalar(255, 255, 255));
  colored.copyTo(out(cv::Rect(0, 0, colored.cols, colored.rows)));
  const int top = 12, bottom = h - 12;
  cv::Mat ramp(bottom - top, 1, CV_8U);
  for (int i = 0; i < ramp.rows; ++i) ramp.at<unsigned char>(i) = static_cast<unsigned char>(255 - (255 * i) / std::max(1, ramp.rows - 1));
  cv::Mat ramp_c;
  cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_TURBO);
  cv::resize(ramp_c, ramp_c, cv::Size(bar_w, ramp.rows), 0, 0, cv::INTER_NEAREST);
  const int bx = colored.cols + pad;
  ramp_c.copyTo(out(cv::Rect(bx, top, bar_w, ramp.rows)));
  const double font = std::max(0.35, h / 1200.0);
  for (int k = 0; k <= 4; ++k) {
    const double v = hi - (hi - lo) * k / 4.0;
    const int y = top + (bottom - top - 1) * k / 4;
    char label[32];
    std::snprintf(label, sizeof label, "%.3f m", v);
    cv::line(out, {bx + bar_w, y}, {bx + bar_w + 4, y}, cv::Scalar(0, 0, 0));
    cv::putText(out, label, {bx + bar_w + 6, y + 4}, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return out;
}

}  // namespace clothsense::core
