#pragma once
// Constructed height images for the unfolding tests: ground truth from construction.

#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/unfolding/height_image.hpp"

namespace clothsense::test {

/// One cloth layer of the constructed scenes [m]: above th = 5 mm so a layer's edge is a
/// discontinuity, below mu = 8 mm so one layer counts as flat and two do not.
constexpr double kLayerM = 0.006;
/// Pixel size of the constructed top views [m] (a 200 px square is a 30 cm washcloth).
constexpr double kPixelM = 0.0015;

inline cv::Mat polygon_mask(cv::Size size, const std::vector<cv::Point>& poly) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  return m;
}

inline unfolding::HeightImage from_layers(const cv::Mat& layers_u8) {
  cv::Mat h;
  layers_u8.convertTo(h, CV_32F, kLayerM);
  unfolding::HeightImage img;
  img.height_m = h;
  img.cloth_mask = layers_u8 > 0;
  img.view = unfolding::TableView::orthographic(h.cols, h.rows, kPixelM);
  return img;
}

/// The flat square: corners (60,40), (260,40), (260,240), (60,240) in a 320x280 image, one layer.
inline std::vector<cv::Point> square_corners() { return {{60, 40}, {260, 40}, {260, 240}, {60, 240}}; }
inline unfolding::HeightImage flat_square() {
  return from_layers(polygon_mask({320, 280}, square_corners()) / 255);
}

/// The square with its bottom-right corner folded back on itself along x + y = 380: the cut triangle
/// (260,120), (260,240), (140,240) is mirrored onto the square as the flap (260,120), (140,240),
/// (140,120), two layers thick. The mask is the pentagon left of the fold line.
struct FlapScene {
  unfolding::HeightImage image;
  cv::Mat flap;                                       // CV_8U, the double layer
  std::vector<cv::Point> mask_corners;                // the pentagon's five corners
  std::vector<cv::Point> flap_corners;                // of those, the flap's: the fold line's ends
  cv::Point flap_tip{140, 120};                       // inside the mask, not a mask corner
};
inline FlapScene folded_corner_square() {
  FlapScene s;
  s.mask_corners = {{60, 40}, {260, 40}, {260, 120}, {140, 240}, {60, 240}};
  s.flap_corners = {{260, 120}, {140, 240}};
  const cv::Mat base = polygon_mask({320, 280}, s.mask_corners) / 255;
  s.flap = polygon_mask({320, 280}, {{260, 120}, {140, 240}, {140, 120}});
  cv::Mat layers = base.clone();
  layers.setTo(2, s.flap & (base > 0));
  s.flap &= base > 0;
  s.image = from_layers(layers);
  return s;
}

}  // namespace clothsense::test
