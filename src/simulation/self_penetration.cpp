// Edge-triangle crossing counter for cloth meshes.

#include "clothsense/simulation/self_penetration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <Eigen/Geometry>

namespace clothsense::simulation {

namespace {

/// Möller–Trumbore: does the segment p→q cross the interior of triangle (a, b, c)?
bool segment_crosses(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  constexpr double kEps = 1e-6;  // relative: grazing contacts at the borders are not crossings
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;  // parallel
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u <= kEps || u >= 1 - kEps) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v <= kEps || u + v >= 1 - kEps) return false;
  const double t = inv * e2.dot(qv);
  return t > kEps && t < 1 - kEps;
}

}  // namespace

SelfPenetration count_self_penetrations(const core::Mesh& mesh, const std::vector<std::pair<int, int>>& joined) {
  SelfPenetration out;
  const std::size_t n = mesh.vertices.size();
  if (mesh.faces.empty() || n == 0) return out;
  // Union-find of joined vertices: rep[i] = representative.
  std::vector<int> rep(n);
  std::iota(rep.begin(), rep.end(), 0);
  auto find = [&](int i) {
    while (rep[static_cast<std::size_t>(i)] != i) i = rep[static_cast<std::size_t>(i)] = rep[static_cast<std::size_t>(rep[static_cast<std::size_t>(i)])];
    return i;
  };
  for (const auto& [a, b] : joined) {
    const int ra = find(a), rb = find(b);
    if (ra != rb) rep[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
  }
  // Unique edges.
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : mesh.faces)
    for (int e = 0; e < 3; ++e) {
      int a = f[static_cast<std::size_t>(e)], b = f[static_cast<std::size_t>((e + 1) % 3)];
      if (a > b) std::swap(a, b);
      edges.emplace_back(a, b);
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  out.edges = edges.size();

  // Grid over triangle bounding boxes, cell = mean edge length.
  double mean_len = 0;
  for (const auto& [a, b] : edges) mean_len += (mesh.vertices[static_cast<std::size_t>(a)] - mesh.vertices[static_cast<std::size_t>(b)]).norm();
  mean_len = std::max(1e-6, mean_len / static_cast<double>(edges.size()));
  const double inv = 1.0 / (2 * mean_len);
  auto cell_of = [&](const Eigen::Vector3f& p) {
    return std::array<long, 3>{static_cast<long>(std::floor(p.x() * inv)), static_cast<long>(std::floor(p.y() * inv)),
                               static_cast<long>(std::floor(p.z() * inv))};
  };
  auto key = [](long x, long y, long z) {
    return (static_cast<unsigned long long>(x) * 73856093ULL) ^ (static_cast<unsigned long long>(y) * 19349663ULL) ^
           (static_cast<unsigned long long>(z) * 83492791ULL);
  };
  std::unordered_map<unsigned long long, std::vector<int>> grid;
  for (std::size_t t = 0; t < mesh.faces.size(); ++t) {
    const auto& f = mesh.faces[t];
    Eigen::Vector3f lo = mesh.vertices[static_cast<std::size_t>(f[0])], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])]);
      hi = hi.cwiseMax(mesh.vertices[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])]);
    }
    const auto c0 = cell_of(lo), c1 = cell_of(hi);
    for (long x = c0[0]; x <= c1[0]; ++x)
      for (long y = c0[1]; y <= c1[1]; ++y)
        for (long z = c0[2]; z <= c1[2]; ++z) grid[key(x, y, z)].push_back(static_cast<int>(t));
  }
  std::vector<int> cand;
  for (const auto& [a, b] : edges) {
    const Eigen::Vector3f& pa = mesh.vertices[static_cast<std::size_t>(a)];
    const Eigen::Vector3f& pb = mesh.vertices[static_cast<std::size_t>(b)];
    const auto c0 = cell_of(pa.cwiseMin(pb)), c1 = cell_of(pa.cwiseMax(pb));
    cand.clear();
    for (long x = c0[0]; x <= c1[0]; ++x)
      for (long y = c0[1]; y <= c1[1]; ++y)
        for (long z = c0[2]; z <= c1[2]; ++z) {
          auto it = grid.find(key(x, y, z));
          if (it != grid.end()) cand.insert(cand.end(), it->second.begin(), it->second.end());
        }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    const int ra = find(a), rb = find(b);
    bool crosses = false;
    for (int t : cand) {
      const auto& f = mesh.faces[static_cast<std::size_t>(t)];
      bool adjacent = false;
      for (int k : f) {
        const int rk = find(k);
        if (rk == ra || rk == rb) adjacent = true;
      }
      if (adjacent) continue;
      if (segment_crosses(pa.cast<double>(), pb.cast<double>(), mesh.vertices[static_cast<std::size_t>(f[0])].cast<double>(),
                          mesh.vertices[static_cast<std::size_t>(f[1])].cast<double>(),
                          mesh.vertices[static_cast<std::size_t>(f[2])].cast<double>())) {
        crosses = true;
        break;
      }
    }
    if (crosses) ++out.crossing_edges;
  }
  return out;
}

}  // namespace clothsense::simulation
