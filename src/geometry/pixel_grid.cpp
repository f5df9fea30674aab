#include "clothsense/geometry/pixel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "clothsense/core/error.hpp"

namespace clothsense::geometry {
namespace {

// Pixels of a back-projected point and of its projection differ by float rounding only (~1e-4 px).
constexpr double kRoundingPx = 0.01;

// The squared distance as nanoflann's L2_Simple_Adaptor computes it (query minus point, summed in
// x, y, z order), so that the radius test "d2 < r^2" selects the same points as KdTree3.
inline float squared_distance(const Eigen::Vector3f& q, const Eigen::Vector3f& p) {
  float result = 0.0f;
  for (int d = 0; d < 3; ++d) {
    const float diff = q[d] - p[d];
    result += diff * diff;
  }
  return result;
}

}  // namespace

PixelGrid::PixelGrid(std::vector<Eigen::Vector3f> points, const std::vector<cv::Point>& pixels,
                     const core::Camera& camera, int pixel_stride)
    : points_(std::move(points)), stride_(pixel_stride) {
  if (pixels.size() != points_.size()) {
    throw Error("PixelGrid", std::to_string(pixels.size()) + " pixels for " + std::to_string(points_.size()) + " points");
  }
  if (pixel_stride < 1) throw Error("PixelGrid", "pixel_stride must be >= 1, got " + std::to_string(pixel_stride));
  if (auto err = camera.validate()) throw Error("PixelGrid", *err);
  if (points_.empty()) return;
  double z_min = HUGE_VAL, tx = 0.0, ty = 0.0;
  cv::Point lo(pixels[0].x / stride_, pixels[0].y / stride_), hi = lo;
  cell_of_.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3f& p = points_[i];
    if (!p.allFinite() || !(p.z() > 0.0f)) throw Error("PixelGrid", "point " + std::to_string(i) + " is not finite with z > 0");
    z_min = std::min(z_min, static_cast<double>(p.z()));
    tx = std::max(tx, std::fabs(static_cast<double>(p.x()) / p.z()));
    ty = std::max(ty, std::fabs(static_cast<double>(p.y()) / p.z()));
    cell_of_[i] = cv::Point(pixels[i].x / stride_, pixels[i].y / stride_);
    lo = cv::Point(std::min(lo.x, cell_of_[i].x), std::min(lo.y, cell_of_[i].y));
    hi = cv::Point(std::max(hi.x, cell_of_[i].x), std::max(hi.y, cell_of_[i].y));
  }
  px_per_m_x_ = camera.fx * std::sqrt(1.0 + tx * tx) / z_min;
  px_per_m_y_ = camera.fy * std::sqrt(1.0 + ty * ty) / z_min;
  px_per_m_disc_ = std::max(camera.fx, camera.fy) * std::sqrt(1.0 + tx * tx + ty * ty) / z_min;
  on_lattice_ = true;  // every pixel at the same offset within its cell: cells |dc| apart are stride |dc| pixels apart
  for (const cv::Point& p : pixels) {
    on_lattice_ = on_lattice_ && p.x % stride_ == pixels[0].x % stride_ && p.y % stride_ == pixels[0].y % stride_;
  }
  cols_ = hi.x - lo.x + 1;
  rows_ = hi.y - lo.y + 1;
  grid_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), -1);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    cell_of_[i] -= lo;
    std::int32_t& g = grid_[static_cast<std::size_t>(cell_of_[i].y) * static_cast<std::size_t>(cols_) +
                            static_cast<std::size_t>(cell_of_[i].x)];
    if (g >= 0) throw Error("PixelGrid", "points " + std::to_string(g) + " and " + std::to_string(i) + " share a grid cell");
    g = static_cast<std::int32_t>(i);
  }
}

cv::Point PixelGrid::window_cells(float distance_m) const {
  // |du| <= px_per_m d + 1 pixels, i.e. that many pixels over the stride in cells.
  const auto cells = [&](double px_per_m) {
    const double c = std::ceil((px_per_m * static_cast<double>(distance_m) + 1.0) / stride_);
    return static_cast<int>(std::min(c, static_cast<double>(std::max(cols_, rows_))));
  };
  return {cells(px_per_m_x_), cells(px_per_m_y_)};
}

double PixelGrid::reach_px(float distance_m) const {
  return px_per_m_disc_ * static_cast<double>(distance_m) + kRoundingPx;
}

int PixelGrid::gap_px(int dc) const {
  const int a = std::abs(dc);
  return on_lattice_ ? stride_ * a : std::max(0, stride_ * a - (stride_ - 1));
}

template <typename Visit>
void PixelGrid::visit_row(cv::Point c, int y, int x0, int x1, cv::Point skip, Visit& visit) const {
  const std::int32_t* row = grid_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols_);
  const bool inner_row = std::abs(y - c.y) <= skip.y;
  for (int x = x0; x <= x1; ++x) {
    if (inner_row && std::abs(x - c.x) <= skip.x) {  // the inner window, visited before: jump over it
      x = c.x + skip.x;
      continue;
    }
    if (row[x] >= 0) visit(static_cast<std::uint32_t>(row[x]));
  }
}

