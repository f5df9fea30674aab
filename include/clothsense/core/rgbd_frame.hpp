#pragma once
/// \file rgbd_frame.hpp
/// A registered colour + depth frame (DESIGN.md, "Conventions").

#include <opencv2/core.hpp>
#include <string>

#include "clothsense/core/camera.hpp"

namespace clothsense::core {

/// Colour and depth registered to one camera: same size, pixel (x, y) of both sees the same ray.
struct RgbdFrame {
  cv::Mat color;    ///< CV_8UC3, BGR
  cv::Mat depth_m;  ///< CV_32F, depth along z [m]; 0 = no reading
  Camera camera;
  double t_s = 0.0;  ///< timestamp [s]

  /// Throws clothsense::Error if the frame is inconsistent (types, sizes, camera, NaN/inf or negative depth).
  /// `where` names the frame in the message ("frame 17").
  void validate(const std::string& where = "frame") const;
};

/// Depth in metres from 16-bit depth units: z = raw / depth_scale (0 stays 0 = no reading).
/// `depth_scale` = units per metre (1000 for millimetres, 5000 for TUM RGB-D).
cv::Mat depth_to_metres(const cv::Mat& depth_u16, double depth_scale = 1000.0);

/// 16-bit depth units from metres: raw = round(z * depth_scale); 0, NaN and values beyond 65535 units
/// become 0 (no reading). Throws if the input holds negative or infinite depth.
cv::Mat depth_to_u16(const cv::Mat& depth_m, double depth_scale = 1000.0);

/// Throws clothsense::Error if a CV_32F depth image holds NaN, inf or negative values.
void check_depth_m(const cv::Mat& depth_m, const std::string& where);

/// Fraction of pixels with a depth reading (> 0).
double valid_depth_fraction(const cv::Mat& depth_m);

}  // namespace clothsense::core
