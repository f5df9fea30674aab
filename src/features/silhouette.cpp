#include "clothsense/features/silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/error.hpp"
#include "clothsense/core/mask_regions.hpp"
#include "clothsense/features/silhouette_shape.hpp"

namespace clothsense::features {

namespace {

void require_color(const cv::Mat& m, const char* where, const char* what) {
  if (m.empty()) throw Error(where, std::string(what) + " is empty");
  if (m.type() != CV_8UC3) throw Error(where, std::string(what) + " must be 8-bit BGR (CV_8UC3)");
}

cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

}  // namespace

std::optional<std::string> SilhouetteOptions::validate() const {
  if (!(difference_threshold > 0 && difference_threshold < 255)) return "difference_threshold must be in (0, 255)";
  if (open_radius_px < 0 || close_radius_px < 0) return "morphology radii must be >= 0";
  if (border_px < 1) return "border_px must be >= 1";
  return std::nullopt;
}

std::optional<std::string> CannyOptions::validate() const {
  if (!(low_threshold >= 0 && high_threshold >= low_threshold)) return "Canny thresholds need 0 <= low <= high";
  if (aperture != 3 && aperture != 5 && aperture != 7) return "Canny aperture must be 3, 5 or 7";
  return std::nullopt;
}

std::optional<std::string> SilhouetteFeatureOptions::validate() const {
  if (auto e = silhouette_canny.validate()) return "silhouette_canny: " + *e;
  if (auto e = gray_canny.validate()) return "gray_canny: " + *e;
  if (gray_edge_margin_px < 0) return "gray_edge_margin_px must be >= 0";
  return std::nullopt;
}

cv::Mat subtract_background(const cv::Mat& color, const cv::Mat& background, const SilhouetteOptions& options) {
  if (auto e = options.validate()) throw Error("subtract_background", *e);
  require_color(color, "subtract_background", "image");
  require_color(background, "subtract_background", "background");
  if (color.size() != background.size())
    throw Error("subtract_background",
                "image " + size_text(color) + " does not match background " + size_text(background));
  // [Diss §3.3.1] silhouette = pixels that differ from the background image.
  cv::Mat diff;
  cv::absdiff(color, background, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat maxdiff = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::Mat mask = maxdiff > options.difference_threshold;
  if (options.open_radius_px > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(options.open_radius_px));
  if (options.close_radius_px > 0) cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disk(options.close_radius_px));
  if (options.keep_largest_component) mask = core::largest_component(mask);
  return mask;
}

cv::Mat estimate_plain_background(const cv::Mat& color, const SilhouetteOptions& options) {
  if (auto e = options.validate()) throw Error("estimate_plain_background", *e);
  require_color(color, "estimate_plain_background", "image");
  const int b = std::min({options.border_px, color.rows / 2, color.cols / 2});
  if (b < 1) throw Error("estimate_plain_background", "image " + size_text(color) + " too small");
  std::vector<std::uint8_t> values[3];
  for (int y = 0; y < color.rows; ++y) {
    const bool edge_row = y < b || y >= color.rows - b;
    for (int x = 0; x < color.cols; ++x) {
      if (!edge_row && x >= b && x < color.cols - b) continue;
      const cv::Vec3b& px = color.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) values[c].push_back(px[c]);
    }
  }
  cv::Scalar median;
  for (int c = 0; c < 3; ++c) {
    auto mid = values[c].begin() + static_cast<std::ptrdiff_t>(values[c].size() / 2);
    std::nth_element(values[c].begin(), mid, values[c].end());
    median[c] = *mid;
  }
  return cv::Mat(color.size(), CV_8UC3, median);
}

double silhouette_area(const cv::Mat& silhouette) {
  if (silhouette.empty()) return 0.0;
  if (silhouette.type() != CV_8UC1) throw Error("silhouette_area", "silhouette must be CV_8U");
  return cv::countNonZero(silhouette);  // a = #{pixels of the silhouette}
}

double silhouette_eccentricity(const cv::Mat& silhouette) {
  if (silhouette.empty()) return 0.0;
  if (silhouette.type() != CV_8UC1) throw Error("silhouette_eccentricity", "silhouette must be CV_8U");
  const cv::Moments m = cv::moments(silhouette, /*binaryImage=*/true);
  if (m.m00 <= 0) return 0.0;
  // Normalised central second moments: covariance of the pixel positions.
  const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, c = m.mu02 / m.m00;
  // Eigenvalues λ1,2 = (a + c)/2 ± sqrt(((a - c)/2)^2 + b^2); e = sqrt(1 - λ2/λ1).
  const double mean = 0.5 * (a + c), root = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double l1 = mean + root, l2 = std::max(0.0, mean - root);
  if (l1 <= 0) return 0.0;  // a single pixel
  return std::sqrt(std::max(0.0, 1.0 - l2 / l1));
}

SilhouetteFeatures silhouette_features(const cv::Mat& color, const cv::Mat& silhouette,
                                       const SilhouetteFeatureOptions& options) {
  if (auto e = options.validate()) throw Error("silhouette_features", *e);
  require_color(color, "silhouette_features", "image");
  if (silhouette.empty() || silhouette.type() != CV_8UC1)
    throw Error("silhouette_features", "silhouette must be a non-empty CV_8U image");
  if (silhouette.size() != color.size())
    throw Error("silhouette_features",
                "silhouette " + size_text(silhouette) + " does not match image " + size_text(color));
  SilhouetteFeatures f;
  f.image_size = color.size();
  const cv::Mat binary = silhouette != 0;
  f.area_px = silhouette_area(binary);
  f.eccentricity = silhouette_eccentricity(binary);
  if (f.empty()) return f;
  cv::Mat edges;
  // BE: Canny edges of the binary silhouette [Diss §3.3.1, f3].
  cv::Canny(binary, edges, options.silhouette_canny.low_threshold, options.silhouette_canny.high_threshold,
            options.silhouette_canny.aperture, /*L2gradient=*/true);
  f.silhouette_edges = edge_points(edges);
  // CE: Canny edges of the grayscale image [Diss §3.3.1, f4].
  cv::Mat gray;
  cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, edges, options.gray_canny.low_threshold, options.gray_canny.high_threshold,
            options.gray_canny.aperture, /*L2gradient=*/true);
  if (options.gray_edges_inside_silhouette) {
    cv::Mat keep = binary;
    if (options.gray_edge_margin_px > 0) cv::dilate(binary, keep, disk(options.gray_edge_margin_px));
    edges &= keep;
  }
  f.gray_edges = edge_points(edges);
  f.shape = silhouette_shape_descriptor(binary);
  f.gray_hog = silhouette_gray_hog(gray, binary);
  return f;
}

}  // namespace clothsense::features
