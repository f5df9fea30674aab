#include "clothsense/unfolding/peak_ridge.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::unfolding {

PeakRidge find_peak_ridge(const cv::Mat& height_m, const cv::Mat& cloth_mask, double peak_fraction) {
  if (height_m.empty() || height_m.type() != CV_32FC1) throw Error("find_peak_ridge", "height must be non-empty CV_32F");
  if (cloth_mask.type() != CV_8UC1 || cloth_mask.size() != height_m.size())
    throw Error("find_peak_ridge", "cloth mask must be CV_8U of the height's size");
  if (!(peak_fraction > 0 && peak_fraction <= 1)) throw Error("find_peak_ridge", "peak_fraction must be in (0, 1]");
  PeakRidge r;
  r.mask = cv::Mat::zeros(height_m.size(), CV_8U);
  double max_v = 0;
  cv::Point max_loc(-1, -1);
  // First maximum in row-major order (minMaxLoc's own order is the same, but spell it out).
  for (int y = 0; y < height_m.rows; ++y) {
    const float* h = height_m.ptr<float>(y);
    const std::uint8_t* m = cloth_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < height_m.cols; ++x)
      if (m[x] && h[x] > max_v) max_v = h[x], max_loc = {x, y};
  }
  if (max_loc.x < 0) return r;
  r.peak_px = max_loc;
  r.peak_height_m = max_v;
  // [Diss Eq. 4.1]  P_R(x, y) = 1 if E(x, y) >= 0.9 · max E(x', y'), else 0.
  r.threshold_m = peak_fraction * max_v;
  cv::Mat above = (height_m >= static_cast<float>(r.threshold_m)) & cloth_mask;
  // "The area that matches this criterion and also includes the maximum value is the peak ridge."
  cv::Mat labels;
  cv::connectedComponents(above, labels, 8, CV_32S);
  const int peak_label = labels.at<int>(max_loc);
  r.mask = labels == peak_label;
  // Centroid (x_C, y_C) and major/minor axes from the second central moments.
  const cv::Moments mo = cv::moments(r.mask, true);
  r.area_px = static_cast<int>(std::lround(mo.m00));
  if (r.area_px == 0) return r;
  r.centroid_px = {mo.m10 / mo.m00, mo.m01 / mo.m00};
  Eigen::Matrix2d C;
  C << mo.mu20 / mo.m00, mo.mu11 / mo.m00, mo.mu11 / mo.m00, mo.mu02 / mo.m00;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  r.major_axis = es.eigenvectors().col(1).normalized();
  r.minor_axis = es.eigenvectors().col(0).normalized();
  r.major_sigma_px = std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  r.minor_sigma_px = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  return r;
}

}  // namespace clothsense::unfolding
