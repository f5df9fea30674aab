#pragma once
/// \file depth_colormap.hpp
/// False-colour rendering of depth or height images for people to look at.

#include <opencv2/core.hpp>

namespace clothsense::core {

struct DepthColormapOptions {
  double min_m = 0.0;  ///< colour range [m]; min_m == max_m means "the valid range of the image"
  double max_m = 0.0;
  bool legend = true;  ///< draw a colour bar with labelled metres on the right
};

/// BGR image: valid depth (> 0) through the Turbo colour map, no reading in black, optional legend.
cv::Mat colorize_depth(const cv::Mat& depth_m, const DepthColormapOptions& options = {});

}  // namespace clothsense::core
