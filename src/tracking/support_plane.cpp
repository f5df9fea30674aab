#include "clothsense/tracking/support_plane.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/geometry/order_statistics.hpp"
#include "clothsense/geometry/plane_fit.hpp"

namespace clothsense::tracking {

std::optional<std::string> SupportPlaneOptions::validate() const {
  if (!(max_tilt_deg > 0 && max_tilt_deg <= 90)) return "max_tilt_deg must be in (0, 90]";
  if (!(inlier_m > 0)) return "inlier_m must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (stride_px < 1) return "stride_px must be >= 1";
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1)) return "min_inlier_fraction must be in [0, 1]";
  if (!(max_depth_m > 0)) return "max_depth_m must be positive";
  return std::nullopt;
}

std::optional<SupportPlane> find_support_plane(const core::RgbdFrame& frame, const SupportPlaneOptions& o) {
  if (auto e = o.validate()) throw Error("SupportPlaneOptions", *e);
  frame.validate("find_support_plane");
  // Sampled points with their local surface normal (from the neighbours stride px away). An inlier must lie on the
  // plane and face its way: points of a depth step (a near edge in front of a far wall) lie on many oblique planes
  // through both, but face the camera.
  std::vector<Eigen::Vector3d> pts, normals;
  const int s = o.stride_px;
  auto point = [&](int x, int y, Eigen::Vector3d& p) {
    if (x < 0 || y < 0 || x >= frame.depth_m.cols || y >= frame.depth_m.rows) return false;
    const float z = frame.depth_m.at<float>(y, x);
    if (!(z > 0 && z < o.max_depth_m)) return false;
    p = frame.camera.back_project(x, y, z);
    return true;
  };
  const double cos_tilt = std::cos(o.max_tilt_deg * M_PI / 180.0);
  const Eigen::Vector3d up(0, -1, 0);  // the camera's up direction (image rows grow downward)
  const std::size_t cap = static_cast<std::size_t>((frame.depth_m.rows / s + 1) * (frame.depth_m.cols / s + 1));
  pts.reserve(cap);
  normals.reserve(cap);
  for (int y = s / 2; y < frame.depth_m.rows; y += s)
    for (int x = s / 2; x < frame.depth_m.cols; x += s) {
      Eigen::Vector3d p, l, r, t, b;
      if (!point(x, y, p) || !point(x - s, y, l) || !point(x + s, y, r) || !point(x, y - s, t) || !point(x, y + s, b))
        continue;
      Eigen::Vector3d nn = (r - l).cross(b - t);
      if (nn.norm() < 1e-12) continue;
      nn.normalize();
      if (nn.dot(up) < 0) nn = -nn;
      pts.push_back(p);
      normals.push_back(nn);
    }
  if (pts.size() < 3) return std::nullopt;
  const int n = static_cast<int>(pts.size());
  const double cos_normal = std::cos(25.0 * M_PI / 180.0);  // local normal against the plane's: depth noise
  // Hypotheses from three points that face up (their local normal within max_tilt_deg of up), scored on a fixed
  // subsample (every k-th point), the winner refined by least squares on every inlier.
  geometry::PlaneRansacHooks hooks;
  for (int i = 0; i < n; ++i)
    if (normals[static_cast<std::size_t>(i)].dot(up) > cos_tilt) hooks.candidates.push_back(i);
  if (hooks.candidates.size() < 3) return std::nullopt;
  hooks.accept = [&](geometry::Plane& h) {
    if (h.offset < 0) h.normal = -h.normal, h.offset = -h.offset;  // height of the camera (the origin) is > 0
    return h.normal.dot(up) >= cos_tilt;  // near-horizontal, and the camera above it
  };
  hooks.inlier = [&](int i, const geometry::Plane& h) {
    const std::size_t k = static_cast<std::size_t>(i);
    return std::abs(h.distance(pts[k])) < o.inlier_m && std::abs(h.normal.dot(normals[k])) > cos_normal;
  };
  geometry::PlaneRansacOptions ransac;
  ransac.inlier_m = o.inlier_m;
  ransac.iterations = o.iterations;
  ransac.seed = o.seed;
  ransac.max_scored_points = 3000;
  ransac.refinements = 1;
  const auto fit = geometry::fit_plane_ransac(pts, ransac, hooks);
  if (!fit) return std::nullopt;
  const int in = fit->hypothesis_inliers;
  if (in < 3 || static_cast<double>(in) < o.min_inlier_fraction * n) return std::nullopt;
  SupportPlane p;
  p.normal = fit->plane.normal;
  p.offset = fit->plane.offset;
  p.inliers = in;
  if (!(p.offset > 0) || p.normal.dot(up) < cos_tilt) return std::nullopt;
  return p;
}

