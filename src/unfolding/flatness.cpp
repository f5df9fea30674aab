#include "clothsense/unfolding/flatness.hpp"

#include <cmath>
#include <opencv2/core.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::unfolding {

double pc_flat(const HeightImage& image, double mu_m) {
  image.validate("pc_flat");
  // [Diss Eq. 4.4]  PC_flat = #{(x, y) : E(x, y) < mu} / #{(x, y) : E(x, y) > 0}, over the cloth pixels.
  long flat = 0, cloth = 0;
  for (int y = 0; y < image.height_m.rows; ++y) {
    const float* h = image.height_m.ptr<float>(y);
    const std::uint8_t* m = image.cloth_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.height_m.cols; ++x) {
      if (!m[x]) continue;
      ++cloth;
      flat += h[x] < mu_m;
    }
  }
  return cloth ? static_cast<double>(flat) / cloth : 0.0;
}

double coverage_m2(const HeightImage& image) {
  image.validate("coverage");
  if (image.view.is_orthographic())
    return cv::countNonZero(image.cloth_mask) * image.view.pixel_size_m * image.view.pixel_size_m;
  double area = 0;
  for (int y = 0; y < image.cloth_mask.rows; ++y) {
    const std::uint8_t* m = image.cloth_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cloth_mask.cols; ++x)
      if (m[x]) area += image.view.pixel_area_m2(x, y);
  }
  return area;
}

double normalised_coverage(double coverage, double initial_coverage, double flat_coverage) {
  // [Lin20] NC = (cov - cov0) / (cov_flat - cov0).
  if (std::abs(flat_coverage - initial_coverage) < 1e-12)
    throw Error("normalised_coverage", "flat coverage equals the initial coverage");
  return (coverage - initial_coverage) / (flat_coverage - initial_coverage);
}

int mask_difference_px(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != CV_8UC1 || b.type() != CV_8UC1)
    throw Error("mask_difference_px", "masks must be CV_8U of one size");
  return cv::countNonZero((a != 0) ^ (b != 0));
}

}  // namespace clothsense::unfolding
