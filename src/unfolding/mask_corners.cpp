#include "clothsense/unfolding/mask_corners.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::unfolding {

std::optional<std::string> MaskCornerOptions::validate() const {
  if (!(mask_blur_sigma_px >= 0)) return "mask_blur_sigma_px must be >= 0";
  if (block_size < 2) return "block_size must be >= 2";
  if (aperture != 1 && aperture != 3 && aperture != 5 && aperture != 7) return "aperture must be 1, 3, 5 or 7";
  if (!(harris_k > 0 && harris_k < 0.25)) return "harris_k must be in (0, 0.25)";
  if (!(quality > 0 && quality <= 1)) return "quality must be in (0, 1]";
  if (!(min_distance_px >= 0)) return "min_distance_px must be >= 0";
  if (max_corners < 1) return "max_corners must be >= 1";
  if (!(orientation_radius_px >= 1)) return "orientation_radius_px must be >= 1";
  return std::nullopt;
}

double image_angle_rad(double dx, double dy) {
  // [Diss §4.4.1] 0 toward the image bottom, counter-clockwise: (0, 1) -> 0, (1, 0) -> pi/2.
  double a = std::atan2(dx, dy);
  if (a < 0) a += 2 * M_PI;
  return a;
}

cv::Point2d image_direction(double angle_rad) { return {std::sin(angle_rad), std::cos(angle_rad)}; }

std::vector<MaskCorner> find_mask_corners(const cv::Mat& cloth_mask, const MaskCornerOptions& options) {
  if (auto e = options.validate()) throw Error("mask corner options", *e);
  if (cloth_mask.empty() || cloth_mask.type() != CV_8UC1) throw Error("find_mask_corners", "mask must be non-empty CV_8U");
  std::vector<MaskCorner> out;
  const cv::Rect bbox = cv::boundingRect(cloth_mask);
  if (bbox.area() == 0) return out;
  // Work on the cloth's bounding box with a margin: same result as the whole image, less work.
  const int margin = options.block_size + options.aperture + static_cast<int>(std::ceil(3 * options.mask_blur_sigma_px)) + 4;
  const cv::Rect roi = (bbox + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
                       cv::Rect(0, 0, cloth_mask.cols, cloth_mask.rows);
  cv::Mat m;
  cv::Mat mask = cloth_mask;
  if (options.outer_contour_only) {
    // Every outer contour filled: the mask without its holes.
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(cloth_mask != 0, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    mask = cv::Mat::zeros(cloth_mask.size(), CV_8U);
    cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  }
  mask(roi).convertTo(m, CV_32F, 1.0 / 255.0);
  cv::threshold(m, m, 0.0, 1.0, cv::THRESH_BINARY);
  // Pad so that a cloth touching the image border still has a background around it.
  cv::copyMakeBorder(m, m, margin, margin, margin, margin, cv::BORDER_CONSTANT, 0);
  if (options.mask_blur_sigma_px > 0) {
    cv::GaussianBlur(m, m, cv::Size(), options.mask_blur_sigma_px);
    // The blur's far tails are tiny; their squared derivatives would be denormal floats, which make
    // the Harris products many times slower. They carry no corner: set them to zero.
    cv::threshold(m, m, 1e-6, 0.0, cv::THRESH_TOZERO);
  }
  // Harris response R = det(M) - k·trace(M)² of the structure tensor M summed over block_size
  // [Harris88]; corners are its local maxima >= quality · max R, strongest first, at least
  // min_distance_px apart (what cv::goodFeaturesToTrack does, without its cost on this image).
  cv::Mat response;
  cv::cornerHarris(m, response, options.block_size, options.aperture, options.harris_k);
  double max_r = 0;
  cv::minMaxLoc(response, nullptr, &max_r);
  std::vector<cv::Point2f> pts;
  if (max_r > 0) {
    cv::Mat dil;
    cv::dilate(response, dil, cv::Mat());
    const float thr = static_cast<float>(options.quality * max_r);
    std::vector<std::pair<float, cv::Point>> cand;
    for (int y = 1; y + 1 < response.rows; ++y) {
      const float* r = response.ptr<float>(y);
      const float* d = dil.ptr<float>(y);
      for (int x = 1; x + 1 < response.cols; ++x)
        if (r[x] >= thr && r[x] == d[x]) cand.push_back({r[x], {x, y}});
    }
    std::stable_sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    const double min_d2 = options.min_distance_px * options.min_distance_px;
    for (const auto& c : cand) {
      bool far = true;
      for (const auto& p : pts) far = far && (p.x - c.second.x) * (p.x - c.second.x) + (p.y - c.second.y) * (p.y - c.second.y) >= min_d2;
      if (!far) continue;
      pts.emplace_back(static_cast<float>(c.second.x), static_cast<float>(c.second.y));
      if (static_cast<int>(pts.size()) >= options.max_corners) break;
    }
  }
  const cv::Point2d offset(roi.x - margin, roi.y - margin);
  const int r = static_cast<int>(std::ceil(options.orientation_radius_px));
  for (const auto& p : pts) {
    MaskCorner c;
    c.position_px = cv::Point2d(p.x, p.y) + offset;
    c.response = response.at<float>(cv::Point(std::lround(p.x), std::lround(p.y)));
    // Nearest cloth pixel within 2 px (the blurred mask's corner can sit just outside the cloth).
    double best = 1e9;
    const int cx = static_cast<int>(std::lround(c.position_px.x)), cy = static_cast<int>(std::lround(c.position_px.y));
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= cloth_mask.cols || y >= cloth_mask.rows || !cloth_mask.at<std::uint8_t>(y, x)) continue;
        const double d2 = (x - c.position_px.x) * (x - c.position_px.x) + (y - c.position_px.y) * (y - c.position_px.y);
        if (d2 < best) best = d2, c.grasp_px = {x, y};
      }
    if (best > 1e8) continue;
    // Orientation theta_N: away from the mean of the cloth pixels in a disc around the corner.
    double sx = 0, sy = 0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (dx * dx + dy * dy > options.orientation_radius_px * options.orientation_radius_px) continue;
        const int x = c.grasp_px.x + dx, y = c.grasp_px.y + dy;
        if (x < 0 || y < 0 || x >= cloth_mask.cols || y >= cloth_mask.rows || !mask.at<std::uint8_t>(y, x)) continue;
        sx += dx, sy += dy;
      }
    const double norm = std::hypot(sx, sy);
    if (norm > 1e-9) c.outward = {-sx / norm, -sy / norm};
    c.orientation_rad = image_angle_rad(c.outward.x, c.outward.y);
    out.push_back(c);
  }
  return out;
}

}  // namespace clothsense::unfolding
