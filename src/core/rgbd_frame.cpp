#include "clothsense/core/rgbd_frame.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

namespace {
std::string size_str(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }
}  // namespace

void check_depth_m(const cv::Mat& depth_m, const std::string& where) {
  if (depth_m.empty()) throw Error(where, "depth image is empty");
  if (depth_m.type() != CV_32FC1) throw Error(where, "depth must be CV_32F single-channel metres");
  // A branch-free pass first (vectorised): every z finite and >= 0 (false for NaN); the pixel is named below.
  bool all_ok = true;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* row = depth_m.ptr<float>(y);
    bool ok = true;
    for (int x = 0; x < depth_m.cols; ++x) ok &= (row[x] >= 0.0f) & (row[x] <= std::numeric_limits<float>::max());
    all_ok &= ok;
  }
  if (all_ok) return;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = row[x];
      if (!std::isfinite(z)) {
        std::ostringstream s;
        s << "depth at pixel (" << x << ", " << y << ") is " << z << " (NaN/inf is not allowed; use 0 for no reading)";
        throw Error(where, s.str());
      }
      if (z < 0) {
        std::ostringstream s;
        s << "depth at pixel (" << x << ", " << y << ") is negative (" << z << " m)";
        throw Error(where, s.str());
      }
    }
  }
}

void RgbdFrame::validate(const std::string& where) const {
  if (auto err = camera.validate()) throw Error(where, "camera: " + *err);
  if (color.empty()) throw Error(where, "colour image is empty");
  if (color.type() != CV_8UC3) throw Error(where, "colour must be 8-bit BGR (CV_8UC3)");
  check_depth_m(depth_m, where);
  if (color.size() != depth_m.size())
    throw Error(where, "depth " + size_str(depth_m) + " does not match color " + size_str(color));
  if (color.cols != camera.width || color.rows != camera.height)
    throw Error(where, "images are " + size_str(color) + " but the camera is " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height));
}

cv::Mat depth_to_metres(const cv::Mat& depth_u16, double depth_scale) {
  if (depth_u16.empty()) throw Error("depth_to_metres", "depth image is empty");
  if (depth_u16.type() != CV_16UC1) throw Error("depth_to_metres", "expected 16-bit single-channel depth");
  if (!(depth_scale > 0 && std::isfinite(depth_scale)))
    throw Error("depth_to_metres", "depth_scale must be positive, got " + std::to_string(depth_scale));
  cv::Mat out;
  depth_u16.convertTo(out, CV_32F, 1.0 / depth_scale);
  return out;
}

cv::Mat depth_to_u16(const cv::Mat& depth_m, double depth_scale) {
  if (!(depth_scale > 0 && std::isfinite(depth_scale)))
    throw Error("depth_to_u16", "depth_scale must be positive, got " + std::to_string(depth_scale));
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("depth_to_u16", "expected CV_32F depth in metres");
  cv::Mat out(depth_m.size(), CV_16UC1);
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* in = depth_m.ptr<float>(y);
    auto* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = in[x];
      if (std::isinf(z) || z < 0) {
        std::ostringstream s;
        s << "depth at pixel (" << x << ", " << y << ") is " << z << " m";
        throw Error("depth_to_u16", s.str());
      }
      const double u = std::isnan(z) ? 0.0 : std::round(z * depth_scale);
      o[x] = (u > 65535.0) ? 0 : static_cast<std::uint16_t>(u);
    }
  }
  return out;
}

double valid_depth_fraction(const cv::Mat& depth_m) {
  if (depth_m.empty()) return 0.0;
  cv::Mat valid = depth_m > 0;
  return static_cast<double>(cv::countNonZero(valid)) / static_cast<double>(depth_m.total());
}

}  // namespace clothsense::core