cv::Mat support_plane_mask(const core::RgbdFrame& frame, const SupportPlane& plane, double margin_m,
                           const cv::Mat& within) {
  frame.validate("support_plane_mask");
  if (!within.empty() && (within.type() != CV_8U || within.size() != frame.depth_m.size()))
    throw Error("support_plane_mask", "within must be CV_8U of the frame's size");
  cv::Mat out = cv::Mat::zeros(frame.depth_m.size(), CV_8U);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (!within.empty() && !within.at<uchar>(y, x)) continue;
      const float z = frame.depth_m.at<float>(y, x);
      if (z > 0 && plane.height(frame.camera.back_project(x, y, z)) < margin_m) out.at<uchar>(y, x) = 255;
    }
  return out;
}

std::vector<GraspPoint> find_grasp_points(const core::RgbdFrame& frame, const cv::Mat& skin, const cv::Mat& garment,
                                          int min_pixels, int touch_px) {
  frame.validate("find_grasp_points");
  if (skin.type() != CV_8U || skin.size() != frame.depth_m.size() || garment.type() != CV_8U ||
      garment.size() != frame.depth_m.size())
    throw Error("find_grasp_points", "skin and garment masks must be CV_8U of the frame's size");
  std::vector<GraspPoint> out;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(skin != 0, labels, stats, centroids, 8, CV_32S);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * touch_px + 1, 2 * touch_px + 1));
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < min_pixels) continue;
    // Only the region's bounding box grown by touch_px can touch it.
    const cv::Rect box = cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT) - touch_px, stats.at<int>(i, cv::CC_STAT_TOP) - touch_px,
                                  stats.at<int>(i, cv::CC_STAT_WIDTH) + 2 * touch_px,
                                  stats.at<int>(i, cv::CC_STAT_HEIGHT) + 2 * touch_px) &
                         cv::Rect(0, 0, skin.cols, skin.rows);
    cv::Mat near;
    cv::dilate(labels(box) == i, near, kernel);
    std::vector<double> xs, ys, zs;
    Eigen::Vector2d pix = Eigen::Vector2d::Zero();
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x) {
        const int gx = box.x + x, gy = box.y + y;
        const float z = frame.depth_m.at<float>(gy, gx);
        if (!near.at<uchar>(y, x) || !garment.at<uchar>(gy, gx) || !(z > 0)) continue;
        const Eigen::Vector3d p = frame.camera.back_project(gx, gy, z);
        xs.push_back(p.x()), ys.push_back(p.y()), zs.push_back(p.z());
        pix += Eigen::Vector2d(gx, gy);
      }
    if (xs.size() < 5) continue;
    GraspPoint g;
    g.contact_pixels = static_cast<int>(xs.size());
    g.pixel = pix / static_cast<double>(xs.size());
    g.point_m =
        Eigen::Vector3d(geometry::median_in_place(xs), geometry::median_in_place(ys), geometry::median_in_place(zs));
    g.skin_pixels = stats.at<int>(i, cv::CC_STAT_AREA);
    out.push_back(g);
  }
  std::sort(out.begin(), out.end(), [](const GraspPoint& a, const GraspPoint& b) { return a.pixel.x() < b.pixel.x(); });
  return out;
}

}  // namespace clothsense::tracking
