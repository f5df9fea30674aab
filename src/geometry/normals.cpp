#include "clothsense/geometry/normals.hpp"

#include <Eigen/Eigenvalues>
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
// `scratch` holds the neighbourhood's points (reused between calls).
bool pca_normal(const std::vector<Eigen::Vector3f>& pts, const Neighbours& nb, const Eigen::Vector3f& anchor,
                const NormalOptions& o, std::vector<Eigen::Vector3d>& scratch, Eigen::Vector3f& normal,
                float& curvature) {
  const std::size_t n = nb.size();
  if (n < static_cast<std::size_t>(o.min_neighbours) || n == 0) return false;
  scratch.clear();
  for (std::uint32_t i : nb.indices) scratch.push_back(pts[i].cast<double>());
  const Eigen::Matrix3d cov = scatter_of(scratch).S / static_cast<double>(n);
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

}  // namespace

Normals estimate_normals(const KdTree3& tree, const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  const auto& pts = tree.points();
  Normals out;
  out.normals.assign(pts.size(), Eigen::Vector3f::Constant(kNaN));
  out.curvature.assign(pts.size(), kNaN);
  Neighbours nb;
  std::vector<Eigen::Vector3d> scratch;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    gather(tree, pts[i], options, nb);
    if (pca_normal(pts, nb, pts[i], options, scratch, out.normals[i], out.curvature[i])) {
      ++out.valid_count;
    } else {
      out.normals[i] = Eigen::Vector3f::Constant(kNaN);
      out.curvature[i] = kNaN;
    }
  }
  return out;
}

std::optional<Eigen::Vector3f> estimate_normal_at(const KdTree3& tree, const Eigen::Vector3f& query,
                                                  const NormalOptions& options) {
  if (auto err = options.validate()) throw Error("NormalOptions", *err);
  if (!query.allFinite()) throw Error("estimate_normal_at", "query point is not finite");
  Neighbours nb;
  gather(tree, query, options, nb);
  Eigen::Vector3f n;
  float c = 0.0f;
  std::vector<Eigen::Vector3d> scratch;
  if (!pca_normal(tree.points(), nb, query, options, scratch, n, c)) return std::nullopt;
  return n;
}

}  // namespace clothsense::geometry
