#pragma once
/// \file frame_difference.hpp
/// Did something come out of the pile? Frame differencing of the overhead images before and after a bobbing
/// attempt [Diss §3.2.4].

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::isolation {

/// [Diss §3.2.4] uses "simple frame differencing with a threshold" and gives no values: ours are below.
struct FrameDifferenceOptions {
  /// Side of the box filter [px] applied to both images first, so sensor noise (sigma a few grey levels)
  /// averages out; 1 = none.
  int blur_px = 5;
  /// A pixel changed if max over the colour channels of |I_after - I_before| > this [levels of 255]. Colour, not grey:
  /// a red shirt on a grey table differ little in grey.
  int pixel_threshold = 25;
  /// The pile changed if more than this fraction of the image changed: 0.5 %, the size below which [Diss §3.2.4]
  /// no longer counts a region as an item.
  double changed_fraction = 0.005;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

struct FrameDifference {
  cv::Mat changed;                ///< CV_8U, 255 where the pixel changed
  double changed_fraction = 0;    ///< changed pixels / image pixels
  bool item_removed = false;      ///< changed_fraction > options.changed_fraction
};

/// Compares two overhead images (BGR or grey, same size and type). Throws clothsense::Error on mismatched or empty images.
FrameDifference difference_frames(const cv::Mat& before, const cv::Mat& after, const FrameDifferenceOptions& options = {});

}  // namespace clothsense::isolation
