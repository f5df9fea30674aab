#pragma once
/// \file peak_ridge.hpp
/// Step one of the second phase: the peak ridge P_R [Diss §4.3.1, Eq. 4.1].

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace clothsense::unfolding {

/// The connected region of pixels within (1 - peak_fraction) of the highest point, holding it.
struct PeakRidge {
  cv::Mat mask;                 ///< CV_8U, 255 on P_R
  cv::Point peak_px{-1, -1};    ///< the highest cloth pixel (first in row-major order on ties)
  double peak_height_m = 0.0;   ///< max E(x, y) [m]
  double threshold_m = 0.0;     ///< peak_fraction · max E [m]
  int area_px = 0;              ///< pixels in P_R
  Eigen::Vector2d centroid_px{0, 0};  ///< (x_C, y_C) of P_R [px]
  /// Unit vectors of the major / minor axes of P_R (second moments), in image coordinates (x, y).
  Eigen::Vector2d major_axis{1, 0}, minor_axis{0, 1};
  double major_sigma_px = 0.0;  ///< standard deviation of P_R along the major axis [px]
  double minor_sigma_px = 0.0;  ///< and along the minor axis [px]
  bool found() const { return area_px > 0; }
};

/// [Diss Eq. 4.1]  P_R(x, y) = 1 if E(x, y) >= peak_fraction · max E, else 0; the peak ridge is the
/// 8-connected component of P_R holding the maximum. `cloth_mask` (CV_8U) limits it to cloth
/// pixels. An empty cloth (or max E <= 0) gives an empty ridge (found() false).
PeakRidge find_peak_ridge(const cv::Mat& height_m, const cv::Mat& cloth_mask, double peak_fraction = 0.9);

}  // namespace clothsense::unfolding
