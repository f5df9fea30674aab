#include "clothsense/tracking/boundary_targets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::tracking {

BoundaryContour extract_boundary(const cv::Mat& mask, const cv::Mat& depth_m, const core::Camera& camera,
                                 int step_px, int min_length_px) {
  if (mask.empty() || mask.type() != CV_8U) throw Error("extract_boundary", "mask must be CV_8U");
  if (depth_m.type() != CV_32F || depth_m.size() != mask.size())
    throw Error("extract_boundary", "depth must be CV_32F of the mask's size");
  if (step_px < 1) throw Error("extract_boundary", "step_px must be >= 1");
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat m = mask != 0;
  cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  BoundaryContour out;
  std::vector<float> window;
  int contour_id = 0;
  for (const auto& c : contours) {
    if (static_cast<int>(c.size()) < min_length_px) continue;
    for (std::size_t k = 0; k < c.size(); k += static_cast<std::size_t>(step_px)) {
      const cv::Point p = c[k];
      window.clear();
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int x = p.x + dx, y = p.y + dy;
          if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows || !m.at<uchar>(y, x)) continue;
          const float z = depth_m.at<float>(y, x);
          if (z > 0) window.push_back(z);
        }
      if (window.empty()) continue;
      std::nth_element(window.begin(), window.begin() + static_cast<long>(window.size() / 2), window.end());
      const double z = window[window.size() / 2];
      out.px.emplace_back(p.x, p.y);
      out.points_m.push_back(camera.back_project(p.x, p.y, z));
      out.contour.push_back(contour_id);
    }
    ++contour_id;
  }
  return out;
}

BoundaryContour contour_centroids(const BoundaryContour& contour, int groups) {
  BoundaryContour out;
  if (contour.size() == 0 || groups < 1) return out;
  // Contour runs [begin, end) of equal contour id.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < contour.size();) {
    std::size_t j = i;
    while (j < contour.size() && contour.contour[j] == contour.contour[i]) ++j;
    runs.emplace_back(i, j);
    i = j;
  }
  const double total = static_cast<double>(contour.size());
  for (const auto& [b, e] : runs) {
    const std::size_t len = e - b;
    const int g = std::max(1, static_cast<int>(std::lround(groups * static_cast<double>(len) / total)));
    for (int k = 0; k < g; ++k) {
      const std::size_t s = b + len * static_cast<std::size_t>(k) / static_cast<std::size_t>(g);
      const std::size_t t = b + len * static_cast<std::size_t>(k + 1) / static_cast<std::size_t>(g);
      if (t <= s) continue;
      Eigen::Vector2d px = Eigen::Vector2d::Zero();
      Eigen::Vector3d pm = Eigen::Vector3d::Zero();
      for (std::size_t i = s; i < t; ++i) {
        px += contour.px[i];
        pm += contour.points_m[i];
      }
      out.px.push_back(px / static_cast<double>(t - s));
      out.points_m.push_back(pm / static_cast<double>(t - s));
      out.contour.push_back(contour.contour[b]);
    }
  }
  return out;
}

std::vector<BoundaryPair> boundary_pairs(const Eigen::Matrix3Xd& V, const std::vector<int>& boundary_vertices,
                                         const BoundaryContour& G, const core::Camera& camera) {
  std::vector<BoundaryPair> pairs;
  if (boundary_vertices.empty() || G.size() == 0) return pairs;
  std::vector<Eigen::Vector2d> vpx;
  vpx.reserve(boundary_vertices.size());
  for (int i : boundary_vertices) vpx.push_back(V(2, i) > 0 ? camera.project(V.col(i)) : Eigen::Vector2d(1e9, 1e9));
  pairs.reserve(boundary_vertices.size() + G.size());
  // First sum of [Diss Eq. 5.15]: each boundary vertex v_i toward its nearest boundary point g_d(v_i).
  for (std::size_t a = 0; a < vpx.size(); ++a) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_g = 0;
    for (std::size_t g = 0; g < G.size(); ++g) {
      const double d = (G.px[g] - vpx[a]).squaredNorm();
      if (d < best) {
        best = d;
        best_g = g;
      }
    }
    pairs.push_back({boundary_vertices[a], G.points_m[best_g]});
  }
  // Second sum: each boundary point g_i pulls its nearest boundary vertex v_d(g_i).
  for (std::size_t g = 0; g < G.size(); ++g) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_a = 0;
    for (std::size_t a = 0; a < vpx.size(); ++a) {
      const double d = (G.px[g] - vpx[a]).squaredNorm();
      if (d < best) {
        best = d;
        best_a = a;
      }
    }
    pairs.push_back({boundary_vertices[best_a], G.points_m[g]});
  }
  return pairs;
}

}  // namespace clothsense::tracking
