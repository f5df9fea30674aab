#include "clothsense/groundtruth/true_surface.hpp"

#include <algorithm>
#include <cmath>

#include "clothsense/core/closest_point.hpp"
#include "clothsense/core/error.hpp"

namespace clothsense::groundtruth {

Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  return core::closest_barycentric<double>(p, a, b, c);
}

TrueSurface::TrueSurface(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<int, 3>> faces,
                         const std::string& where)
    : v(std::move(vertices)), f(std::move(faces)) {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(v.size());
  for (const auto& p : v) pts.push_back(p.cast<float>());
  faces_of.resize(v.size());
  for (int k = 0; k < static_cast<int>(f.size()); ++k)
    for (int e = 0; e < 3; ++e) {
      const auto a = static_cast<std::size_t>(f[static_cast<std::size_t>(k)][static_cast<std::size_t>(e)]);
      const auto b = static_cast<std::size_t>(f[static_cast<std::size_t>(k)][static_cast<std::size_t>((e + 1) % 3)]);
      if (a >= v.size() || b >= v.size()) throw Error(where, "face index out of range");
      faces_of[a].push_back(k);
      max_edge_m = std::max(max_edge_m, (v[a] - v[b]).norm());
    }
  tree = std::make_shared<const geometry::KdTree3>(std::move(pts));
}

// Exact: the nearest point q lies on some face F, and every vertex of F is within |p - q| + (longest edge) of p,
// where |p - q| is at most the distance to the nearest vertex; so only the faces of the vertices within that radius
// are examined.
SurfacePoint nearest_on_surface(const Eigen::Vector3d& p, const TrueSurface& truth) {
  SurfacePoint out{0, Eigen::Vector3d(1, 0, 0), p};
  if (truth.f.empty()) return out;
  geometry::Neighbours nb;
  if (truth.tree->knn(p.cast<float>(), 1, nb) == 0) return out;
  const double r = std::sqrt(static_cast<double>(nb.squared_distances_m2[0])) + truth.max_edge_m + 1e-4;  // float slack
  truth.tree->radius(p.cast<float>(), static_cast<float>(r), nb, 0, false);
  std::vector<int> faces;
  for (const auto i : nb.indices) faces.insert(faces.end(), truth.faces_of[i].begin(), truth.faces_of[i].end());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  double best = 1e300;
  for (const int k : faces) {
    const auto& t = truth.f[static_cast<std::size_t>(k)];
    const Eigen::Vector3d &a = truth.v[static_cast<std::size_t>(t[0])], &b = truth.v[static_cast<std::size_t>(t[1])],
                          &c = truth.v[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d beta = closest_barycentric(p, a, b, c);
    const Eigen::Vector3d q = beta[0] * a + beta[1] * b + beta[2] * c;
    const double d = (q - p).squaredNorm();
    if (d < best) {
      best = d;
      out = {k, beta, q};
    }
  }
  return out;
}

Eigen::Vector3d position(const SurfacePoint& a, const TrueSurface& s) {
  const auto& t = s.f[static_cast<std::size_t>(a.face)];
  return a.beta[0] * s.v[static_cast<std::size_t>(t[0])] + a.beta[1] * s.v[static_cast<std::size_t>(t[1])] +
         a.beta[2] * s.v[static_cast<std::size_t>(t[2])];
}

double surface_rms_m(const Eigen::Matrix3Xd& V, const TrueSurface& s) {
  if (V.cols() == 0 || s.f.empty()) return std::nan("");
  double se = 0;
  for (int i = 0; i < V.cols(); ++i) se += (nearest_on_surface(V.col(i), s).point - V.col(i)).squaredNorm();
  return std::sqrt(se / static_cast<double>(V.cols()));
}

}  // namespace clothsense::groundtruth
