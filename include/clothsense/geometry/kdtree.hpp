#pragma once
/// \file kdtree.hpp
/// A 3-D kd-tree over a point set for k-nearest-neighbour and radius queries (nanoflann inside,
/// hidden from the public API).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace clothsense::geometry {

/// Neighbours of one query: indices into the tree's points and squared distances [m^2], ascending.
struct Neighbours {
  std::vector<std::uint32_t> indices;
  std::vector<float> squared_distances_m2;

  std::size_t size() const { return indices.size(); }
  void clear() {
    indices.clear();
    squared_distances_m2.clear();
  }
};

/// Exact kd-tree over a copy of the points. Queries are const and safe to run from several threads.
class KdTree3 {
 public:
  /// Builds the tree. Throws clothsense::Error if a point is not finite. An empty set is allowed
  /// (every query then returns no neighbour).
  explicit KdTree3(std::vector<Eigen::Vector3f> points);
  ~KdTree3();
  KdTree3(KdTree3&&) noexcept;
  KdTree3& operator=(KdTree3&&) noexcept;
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;

  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }

  /// The min(k, size()) nearest points to `query` (the query point itself included when it is in
  /// the set), sorted by distance. Returns the count found.
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, Neighbours& out) const;

  /// Every point closer than `radius_m` to `query` (distance < radius), sorted by distance; at most
  /// `max_count` nearest of them when max_count > 0. Returns the count found. `sorted` = false
  /// skips the sort when max_count == 0 (the order is then the tree's, deterministic but unspecified).
  std::size_t radius(const Eigen::Vector3f& query, float radius_m, Neighbours& out,
                     std::size_t max_count = 0, bool sorted = true) const;

  /// Appends every point closer than `radius_m` to `query` to the two vectors, unsorted (the
  /// tree's order, deterministic); returns the count appended. For callers that pack many
  /// neighbourhoods into one array.
  std::size_t radius_append(const Eigen::Vector3f& query, float radius_m, std::vector<std::uint32_t>& indices,
                            std::vector<float>& squared_distances_m2) const;

 private:
  struct Impl;
  std::vector<Eigen::Vector3f> points_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clothsense::geometry
