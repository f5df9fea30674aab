#pragma once
/// \file color_histogram.hpp
/// Color histogram (CH) of a segmented article in HSV space [Diss §3.3.3.1, Eqs. 3.14-3.20].

#include <opencv2/core.hpp>
#include <vector>

namespace clothsense::features {

constexpr int kColorHueBins = 15;         ///< hue 0..360 deg [Diss §3.3.3.1]
constexpr int kColorSaturationBins = 10;  ///< saturation 0..1
constexpr int kColorValueBins = 10;       ///< value 0..1
constexpr int kColorHistogramSize = kColorHueBins + kColorSaturationBins + kColorValueBins;  // 35

/// The hue, saturation and value of one RGB colour (channels 0..255) by [Diss Eqs. 3.14-3.20]:
/// hue in degrees [0, 360) or NaN when undefined (C = 0); saturation and value in [0, 1].
struct Hsv {
  double hue_deg;
  double saturation;
  double value;
};
Hsv rgb_to_hsv(double r, double g, double b);

/// Bin of a hue (0..14), 24 deg each; an undefined (NaN) hue goes to bin 0 [Diss §3.3.3.1].
int hue_bin(double hue_deg);

/// CH of the pixels of `bgr` (CV_8UC3) where `mask` (CV_8U, same size) is non-zero:
/// [0, 15) hue, [15, 25) saturation, [25, 35) value. Each of the three sub-histograms holds the
/// fraction of masked pixels per bin, so each sums to 1 and the whole to 3 (all zeros for an empty
/// mask). Throws clothsense::Error on a type or size mismatch.
std::vector<double> color_histogram(const cv::Mat& bgr, const cv::Mat& mask);

}  // namespace clothsense::features
