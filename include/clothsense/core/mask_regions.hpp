#pragma once
/// \file mask_regions.hpp
/// Connected regions of a binary mask.

#include <opencv2/core.hpp>

namespace clothsense::core {

/// The largest 8-connected region of `mask` (CV_8U, non-zero = in): CV_8U, 255 on it, 0 elsewhere; on a tie the
/// region of the lowest label (the first in raster order). All 0 when the mask is empty.
cv::Mat largest_component(const cv::Mat& mask);

}  // namespace clothsense::core
