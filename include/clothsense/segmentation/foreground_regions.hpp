#pragma once
/// \file foreground_regions.hpp
/// Regions of a label image and the foreground of a pile: the segments that do not touch the image border
/// [Diss §3.2.1].

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace clothsense::segmentation {

/// One labelled region.
struct Region {
  int label = 0;                 ///< value in the label image
  int area_px = 0;               ///< number of pixels
  cv::Rect bbox;                 ///< bounding box [px]
  cv::Point2d centroid_px;       ///< mean pixel position (x, y)
  bool touches_border = false;   ///< some pixel lies in the first/last row or column
};

/// Statistics of every label 0 .. count-1 (labels that have no pixel get area 0). `labels` is CV_32S.
/// Throws clothsense::Error if a label lies outside 0 .. count-1 or the image is empty / wrongly typed.
std::vector<Region> region_statistics(const cv::Mat& labels, int count);

/// The foreground regions of a pile: those that do not touch the image border [Diss §3.2.1], in label order.
std::vector<Region> foreground_regions(const cv::Mat& labels, int count);

/// 255 where labels == label, else 0 (CV_8U).
cv::Mat region_mask(const cv::Mat& labels, int label);

/// A false-colour picture of a label image (BGR), one pseudo-random colour per label (same labels and seed
/// → same colours).
cv::Mat colorize_labels(const cv::Mat& labels, std::uint64_t seed = 1);

/// Draws the boundaries between regions onto `bgr` (same size as `labels`) in `color`.
void draw_region_boundaries(cv::Mat& bgr, const cv::Mat& labels, const cv::Scalar& color);

}  // namespace clothsense::segmentation
