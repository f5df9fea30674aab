#pragma once
/// \file mask_corners.hpp
/// Step two of the second phase: corners C_L of the binary cloth mask by the Harris detector
/// [Diss §4.3.2, Harris88].

#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clothsense::unfolding {

/// Harris corners of the mask. [Diss] names the detector but gives none of its parameters: these
/// are ours, sized for a cloth of ~100-300 px across at 640x480.
struct MaskCornerOptions {
  double mask_blur_sigma_px = 1.5;  ///< Gaussian blur of the 0/1 mask before Harris (softens pixel stairs) [px]
  int block_size = 7;               ///< Harris window [px]
  int aperture = 3;                 ///< Sobel aperture
  double harris_k = 0.04;           ///< Harris k (det - k·trace²), the usual value [Harris88]
  double quality = 0.1;             ///< keep responses >= quality · strongest response
  double min_distance_px = 12.0;    ///< non-maximum suppression radius [px]
  int max_corners = 32;             ///< at most this many corners, strongest first
  double orientation_radius_px = 8; ///< radius of the window whose cloth pixels give the orientation [px]
  /// Beyond [Diss] (default): corners of the outer contour only: the mask's holes (missing depth, a dip in a real
  /// cloth) are filled before Harris, so no corner comes from a hole's rim. False in diss(): Harris on the mask as
  /// it is [Diss §4.3.2].
  bool outer_contour_only = true;
  std::optional<std::string> validate() const;
};

/// One corner: position (x_N, y_N) and orientation theta_N [Diss §4.3.2].
struct MaskCorner {
  cv::Point2d position_px;  ///< Harris corner, sub-pixel [px]
  cv::Point grasp_px;       ///< nearest cloth pixel to it (where a gripper can take it) [px]
  /// Unit vector (x, y) from the corner out of the cloth: minus the mean offset of the cloth pixels
  /// within orientation_radius_px. Its angle in [Diss]'s convention is `orientation_rad`.
  cv::Point2d outward{0, 1};
  double orientation_rad = 0;  ///< angle of `outward`, 0 = image bottom, counter-clockwise [rad]
  double response = 0;         ///< Harris response
};

/// Harris corners of `cloth_mask` (CV_8U, non-zero = cloth), strongest first. Only corners within
/// 2 px of the cloth are kept (the blurred mask's response can sit just outside it).
std::vector<MaskCorner> find_mask_corners(const cv::Mat& cloth_mask, const MaskCornerOptions& options = {});

/// [Diss §4.4.1] angle convention: image direction (dx, dy) -> angle, 0 = toward the image bottom
/// (+y), counter-clockwise as seen in the image (90° = +x, right). angle = atan2(dx, dy).
double image_angle_rad(double dx, double dy);
/// Unit image direction (dx, dy) = (sin a, cos a) of a [Diss] angle.
cv::Point2d image_direction(double angle_rad);

}  // namespace clothsense::unfolding
