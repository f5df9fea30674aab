#include "clothsense/geometry/plane_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::geometry {

namespace {
/// The scatter of the n points point(0) .. point(n - 1) (Eigen::Vector3d each), summed in order: the six distinct
/// entries of the symmetric sum, each the sum of the same products d_i d_j as that of d dᵀ.
template <class Point>
Scatter scatter_of_points(std::size_t n, const Point& point) {
  if (n == 0) throw Error("scatter_of", "no points");
  Scatter s;
  for (std::size_t k = 0; k < n; ++k) s.centroid += point(k);
  s.centroid /= static_cast<double>(n);
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = point(k) - s.centroid;
    xx += d.x() * d.x();
    xy += d.x() * d.y();
    xz += d.x() * d.z();
    yy += d.y() * d.y();
    yz += d.y() * d.z();
    zz += d.z() * d.z();
  }
  s.S << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return s;
}
}  // namespace

Scatter scatter_of(const std::vector<Eigen::Vector3d>& points) {
  return scatter_of_points(points.size(), [&](std::size_t k) { return points[k]; });
}

Scatter scatter_of(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& indices) {
  return scatter_of_points(indices.size(), [&](std::size_t k) { return points[indices[k]].cast<double>(); });
}

PrincipalAxes principal_axes(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) throw Error("principal_axes", "no points");
  const Scatter s = scatter_of(points);
  PrincipalAxes a;
  a.centroid = s.centroid;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s.S);
  a.axes = es.eigenvectors();
  a.eigenvalues = es.eigenvalues();
  return a;
}

Plane least_squares_plane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) throw Error("least_squares_plane", "needs at least 3 points");
  const PrincipalAxes a = principal_axes(points);
  Plane p;
  p.normal = a.axes.col(0).normalized();
  p.offset = -p.normal.dot(a.centroid);
  return p;
}

std::optional<std::string> PlaneRansacOptions::validate() const {
  if (!(inlier_m > 0)) return "inlier_m must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (score_stride < 1) return "score_stride must be >= 1";
  if (max_scored_points < 0) return "max_scored_points must be >= 0";
  if (refinements < 0) return "refinements must be >= 0";
  return std::nullopt;
}

namespace {
// The indices of the points supporting `plane`.
std::vector<int> inliers_of(const std::vector<Eigen::Vector3d>& points, const Plane& plane,
                            const std::function<bool(int, const Plane&)>& inlier) {
  std::vector<int> in;
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (inlier(i, plane)) in.push_back(i);
  return in;
}

// The best hypothesis and its score; nullopt when none was accepted.
std::optional<std::pair<Plane, int>> best_hypothesis(const std::vector<Eigen::Vector3d>& points,
                                                     const PlaneRansacOptions& o, const PlaneRansacHooks& hooks,
                                                     const std::function<bool(int, const Plane&)>& inlier) {
  const int n = static_cast<int>(points.size());
  const int m = hooks.candidates.empty() ? n : static_cast<int>(hooks.candidates.size());
  for (int c : hooks.candidates)
    if (c < 0 || c >= n) throw Error("fit_plane_ransac", "candidate index out of range");
  core::Rng rng(o.seed);
  auto draw = [&]() -> const Eigen::Vector3d& {
    const int k = rng.uniform_int(0, m - 1);
    return points[static_cast<std::size_t>(hooks.candidates.empty() ? k
                                                                    : hooks.candidates[static_cast<std::size_t>(k)])];
  };
  const int stride = o.max_scored_points > 0 ? std::max(o.score_stride, n / o.max_scored_points) : o.score_stride;
  std::optional<std::pair<Plane, int>> best;
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3d& a = draw();
    const Eigen::Vector3d& b = draw();
    const Eigen::Vector3d& c = draw();
    Plane h;
    h.normal = (b - a).cross(c - a);
    if (h.normal.norm() < 1e-9) continue;
    h.normal.normalize();
    h.offset = -h.normal.dot(a);
    if (hooks.accept && !hooks.accept(h)) continue;
    int count = 0;
    for (int i = 0; i < n; i += stride)
      if (inlier(i, h)) ++count;
    if (!best || count > best->second) best = std::make_pair(h, count);
  }
  return best;
}
}  // namespace

std::optional<PlaneRansacFit> fit_plane_ransac(const std::vector<Eigen::Vector3d>& points,
                                               const PlaneRansacOptions& options, const PlaneRansacHooks& hooks) {
  if (auto e = options.validate()) throw Error("PlaneRansacOptions", *e);
  if (points.size() < 3) return std::nullopt;
  const std::function<bool(int, const Plane&)> inlier =
      hooks.inlier ? hooks.inlier : [&](int i, const Plane& p) {
        return std::abs(p.distance(points[static_cast<std::size_t>(i)])) < options.inlier_m;
      };
  const auto best = best_hypothesis(points, options, hooks, inlier);
  if (!best) return std::nullopt;
  PlaneRansacFit fit;
  fit.hypothesis = fit.plane = best->first;
  fit.score = best->second;
  fit.hypothesis_inliers = static_cast<int>(inliers_of(points, fit.hypothesis, inlier).size());
  for (int round = 0; round < options.refinements; ++round) {
    const std::vector<int> in = inliers_of(points, fit.plane, inlier);
    if (in.size() < 3) break;
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(in.size());
    for (int i : in) pts.push_back(points[static_cast<std::size_t>(i)]);
    Plane p = least_squares_plane(pts);
    if (p.normal.dot(fit.plane.normal) < 0) p.normal = -p.normal, p.offset = -p.offset;
    fit.plane = p;
  }
  fit.inliers = static_cast<int>(inliers_of(points, fit.plane, inlier).size());
  return fit;
}

std::optional<PlaneRansacFit> fit_depth_plane(const cv::Mat& depth_m, const core::Camera& camera, int stride_px,
                                              const PlaneRansacOptions& options, int* points) {
  std::vector<Eigen::Vector3d> pts;
  for (int y = 0; y < depth_m.rows; y += stride_px)
    for (int x = 0; x < depth_m.cols; x += stride_px) {
      const float z = depth_m.at<float>(y, x);
      if (z > 0) pts.push_back(camera.back_project(x, y, z));
    }
  if (points) *points = static_cast<int>(pts.size());
  if (pts.size() < 3) return std::nullopt;
  auto fit = fit_plane_ransac(pts, options);
  if (fit && fit->plane.offset < 0) fit->plane.normal = -fit->plane.normal, fit->plane.offset = -fit->plane.offset;
  return fit;
}

}  // namespace clothsense::geometry
