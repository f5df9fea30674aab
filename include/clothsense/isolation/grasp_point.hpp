#pragma once
/// \file grasp_point.hpp
/// The 2-D grasp point of a region: the pixel farthest from the region boundary [Diss §3.2.3].

#include <opencv2/core.hpp>
#include <optional>

namespace clothsense::isolation {

/// How distances to the boundary are measured.
enum class BoundaryDistance {
  kChamfer,    ///< 5x5 chamfer distance [Borgefors86], what [Diss §3.2.3] computes ("chamfering [7]")
  kEuclidean,  ///< exact Euclidean distance transform
};

/// The innermost pixel of a region.
struct InnermostPoint {
  cv::Point pixel;           ///< (x, y) [px]
  double clearance_px = 0;   ///< its distance to the nearest pixel outside the region [px]
};

/// The pixel of `mask` (CV_8U, non-zero = region) whose distance to the region boundary is largest
/// [Diss §3.2.3]: argmax_{p in R} min_{q not in R} |p - q|; pixels outside the image count as outside the region.
/// Ties go to the first in raster order. nullopt for an empty region. Throws clothsense::Error on a wrongly
/// typed or empty image.
std::optional<InnermostPoint> innermost_point(const cv::Mat& mask, BoundaryDistance metric = BoundaryDistance::kChamfer);

}  // namespace clothsense::isolation