template <typename Visit>
void PixelGrid::visit_disc(std::uint32_t i, double reach, cv::Point skip, Visit&& visit) const {
  const cv::Point c = cell_of_[i];
  int hy = 0;
  while (hy < rows_ && gap_px(hy + 1) <= reach) ++hy;
  const int y0 = std::max(0, c.y - hy), y1 = std::min(rows_ - 1, c.y + hy);
  for (int y = y0; y <= y1; ++y) {
    const double gy = gap_px(y - c.y);
    const double left = reach * reach - gy * gy;
    int hx = 0;  // the widest |dx| whose gap fits what is left
    while (hx < cols_ && static_cast<double>(gap_px(hx + 1)) * gap_px(hx + 1) <= left) ++hx;
    const int x0 = std::max(0, c.x - hx), x1 = std::min(cols_ - 1, c.x + hx);
    visit_row(c, y, x0, x1, skip, visit);
  }
}

template <typename Visit>
void PixelGrid::visit_window(std::uint32_t i, cv::Point half, cv::Point skip, Visit&& visit) const {
  const cv::Point c = cell_of_[i];
  const int x0 = std::max(0, c.x - half.x), x1 = std::min(cols_ - 1, c.x + half.x);
  const int y0 = std::max(0, c.y - half.y), y1 = std::min(rows_ - 1, c.y + half.y);
  for (int y = y0; y <= y1; ++y) visit_row(c, y, x0, x1, skip, visit);
}

std::size_t PixelGrid::radius_append(std::uint32_t i, float radius_m, std::vector<std::uint32_t>& indices,
                                     std::vector<float>& squared_distances_m2) const {
  if (i >= points_.size() || !(radius_m >= 0.0f)) return 0;
  const float r2 = radius_m * radius_m;
  const Eigen::Vector3f q = points_[i];
  const std::size_t before = indices.size();
  visit_disc(i, reach_px(radius_m), cv::Point(-1, -1), [&](std::uint32_t j) {
    const float d2 = squared_distance(q, points_[j]);
    if (d2 < r2) {
      indices.push_back(j);
      squared_distances_m2.push_back(d2);
    }
  });
  return indices.size() - before;
}

namespace {

void sorted_into(std::vector<std::pair<float, std::uint32_t>>& found, std::size_t count, Neighbours& out) {
  count = std::min(count, found.size());
  std::partial_sort(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(count), found.end());
  out.indices.resize(count);
  out.squared_distances_m2.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    out.squared_distances_m2[k] = found[k].first;
    out.indices[k] = found[k].second;
  }
}

}  // namespace

std::size_t PixelGrid::radius(std::uint32_t i, float radius_m, Neighbours& out, std::size_t max_count) const {
  out.clear();
  thread_local std::vector<std::uint32_t> idx;
  thread_local std::vector<float> d2;
  thread_local std::vector<std::pair<float, std::uint32_t>> found;
  idx.clear();
  d2.clear();
  found.clear();
  radius_append(i, radius_m, idx, d2);
  for (std::size_t k = 0; k < idx.size(); ++k) found.emplace_back(d2[k], idx[k]);
  sorted_into(found, max_count > 0 ? max_count : found.size(), out);
  return out.size();
}

namespace {

// The k smallest (squared distance, index) pairs offered, ascending: the first k of a sort of all of them, kept by
// insertion (k is about 10, the candidates a few dozen).
class NearestK {
 public:
  NearestK(std::vector<std::pair<float, std::uint32_t>>& best, std::size_t k) : best_(best), k_(k) { best_.clear(); }
  void offer(float d2, std::uint32_t j) {
    const std::pair<float, std::uint32_t> c(d2, j);
    if (full()) {
      if (!(c < best_.back())) return;
      best_.pop_back();
    }
    std::size_t at = best_.size();
    best_.push_back(c);
    for (; at > 0 && c < best_[at - 1]; --at) best_[at] = best_[at - 1];
    best_[at] = c;
  }
  bool full() const { return best_.size() == k_; }
  float last_d2() const { return best_.back().first; }

 private:
  std::vector<std::pair<float, std::uint32_t>>& best_;
  std::size_t k_;
};

}  // namespace

std::size_t PixelGrid::knn(std::uint32_t i, std::size_t k, Neighbours& out) const {
  out.clear();
  if (i >= points_.size() || k == 0) return 0;
  k = std::min(k, points_.size());
  thread_local std::vector<std::pair<float, std::uint32_t>> best;
  NearestK nearest(best, k);
  const Eigen::Vector3f q = points_[i];
  const auto offer = [&](std::uint32_t j) { nearest.offer(squared_distance(q, points_[j]), j); };
  // Start with a window of about k cells, then grow it by rings until it holds every point as near
  // as the k-th.
  const int start = std::max(1, static_cast<int>(std::ceil(0.5 * std::sqrt(static_cast<double>(k)))));
  cv::Point half(start, start), visited(-1, -1);
  for (;;) {
    visit_window(i, half, visited, offer);
    visited = half;
    const bool whole = half.x >= cols_ && half.y >= rows_;
    if (whole) break;
    if (nearest.full()) {
      // Every point at most as far as the k-th lies in the disc of its distance: add the disc's
      // cells outside the window.
      const double reach = reach_px(std::sqrt(nearest.last_d2()) * (1.0f + 1e-6f));
      if (gap_px(half.x + 1) <= reach || gap_px(half.y + 1) <= reach) visit_disc(i, reach, half, offer);
      break;
    }
    half = cv::Point(std::min(2 * half.x, cols_), std::min(2 * half.y, rows_));
  }
  out.indices.resize(best.size());
  out.squared_distances_m2.resize(best.size());
  for (std::size_t m = 0; m < best.size(); ++m) {
    out.squared_distances_m2[m] = best[m].first;
    out.indices[m] = best[m].second;
  }
  return out.size();
}

}  // namespace clothsense::geometry
