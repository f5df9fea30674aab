#include "clothsense/geometry/kdtree.hpp"

#include <algorithm>
#include <nanoflann.hpp>
#include <string>
#include <utility>

#include "clothsense/core/error.hpp"

namespace clothsense::geometry {
namespace {

// nanoflann's dataset adaptor over a vector of points.
struct PointAdaptor {
  const std::vector<Eigen::Vector3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointAdaptor>,
                                                 PointAdaptor, 3, std::uint32_t>;

// A nanoflann result set that appends straight into caller-owned arrays.
struct AppendResultSet {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  float radius2;
  std::vector<std::uint32_t>* indices;
  std::vector<float>* d2;
  std::size_t start;
  void init() {}
  std::size_t size() const { return indices->size() - start; }
  bool full() const { return true; }
  bool addPoint(float dist, std::uint32_t index) {
    if (dist < radius2) {
      indices->push_back(index);
      d2->push_back(dist);
    }
    return true;
  }
  float worstDist() const { return radius2; }
};

}  // namespace

struct KdTree3::Impl {
  PointAdaptor adaptor;
  Tree tree;
  explicit Impl(const std::vector<Eigen::Vector3f>* points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    tree.buildIndex();
  }
};

KdTree3::KdTree3(std::vector<Eigen::Vector3f> points) : points_(std::move(points)) {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!points_[i].allFinite()) {
      throw Error("KdTree3", "point " + std::to_string(i) + " is not finite");
    }
  }
  if (!points_.empty()) impl_ = std::make_unique<Impl>(&points_);
}

KdTree3::~KdTree3() = default;

// The Impl points at points_; a moved vector keeps its buffer, and the adaptor holds a pointer to
// the vector object itself, so it is re-pointed after a move.
KdTree3::KdTree3(KdTree3&& other) noexcept : points_(std::move(other.points_)), impl_(std::move(other.impl_)) {
  if (impl_) impl_->adaptor.points = &points_;
}

KdTree3& KdTree3::operator=(KdTree3&& other) noexcept {
  points_ = std::move(other.points_);
  impl_ = std::move(other.impl_);
  if (impl_) impl_->adaptor.points = &points_;
  return *this;
}

std::size_t KdTree3::knn(const Eigen::Vector3f& query, std::size_t k, Neighbours& out) const {
  out.clear();
  if (!impl_ || k == 0) return 0;
  k = std::min(k, points_.size());
  out.indices.resize(k);
  out.squared_distances_m2.resize(k);
  const std::size_t found = impl_->tree.knnSearch(query.data(), k, out.indices.data(),
                                                  out.squared_distances_m2.data());
  out.indices.resize(found);
  out.squared_distances_m2.resize(found);
  return found;
}

std::size_t KdTree3::radius(const Eigen::Vector3f& query, float radius_m, Neighbours& out,
                            std::size_t max_count, bool sorted) const {
  out.clear();
  if (!impl_ || !(radius_m >= 0.0f)) return 0;
  thread_local std::vector<std::pair<std::uint32_t, float>> matches;
  matches.clear();
  nanoflann::SearchParams params;
  params.sorted = sorted || max_count > 0;
  impl_->tree.radiusSearch(query.data(), radius_m * radius_m, matches, params);
  std::size_t n = matches.size();
  if (max_count > 0) n = std::min(n, max_count);
  out.indices.resize(n);
  out.squared_distances_m2.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.indices[i] = matches[i].first;
    out.squared_distances_m2[i] = matches[i].second;
  }
  return n;
}

std::size_t KdTree3::radius_append(const Eigen::Vector3f& query, float radius_m, std::vector<std::uint32_t>& indices,
                                   std::vector<float>& squared_distances_m2) const {
  if (!impl_ || !(radius_m >= 0.0f)) return 0;
  AppendResultSet rs{radius_m * radius_m, &indices, &squared_distances_m2, indices.size()};
  impl_->tree.findNeighbors(rs, query.data(), nanoflann::SearchParams());
  return rs.size();
}

}  // namespace clothsense::geometry
