#include "clothsense/features/hausdorff_distance.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

EdgePoints edge_points(const cv::Mat& edges) {
  if (edges.empty()) return {};
  if (edges.type() != CV_8UC1)
    throw Error("edge_points", "expected an 8-bit single-channel edge map, got type " + std::to_string(edges.type()));
  EdgePoints points;
  points.reserve(static_cast<std::size_t>(cv::countNonZero(edges)));
  for (int y = 0; y < edges.rows; ++y) {
    const std::uint8_t* row = edges.ptr<std::uint8_t>(y);
    for (int x = 0; x < edges.cols; ++x)
      if (row[x] != 0) points.emplace_back(x, y);
  }
  return points;
}

cv::Rect bounding_box(const EdgePoints& points) {
  if (points.empty()) return {};
  int x0 = points[0].x, x1 = points[0].x, y0 = points[0].y, y1 = points[0].y;
  for (const cv::Point& p : points) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

cv::Mat distance_map(const EdgePoints& points, const cv::Rect& window) {
  if (points.empty()) throw Error("distance_map", "no points");
  if (window.width <= 0 || window.height <= 0) throw Error("distance_map", "empty window");
  // distanceTransform measures the distance to the nearest zero pixel: the points are the zeros.
  cv::Mat src(window.size(), CV_8UC1, cv::Scalar(255));
  for (const cv::Point& p : points) {
    const cv::Point q = p - window.tl();
    if (q.x < 0 || q.y < 0 || q.x >= window.width || q.y >= window.height)
      throw Error("distance_map", "point (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                                      ") outside the window");
    src.at<std::uint8_t>(q.y, q.x) = 0;
  }
  cv::Mat dist;
  // Exact Euclidean distance transform [Felzenszwalb04] (DIST_L2 + DIST_MASK_PRECISE).
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}

double directed_hausdorff(const EdgePoints& a, const cv::Mat& distance_map_b, cv::Point window_tl) {
  if (distance_map_b.type() != CV_32FC1) throw Error("directed_hausdorff", "distance map must be CV_32F");
  // h(A, B) = max_{a in A} D_B(a), D_B the distance map of B.
  float h = 0.f;
  const int cols = distance_map_b.cols, rows = distance_map_b.rows;
  for (const cv::Point& p : a) {
    const int x = p.x - window_tl.x, y = p.y - window_tl.y;
    if (x < 0 || y < 0 || x >= cols || y >= rows)
      throw Error("directed_hausdorff", "point (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                                            ") outside the distance map");
    h = std::max(h, distance_map_b.ptr<float>(y)[x]);
  }
  return h;
}

double hausdorff_distance(const EdgePoints& a, const EdgePoints& b) {
  if (a.empty() && b.empty()) return 0.0;
  if (a.empty() || b.empty()) return kInfiniteDistance;
  // Distance maps over the bounding box of A ∪ B are exact at every point of A and B: the
  // transform of a set is min over its points, whatever window it is evaluated on.
  const cv::Rect window = bounding_box(a) | bounding_box(b);
  const double h_ab = directed_hausdorff(a, distance_map(b, window), window.tl());
  const double h_ba = directed_hausdorff(b, distance_map(a, window), window.tl());
  return std::max(h_ab, h_ba);  // H(A, B) = max(h(A, B), h(B, A))
}

double hausdorff_distance_brute_force(const EdgePoints& a, const EdgePoints& b) {
  if (a.empty() && b.empty()) return 0.0;
  if (a.empty() || b.empty()) return kInfiniteDistance;
  auto directed = [](const EdgePoints& from, const EdgePoints& to) {
    long long worst = 0;
    for (const cv::Point& p : from) {
      long long best = -1;
      for (const cv::Point& q : to) {
        const long long dx = p.x - q.x, dy = p.y - q.y, d2 = dx * dx + dy * dy;
        if (best < 0 || d2 < best) best = d2;
      }
      worst = std::max(worst, best);
    }
    return std::sqrt(static_cast<double>(worst));
  };
  return std::max(directed(a, b), directed(b, a));
}

}  // namespace clothsense::features
