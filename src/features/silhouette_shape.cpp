#include "clothsense/features/silhouette_shape.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

std::optional<std::string> SilhouetteShapeOptions::validate() const {
  if (cell_px < 2) return "cell_px must be >= 2";
  if (canvas_width_px < cell_px || canvas_height_px < cell_px || canvas_width_px % cell_px ||
      canvas_height_px % cell_px)
    return "cell_px must divide canvas_width_px and canvas_height_px";
  if (orientation_bins < 2) return "orientation_bins must be >= 2";
  if (profile_bins < 1 || column_bins < 1) return "profile_bins and column_bins must be >= 1";
  if (fourier_terms < 2 || fourier_terms % 2 || fourier_terms > 62) return "fourier_terms must be even, in [2, 62]";
  return std::nullopt;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// `crop` (CV_32F) resized into the canvas, aspect kept, centred; the rest of the canvas is `fill`.
cv::Mat to_canvas(const cv::Mat& crop, const SilhouetteShapeOptions& o, float fill) {
  const int W = o.canvas_width_px, H = o.canvas_height_px;
  const double s = std::min(static_cast<double>(W) / crop.cols, static_cast<double>(H) / crop.rows);
  const int w = std::clamp(static_cast<int>(std::lround(crop.cols * s)), 1, W);
  const int h = std::clamp(static_cast<int>(std::lround(crop.rows * s)), 1, H);
  cv::Mat small;
  cv::resize(crop, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::Mat canvas(H, W, CV_32F, cv::Scalar(fill));
  small.copyTo(canvas(cv::Rect((W - w) / 2, (H - h) / 2, w, h)));
  cv::GaussianBlur(canvas, canvas, cv::Size(3, 3), 0.8);
  return canvas;
}

// Parts 1 and 6: HOG of a canvas, L2-normalised as a whole.
void append_hog(const cv::Mat& canvas, const SilhouetteShapeOptions& o, std::vector<double>& out) {
  const int W = o.canvas_width_px, H = o.canvas_height_px;
  cv::Mat gx, gy;
  cv::Sobel(canvas, gx, CV_32F, 1, 0, 3);
  cv::Sobel(canvas, gy, CV_32F, 0, 1, 3);
  const int cx = W / o.cell_px, bins = o.orientation_bins;
  const std::size_t base = out.size();
  out.resize(base + static_cast<std::size_t>(o.hog_size()), 0.0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double dx = gx.at<float>(y, x), dy = gy.at<float>(y, x);
      const double mag = std::hypot(dx, dy);
      if (mag <= 0) continue;
      double a = std::atan2(dy, dx);
      if (a < 0) a += kPi;  // unsigned orientation in [0, π)
      if (a >= kPi) a = 0;
      const double pos = a / kPi * bins - 0.5;
      const int b0 = static_cast<int>(std::floor(pos));
      const double t = pos - b0;
      const std::size_t cell = static_cast<std::size_t>((y / o.cell_px) * cx + x / o.cell_px) * static_cast<std::size_t>(bins);
      out[base + cell + static_cast<std::size_t>((b0 + bins) % bins)] += (1 - t) * mag;
      out[base + cell + static_cast<std::size_t>((b0 + 1) % bins)] += t * mag;
    }
  double norm = 0;
  for (std::size_t k = base; k < out.size(); ++k) norm += out[k] * out[k];
  norm = std::sqrt(norm);
  if (norm > 0)
    for (std::size_t k = base; k < out.size(); ++k) out[k] /= norm;
}

// Part 5: Fourier magnitudes of the outline resampled by arc length.
void append_fourier(const std::vector<cv::Point>& contour, int terms, std::vector<double>& out) {
  constexpr int kSamples = 64;
  std::vector<std::complex<double>> z;
  if (contour.size() >= 3) {
    std::vector<double> cum(contour.size() + 1, 0.0);
    for (std::size_t i = 0; i < contour.size(); ++i) {
      const cv::Point d = contour[(i + 1) % contour.size()] - contour[i];
      cum[i + 1] = cum[i] + std::hypot(d.x, d.y);
    }
    const double length = cum.back();
    std::size_t seg = 0;
    for (int k = 0; k < kSamples && length > 0; ++k) {
      const double s = length * k / kSamples;
      while (seg + 1 < contour.size() && cum[seg + 1] <= s) ++seg;
      const double len = cum[seg + 1] - cum[seg];
      const double t = len > 0 ? (s - cum[seg]) / len : 0.0;
      const cv::Point a = contour[seg], b = contour[(seg + 1) % contour.size()];
      z.emplace_back(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
    }
  }
  std::vector<double> mag;
  double energy = 0;
  for (int k = 1; k <= terms / 2; ++k)
    for (int sign : {1, -1}) {
      std::complex<double> Z = 0;
      for (std::size_t n = 0; n < z.size(); ++n)
        Z += z[n] * std::polar(1.0, -2.0 * kPi * sign * k * static_cast<double>(n) / kSamples);
      mag.push_back(std::abs(Z));
    }
  for (double m : mag) energy += m * m;  // the terms kept carry almost all of the outline's energy
  energy = std::sqrt(energy);
  for (double m : mag) out.push_back(energy > 0 ? m / energy : 0.0);
}

}  // namespace

std::vector<double> silhouette_shape_descriptor(const cv::Mat& silhouette, const SilhouetteShapeOptions& options) {
  if (auto e = options.validate()) throw Error("silhouette shape options", *e);
  if (silhouette.empty() || silhouette.type() != CV_8UC1)
    throw Error("silhouette_shape_descriptor", "silhouette must be a non-empty CV_8U image");
  const cv::Mat binary = silhouette != 0;
  const cv::Rect box = cv::boundingRect(binary);
  if (box.area() == 0) return {};
  const cv::Mat crop = binary(box);
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(options.size()));
  cv::Mat crop_f;
  crop.convertTo(crop_f, CV_32F, 1.0 / 255.0);
  append_hog(to_canvas(crop_f, options, 0.0f), options, d);
  const double bh = box.height, bw = box.width;
  // Part 2: width profile (rows).
  cv::Mat row_sum, col_sum;
  cv::reduce(crop / 255, row_sum, 1, cv::REDUCE_SUM, CV_64F);
  cv::reduce(crop / 255, col_sum, 0, cv::REDUCE_SUM, CV_64F);
  auto band_means = [&](const cv::Mat& sums, int count, int bands) {
    for (int b = 0; b < bands; ++b) {
      const int lo = b * count / bands, hi = std::max(lo + 1, (b + 1) * count / bands);
      double s = 0;
      for (int i = lo; i < hi; ++i) s += sums.at<double>(i);
      d.push_back(s / (hi - lo) / bh);
    }
  };
  band_means(row_sum.reshape(1, box.height), box.height, options.profile_bins);
  band_means(col_sum.reshape(1, box.width), box.width, options.column_bins);
  // Part 4: aspect, extent, solidity.
  const double area = cv::countNonZero(crop);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(crop.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t largest = 0;
  for (std::size_t i = 1; i < contours.size(); ++i)
    if (cv::contourArea(contours[i]) > cv::contourArea(contours[largest])) largest = i;
  double hull_area = area;
  if (!contours.empty()) {
    std::vector<cv::Point> hull;
    cv::convexHull(contours[largest], hull);
    hull_area = std::max(area, cv::contourArea(hull));
  }
  d.push_back(bw / bh);
  d.push_back(area / (bw * bh));
  d.push_back(hull_area > 0 ? area / hull_area : 1.0);
  // Part 5: Fourier descriptors of the outline.
  append_fourier(contours.empty() ? std::vector<cv::Point>{} : contours[largest], options.fourier_terms, d);
  return d;
}

std::vector<double> silhouette_gray_hog(const cv::Mat& gray, const cv::Mat& silhouette,
                                        const SilhouetteShapeOptions& options) {
  if (auto e = options.validate()) throw Error("silhouette shape options", *e);
  if (silhouette.empty() || silhouette.type() != CV_8UC1)
    throw Error("silhouette_gray_hog", "silhouette must be a non-empty CV_8U image");
  if (gray.type() != CV_8UC1 || gray.size() != silhouette.size())
    throw Error("silhouette_gray_hog", "gray image must be CV_8U of the silhouette's size");
  const cv::Mat binary = silhouette != 0;
  const cv::Rect box = cv::boundingRect(binary);
  if (box.area() == 0) return {};
  // Outside the silhouette: the mean grey inside it, so the outline adds no gradient of its own.
  const float mean = static_cast<float>(cv::mean(gray(box), binary(box))[0]);
  cv::Mat crop;
  gray(box).convertTo(crop, CV_32F, 1.0 / 255.0);
  crop.setTo(cv::Scalar(mean / 255.0f), ~binary(box));
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(options.hog_size()));
  append_hog(to_canvas(crop, options, mean / 255.0f), options, d);
  return d;
}

}  // namespace clothsense::features
