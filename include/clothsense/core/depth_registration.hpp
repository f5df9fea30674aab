#pragma once
/// \file depth_registration.hpp
/// A colour and a depth image that are not registered (different sizes, no calibration), brought together by an
/// approximate affine pixel map: the depth resampled into the colour image, so the pair is one RgbdFrame.
///
/// Usage: `frame.depth_m = depth_in_color(depth_640x480, color.size(), DepthRegistration::kinect_sxga());`

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::core {

/// The depth pixel that sees what colour pixel (x, y) sees:
///   x_depth = scale_x x + offset_x,  y_depth = scale_y y + offset_y   [px].
/// An affine map ignores the parallax between the two cameras (for a Kinect's 2.5 cm baseline it changes by about
/// 1.5 depth px between 1.0 and 1.3 m).
struct DepthRegistration {
  double scale_x = 1, scale_y = 1;    ///< depth px per colour px
  double offset_x = 0, offset_y = 0;  ///< [depth px]

  /// A Kinect v1 (PrimeSense) recording of 1280x1024 colour beside 640x480 depth, as in the CloPeMa garment dataset:
  /// scale 1/2, offset (-3, -18) depth px. Estimated once from the three shared CloPeMa frames: the offset that
  /// maximises, over the three, the overlap of each garment's annotated outline (poly_c, colour px, mapped) with its
  /// depth pixels over 4 mm above the fitted floor. Each frame's own best offset lies in x -11..0, y -19..-16: expect
  /// up to ~8 depth px (16 colour px) of error in x and ~2 (4) in y.
  static DepthRegistration kinect_sxga();
  /// Parses "kinect-sxga" or "SX,SY,OX,OY" (four numbers); nullopt with `error` set otherwise.
  static std::optional<DepthRegistration> parse(const std::string& text, std::string* error = nullptr);
  std::optional<std::string> validate() const;  ///< nullopt = valid (finite, scales positive)
};

/// `depth_m` (CV_32F, metres, 0 = no reading) resampled into an image of `color_size`: each colour pixel takes the
/// nearest depth pixel under `registration`, 0 where that falls outside the depth image. Throws clothsense::Error
/// on an empty or wrongly typed depth, an empty size or an invalid registration.
cv::Mat depth_in_color(const cv::Mat& depth_m, cv::Size color_size, const DepthRegistration& registration);

}  // namespace clothsense::core
