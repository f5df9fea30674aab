#include "clothsense/geometry/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <utility>
#include <cmath>
#include <limits>

#include "clothsense/core/error.hpp"
#include "clothsense/geometry/plane_fit.hpp"

namespace clothsense::geometry {

std::optional<std::string> NormalOptions::validate() const {
  if (radius_m < 0.0 || !std::isfinite(radius_m)) return "radius_m must be >= 0, got " + std::to_string(radius_m);
  if (radius_m == 0.0 && k < 3) return "k must be >= 3, got " + std::to_string(k);
  if (max_neighbours < 0) return "max_neighbours must be >= 0, got " + std::to_string(max_neighbours);
  if (min_neighbours < 3) return "min_neighbours must be >= 3, got " + std::to_string(min_neighbours);
  if (!viewpoint_m.allFinite()) return "viewpoint_m must be finite";
  return std::nullopt;
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void gather(const KdTree3& tree, const Eigen::Vector3f& query, const NormalOptions& o, Neighbours& nb) {
  if (o.radius_m > 0.0) {
    tree.radius(query, static_cast<float>(o.radius_m), nb, static_cast<std::size_t>(o.max_neighbours));
  } else {
    tree.knn(query, static_cast<std::size_t>(o.k), nb);
  }
}

// PCA normal of a neighbourhood: the eigenvector of the smallest eigenvalue of
// C = 1/n sum (p_i - mean)(p_i - mean)^T, oriented so that n . (viewpoint - anchor) >= 0.
bool pca_normal(const std::vector<Eigen::Vector3f>& pts, const Neighbours& nb, const Eigen::Vector3f& anchor,
                const NormalOptions& o, Eigen::Vector3f& normal, float& curvature) {
  const std::size_t n = nb.size();
  if (n < static_cast<std::size_t>(o.min_neighbours) || n == 0) return false;
  const Eigen::Matrix3d cov = scatter_of(pts, nb.indices).S / static_cast<double>(n);
  // The closed-form 3 x 3 solver (computeDirect): fast for one neighbourhood per point.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double sum = ev.sum();
  if (!(sum > 0.0) || !(ev(1) > 1e-12 * sum)) return false;  // a point or a line: no plane
  Eigen::Vector3d nrm = es.eigenvectors().col(0);
  if (!nrm.allFinite() || nrm.norm() < 0.5) return false;
  nrm.normalize();
  if (nrm.dot((o.viewpoint_m - anchor).cast<double>()) < 0.0) nrm = -nrm;
  normal = nrm.cast<float>();
  curvature = static_cast<float>(std::max(0.0, ev(0)) / sum);
  return true;
}

// The normal of every point, its neighbourhood from gather_of(i, nb).
template <typename GatherOf>
Normals normals_of(const std::vector<Eigen::Vector3f>& pts, const NormalOptions& options, GatherOf&& gather_of) {
  Normals out;
  out.normals.assign(pts.size(), Eigen::Vector3f::Constant(kNaN));
  out.curvature.assign(pts.size(), kNaN);
  Neighbours nb;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    gather_of(static_cast<std::uint32_t>(i), nb);
    if (pca_normal(pts, nb, pts[i], options, out.normals[i], out.curvature[i])) {
      ++out.valid_count;
    } else {
      out.normals[i] = Eigen::Vector3f::Constant(kNaN);
      out.curvature[i] = kNaN;
    }
  }
  return out;
}

}  // namespace

Normals estimate_normals(const KdTree3& tree, const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  return normals_of(tree.points(), options,
                    [&](std::uint32_t i, Neighbours& nb) { gather(tree, tree.points()[i], options, nb); });
}

Normals estimate_normals(const PixelGrid& grid, const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  return normals_of(grid.points(), options, [&](std::uint32_t i, Neighbours& nb) {
    if (options.radius_m > 0.0) {
      grid.radius(i, static_cast<float>(options.radius_m), nb, static_cast<std::size_t>(options.max_neighbours));
    } else {
      grid.knn(i, static_cast<std::size_t>(options.k), nb);
    }
  });
}

std::optional<Eigen::Vector3f> estimate_normal_at(const std::vector<Eigen::Vector3f>& points,
                                                  const Eigen::Vector3f& query, const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  if (!query.allFinite()) throw Error("estimate_normal_at", "query point is not finite");
  // Brute force: every squared distance (as KdTree3 computes it), then the k nearest or those
  // within the radius, ascending by (distance, index).
  std::vector<std::pair<float, std::uint32_t>> all;
  all.reserve(points.size());
  const float r2 = static_cast<float>(options.radius_m * options.radius_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    float d2 = 0.0f;
    for (int d = 0; d < 3; ++d) {
      const float diff = query[d] - points[i][d];
      d2 += diff * diff;
    }
    if (options.radius_m == 0.0 || d2 < r2) all.emplace_back(d2, static_cast<std::uint32_t>(i));
  }
  std::size_t count = all.size();
  if (options.radius_m == 0.0) count = std::min(count, static_cast<std::size_t>(options.k));
  else if (options.max_neighbours > 0) count = std::min(count, static_cast<std::size_t>(options.max_neighbours));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(count), all.end());
  Neighbours nb;
  for (std::size_t k = 0; k < count; ++k) {
    nb.indices.push_back(all[k].second);
    nb.squared_distances_m2.push_back(all[k].first);
  }
  Eigen::Vector3f n;
  float c = 0.0f;
  if (!pca_normal(points, nb, query, options, n, c)) return std::nullopt;
  return n;
}

std::optional<Eigen::Vector3f> estimate_normal_at(const KdTree3& tree, const Eigen::Vector3f& query,
                                                  const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  if (!query.allFinite()) throw Error("estimate_normal_at", "query point is not finite");
  Neighbours nb;
  gather(tree, query, options, nb);
  Eigen::Vector3f n;
  float c = 0.0f;
  if (!pca_normal(tree.points(), nb, query, options, n, c)) return std::nullopt;
  return n;
}

}  // namespace clothsense::geometry
