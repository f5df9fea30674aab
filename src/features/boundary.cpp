#include "clothsense/features/boundary.hpp"

#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRayStepPx = 0.25;  // ray sampling step: finer than a pixel so no pixel is skipped

// Distance from c to the farthest mask pixel along direction (cos a, sin a).
double ray_extent(const cv::Mat& mask, const cv::Point2d& c, double angle_rad) {
  const double dx = std::cos(angle_rad), dy = std::sin(angle_rad);
  const double t_max = std::hypot(mask.cols, mask.rows) + 1.0;
  double last = 0.0;
  for (double t = 0.0; t <= t_max; t += kRayStepPx) {
    const int x = static_cast<int>(std::lround(c.x + t * dx));
    const int y = static_cast<int>(std::lround(c.y + t * dy));
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) break;  // left the image: it cannot re-enter
    if (mask.at<std::uint8_t>(y, x)) last = t;
  }
  return last;
}

}  // namespace

BoundaryResult boundary_radii(const cv::Mat& mask) {
  if (mask.type() != CV_8U) throw Error("boundary_radii", "mask must be CV_8U");
  BoundaryResult r;
  // Centroid and second moments of the mask pixels.
  double n = 0, sx = 0, sy = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x]) {
        n += 1;
        sx += x;
        sy += y;
      }
    }
  }
  if (n == 0) return r;
  r.centroid_px = {sx / n, sy / n};
  double cxx = 0, cyy = 0, cxy = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x]) {
        const double dx = x - r.centroid_px.x, dy = y - r.centroid_px.y;
        cxx += dx * dx;
        cyy += dy * dy;
        cxy += dx * dy;
      }
    }
  }
  // [Diss §3.3.3.4] "starting at the angle of the major axis found by principal components analysis":
  // the major eigenvector of the 2x2 covariance lies at 1/2 atan2(2 c_xy, c_xx - c_yy).
  const double axis = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  // The axis has two ends: start at the one whose boundary is farther (ties: the first one), so the
  // feature does not depend on the sign the eigen solver happens to return.
  const double plus = ray_extent(mask, r.centroid_px, axis);
  const double minus = ray_extent(mask, r.centroid_px, axis + kPi);
  r.start_angle_rad = minus > plus + 1e-9 ? axis + kPi : axis;
  // [Diss §3.3.3.4] 16 angles 0, 22.5, ..., 337.5 deg from the start; for each, the distance from the
  // centroid to the farthest boundary pixel.
  r.radii_px.resize(kBoundaryRadii);
  for (int k = 0; k < kBoundaryRadii; ++k) {
    r.radii_px[static_cast<std::size_t>(k)] =
        ray_extent(mask, r.centroid_px, r.start_angle_rad + k * (2.0 * kPi / kBoundaryRadii));
  }
  return r;
}

std::vector<double> boundary_feature(const cv::Mat& mask) {
  BoundaryResult r = boundary_radii(mask);
  if (r.radii_px.empty()) r.radii_px.assign(kBoundaryRadii, 0.0);
  return r.radii_px;
}

}  // namespace clothsense::features
