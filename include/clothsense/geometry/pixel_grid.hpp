#pragma once
/// \file pixel_grid.hpp
/// Exact nearest-neighbour and radius queries on an organised cloud (points back-projected from the
/// pixels of one camera image) through the pixel grid instead of a kd-tree.
///
/// Why it is exact: a point P = (X, Y, Z) projects to u = fx X / Z + cx, and |du/dP| =
/// fx / Z sqrt(1 + (X / Z)^2). Along the segment between two points of the cloud Z >= z_min and
/// |X / Z| <= t_max (the image of a segment is a segment), so points closer than d in 3-D lie within
/// fx sqrt(1 + t_max^2) / z_min d + 1 pixels of each other in x, and likewise in y; jointly
/// |(du, dv)| <= max(fx, fy) sqrt(1 + tx_max^2 + ty_max^2) / z_min d (+ 0.01 px for the rounding
/// of the back-projection). A query scans the cells of that disc.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/geometry/kdtree.hpp"

namespace clothsense::geometry {

class PixelGrid {
 public:
  /// points[i] is back-projected from pixels[i] of `camera` (core::back_project's rule, z > 0).
  /// Pixels lie on a lattice of `pixel_stride` (every pixel_stride-th column and row, or any subset
  /// of them): one point per cell (x / pixel_stride, y / pixel_stride). Throws clothsense::Error on
  /// unequal sizes, a non-finite point or z <= 0, a stride < 1, or two points in one cell.
  PixelGrid(std::vector<Eigen::Vector3f> points, const std::vector<cv::Point>& pixels, const core::Camera& camera,
            int pixel_stride = 1);

  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }

  /// The min(k, size()) nearest points to point i (itself included), ascending by squared distance,
  /// ties by index. The same set as KdTree3::knn up to the order of equal distances.
  std::size_t knn(std::uint32_t i, std::size_t k, Neighbours& out) const;

  /// Every point with squared distance to point i below radius_m^2 (computed as KdTree3 computes it,
  /// so the same set), ascending by (squared distance, index); at most max_count of them when > 0.
  std::size_t radius(std::uint32_t i, float radius_m, Neighbours& out, std::size_t max_count = 0) const;

  /// The same set appended unsorted (grid order: row-major in the window); returns the count appended.
  std::size_t radius_append(std::uint32_t i, float radius_m, std::vector<std::uint32_t>& indices,
                            std::vector<float>& squared_distances_m2) const;

 private:
  /// Half-widths in cells of the window that holds every point within distance_m of any point.
  cv::Point window_cells(float distance_m) const;
  /// Pixels a point within distance_m of a point may be from it, and the least pixel distance of cells dc apart.
  double reach_px(float distance_m) const;
  int gap_px(int dc) const;
  /// Visits the points of the cells within `reach` pixels of point i's cell, less those within `skip`.
  template <typename Visit>
  void visit_disc(std::uint32_t i, double reach, cv::Point skip, Visit&& visit) const;
  /// Visits the points of the cells x0..x1 of row y, less those within `skip` of cell c.
  template <typename Visit>
  void visit_row(cv::Point c, int y, int x0, int x1, cv::Point skip, Visit& visit) const;
  /// Visits the points of the cells within `half` of point i's cell, less those within `skip`.
  template <typename Visit>
  void visit_window(std::uint32_t i, cv::Point half, cv::Point skip, Visit&& visit) const;

  std::vector<Eigen::Vector3f> points_;
  std::vector<cv::Point> cell_of_;   ///< grid cell of each point, origin at the top-left cell
  std::vector<std::int32_t> grid_;   ///< cols_ x rows_, point index or -1
  int cols_ = 0, rows_ = 0, stride_ = 1;
  double px_per_m_x_ = 0.0, px_per_m_y_ = 0.0;  ///< fx sqrt(1 + t_max^2) / z_min, and in y
  /// Bound on |(du, dv)| per metre: max(fx, fy) sqrt(1 + tx_max^2 + ty_max^2) / z_min (the norm of
  /// the projection's Jacobian [[1, 0, -X/Z], [0, 1, -Y/Z]] f / Z is at most that).
  double px_per_m_disc_ = 0.0;
  bool on_lattice_ = true;
};

}  // namespace clothsense::geometry
