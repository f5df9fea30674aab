#pragma once
/// \file boundary.hpp
/// Boundary feature [Diss §3.3.3.4]: distances from the mask centroid to the farthest boundary
/// pixel at 16 angles, starting at the major axis found by PCA.

#include <opencv2/core.hpp>
#include <vector>

namespace clothsense::features {

constexpr int kBoundaryRadii = 16;  ///< angles 0, 22.5, ..., 337.5 deg [Diss §3.3.3.4]

struct BoundaryResult {
  std::vector<double> radii_px;   ///< kBoundaryRadii distances [px]; empty for an empty mask
  cv::Point2d centroid_px;        ///< mask centroid (x, y)
  double start_angle_rad = 0.0;   ///< direction of radius 0 in image coordinates (atan2(dy, dx))
};

/// Boundary of a binary mask (CV_8U, non-zero = article). Radius k lies at start + k * 22.5 deg
/// (increasing atan2(dy, dx), i.e. clockwise on screen since y points down). The start is the
/// PCA major axis of the mask pixels, signed toward the farther of its two boundary ends. Each
/// radius is the distance from the centroid to the farthest mask pixel along the ray (the ray is
/// sampled every 0.25 px; a sample belongs to the pixel it rounds to). Throws clothsense::Error on
/// a wrong type.
BoundaryResult boundary_radii(const cv::Mat& mask);

/// Just the radii of boundary_radii (16 zeros for an empty mask).
std::vector<double> boundary_feature(const cv::Mat& mask);

}  // namespace clothsense::features
