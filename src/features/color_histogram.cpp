#include "clothsense/features/color_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

Hsv rgb_to_hsv(double r, double g, double b) {
  const double M = std::max({r, g, b});  // [Diss Eq. 3.14] M = max(R, G, B)
  const double m = std::min({r, g, b});  // [Diss Eq. 3.15] m = min(R, G, B)
  const double C = M - m;                // [Diss Eq. 3.16] C = M - m
  // [Diss Eq. 3.17] H' = undefined if C = 0; (G - B)/C mod 6 if M = R; (B - R)/C + 2 if M = G;
  //                      (R - G)/C + 4 if M = B.
  double h_prime = std::numeric_limits<double>::quiet_NaN();
  if (C > 0.0) {
    if (M == r) {
      h_prime = std::fmod((g - b) / C, 6.0);
      if (h_prime < 0.0) h_prime += 6.0;  // mod 6 into [0, 6)
    } else if (M == g) {
      h_prime = (b - r) / C + 2.0;
    } else {
      h_prime = (r - g) / C + 4.0;
    }
  }
  Hsv hsv;
  hsv.hue_deg = 60.0 * h_prime;          // [Diss Eq. 3.18] H = 60 deg x H'
  if (hsv.hue_deg >= 360.0) hsv.hue_deg -= 360.0;
  hsv.value = M / 255.0;                 // [Diss Eq. 3.19] V = max(R, G, B), scaled to 0..1
  hsv.saturation = M > 0.0 ? C / M : 0.0;  // [Diss Eq. 3.20] S = C / V (0 for black)
  return hsv;
}

int hue_bin(double hue_deg) {
  // [Diss §3.3.3.1] "In the case of C = 0, the first bin in the hue color channel is incremented".
  if (!std::isfinite(hue_deg)) return 0;
  const int b = static_cast<int>(std::floor(hue_deg / (360.0 / kColorHueBins)));
  return std::clamp(b, 0, kColorHueBins - 1);
}

std::vector<double> color_histogram(const cv::Mat& bgr, const cv::Mat& mask) {
  if (bgr.type() != CV_8UC3) throw Error("color_histogram", "image must be CV_8UC3 (BGR)");
  if (mask.type() != CV_8U || mask.size() != bgr.size()) {
    throw Error("color_histogram", "mask must be CV_8U of the image's size " + std::to_string(bgr.cols) + "x" +
                                       std::to_string(bgr.rows));
  }
  std::vector<double> hist(kColorHistogramSize, 0.0);
  std::size_t count = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (!m[x]) continue;
      const Hsv hsv = rgb_to_hsv(row[x][2], row[x][1], row[x][0]);
      const int s = std::min(static_cast<int>(hsv.saturation * kColorSaturationBins), kColorSaturationBins - 1);
      const int v = std::min(static_cast<int>(hsv.value * kColorValueBins), kColorValueBins - 1);
      hist[hue_bin(hsv.hue_deg)] += 1.0;
      hist[kColorHueBins + s] += 1.0;
      hist[kColorHueBins + kColorSaturationBins + v] += 1.0;
      ++count;
    }
  }
  if (count > 0) {
    for (double& h : hist) h /= static_cast<double>(count);
  }
  return hist;
}

}  // namespace clothsense::features
