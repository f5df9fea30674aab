#include "clothsense/tracking/tracking_mesh.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::tracking {

std::vector<int> TrackingMesh::boundary_vertices() const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (boundary[static_cast<std::size_t>(i)]) out.push_back(i);
  return out;
}

core::Mesh TrackingMesh::to_mesh() const {
  core::Mesh m;
  m.vertices.reserve(static_cast<std::size_t>(size()));
  for (int i = 0; i < size(); ++i) m.vertices.push_back(vertices.col(i).cast<float>());
  m.faces = faces;
  return m;
}

std::optional<std::string> MeshGeneratorOptions::validate() const {
  if (!(edge_px >= 2)) return "edge_px must be >= 2";
  if (!(min_coverage >= 0 && min_coverage < 1)) return "min_coverage must be in [0, 1)";
  if (!(lift_radius_px >= 0)) return "lift_radius_px must be >= 0";
  return std::nullopt;
}

std::optional<Eigen::Vector3d> barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  // [Diss Eq. 5.11]  [x_i - x_k, x_j - x_k; y_i - y_k, y_j - y_k] [beta_i; beta_j] = [x - x_k; y - y_k],
  //                  beta_k = 1 - beta_i - beta_j
  Eigen::Matrix2d A;
  A << a.x() - c.x(), b.x() - c.x(), a.y() - c.y(), b.y() - c.y();
  const double det = A.determinant();
  if (std::abs(det) < 1e-12) return std::nullopt;
  const Eigen::Vector2d ij = A.inverse() * (p - c);
  return Eigen::Vector3d(ij.x(), ij.y(), 1.0 - ij.x() - ij.y());
}

double triangle_coverage(const cv::Mat& mask, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& c) {
  const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
  const double y0 = std::min({a.y(), b.y(), c.y()}), y1 = std::max({a.y(), b.y(), c.y()});
  const Eigen::Vector2d e0 = b - a, e1 = c - b, e2 = a - c;
  const double orient = e0.x() * (c - a).y() - e0.y() * (c - a).x();
  if (std::abs(orient) < 1e-12) return 0.0;
  auto inside = [&](double x, double y) {
    const double s0 = e0.x() * (y - a.y()) - e0.y() * (x - a.x());
    const double s1 = e1.x() * (y - b.y()) - e1.y() * (x - b.x());
    const double s2 = e2.x() * (y - c.y()) - e2.y() * (x - c.x());
    return orient > 0 ? (s0 >= 0 && s1 >= 0 && s2 >= 0) : (s0 <= 0 && s1 <= 0 && s2 <= 0);
  };
  constexpr int kSub = 4;
  long in_tri = 0, on_object = 0;
  for (int y = static_cast<int>(std::floor(y0 + 0.5)); y <= static_cast<int>(std::floor(y1 + 0.5)); ++y)
    for (int x = static_cast<int>(std::floor(x0 + 0.5)); x <= static_cast<int>(std::floor(x1 + 0.5)); ++x) {
      const bool obj = x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x) != 0;
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const double px = x - 0.5 + (sx + 0.5) / kSub, py = y - 0.5 + (sy + 0.5) / kSub;
          if (!inside(px, py)) continue;
          ++in_tri;
          if (obj) ++on_object;
        }
    }
  return in_tri ? static_cast<double>(on_object) / static_cast<double>(in_tri) : 0.0;
}

namespace {
using LatticeIndex = std::map<std::pair<int, int>, int>;  // lattice (a, b) -> vertex index

// The lattice over a bounding box: p(a, b) = origin + a e1 + b e2, e1 = (s, 0), e2 = (s/2, s sqrt(3)/2), so that
// the triangles are equilateral.
struct Lattice {
  Eigen::Vector2d origin, e1, e2;
  Eigen::Vector2d pos(int a, int b) const { return origin + a * e1 + b * e2; }
};

// The faces over the box kept by [Diss §5.4.2] (more than min_coverage of the object), their vertices in `lat`.
void add_covered_faces(const cv::Mat& object, const cv::Rect& box, const Lattice& L, double s, double min_coverage,
                       TrackingMesh& mesh, LatticeIndex& index, std::vector<Eigen::Vector2i>& lat) {
  const double h = s * std::sqrt(3.0) / 2.0;
  const int b_max = static_cast<int>(std::ceil(box.height / h)) + 1;
  const int a_max = static_cast<int>(std::ceil(box.width / s)) + 1;
  auto vertex = [&](int a, int b) {
    auto [it, added] = index.try_emplace({a, b}, static_cast<int>(lat.size()));
    if (added) lat.emplace_back(a, b);
    return it->second;
  };
  // Triangles over the box: "up" (a,b),(a+1,b),(a,b+1) and "down" (a+1,b),(a+1,b+1),(a,b+1).
  for (int b = 0; b < b_max; ++b) {
    const int a0 = -(b + 1) / 2 - 1;  // shift so rows cover the box despite the e2 skew
    for (int a = a0; a <= a0 + a_max + 1; ++a) {
      const std::array<std::array<int, 2>, 3> up = {{{a, b}, {a, b + 1}, {a + 1, b}}};
      const std::array<std::array<int, 2>, 3> down = {{{a + 1, b}, {a, b + 1}, {a + 1, b + 1}}};
      for (const auto& t : {up, down}) {
        const Eigen::Vector2d p0 = L.pos(t[0][0], t[0][1]), p1 = L.pos(t[1][0], t[1][1]), p2 = L.pos(t[2][0], t[2][1]);
        // [Diss §5.4.2] omit every triangle that does not contain more than 10 % of the object
        if (triangle_coverage(object, p0, p1, p2) > min_coverage)
          mesh.faces.push_back({vertex(t[0][0], t[0][1]), vertex(t[1][0], t[1][1]), vertex(t[2][0], t[2][1])});
      }
    }
  }
}

// Boundary vertices (endpoints of edges used by exactly one triangle) and the collinear triplets E [Diss §5.2.1]:
// (i, j, k) with j the middle vertex, along the three lattice directions e1, e2, e2 - e1, where both edges (i, j)
// and (j, k) belong to the mesh.
void add_boundary_and_triplets(const LatticeIndex& index, const std::vector<Eigen::Vector2i>& lat,
                               TrackingMesh& mesh) {
  const int n = static_cast<int>(lat.size());
  std::map<std::pair<int, int>, int> edge_use;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const int u = f[static_cast<std::size_t>(k)], v = f[static_cast<std::size_t>((k + 1) % 3)];
      ++edge_use[{std::min(u, v), std::max(u, v)}];
    }
  mesh.boundary.assign(static_cast<std::size_t>(n), 0);
  for (const auto& [e, count] : edge_use)
    if (count == 1)
      mesh.boundary[static_cast<std::size_t>(e.first)] = mesh.boundary[static_cast<std::size_t>(e.second)] = 1;
  auto has_edge = [&](int u, int v) { return edge_use.count({std::min(u, v), std::max(u, v)}) > 0; };
  const int dirs[3][2] = {{1, 0}, {0, 1}, {-1, 1}};
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2i c = lat[static_cast<std::size_t>(j)];
    for (const auto& d : dirs) {
      auto ii = index.find({c.x() - d[0], c.y() - d[1]});
      auto kk = index.find({c.x() + d[0], c.y() + d[1]});
      if (ii == index.end() || kk == index.end()) continue;
      if (has_edge(ii->second, j) && has_edge(j, kk->second)) mesh.triplets.push_back({ii->second, j, kk->second});
    }
  }
}

// Lifts the canonical mesh to 3-D: the depth under each vertex back-projected; where there is none, the mean object
// depth within lift_radius_px, else the mean depth of the object (fronto-parallel fill). False without depth on it.
bool lift(const cv::Mat& object, const cv::Mat& depth_m, const core::Camera& camera, double lift_radius_px,
          TrackingMesh& mesh) {
  const cv::Mat valid = object & (depth_m > 0);
  const double mean_depth = cv::countNonZero(valid) ? cv::mean(depth_m, valid)[0] : 0.0;
  if (!(mean_depth > 0)) return false;  // no depth on the object: cannot lift
  const int n = static_cast<int>(mesh.canonical_px.cols());
  mesh.vertices.resize(3, n);
  const int r = static_cast<int>(std::ceil(lift_radius_px));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = mesh.canonical_px.col(i);
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    double z = 0;
    if (x >= 0 && y >= 0 && x < object.cols && y < object.rows && valid.at<uchar>(y, x)) {
      z = depth_m.at<float>(y, x);
    } else {
      const cv::Rect win = cv::Rect(x - r, y - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, object.cols, object.rows);
      if (win.area() > 0 && cv::countNonZero(valid(win)) > 0) z = cv::mean(depth_m(win), valid(win))[0];
      if (!(z > 0)) z = mean_depth;
    }
    mesh.vertices.col(i) = camera.back_project(p.x(), p.y(), z);
  }
  return true;
}
}  // namespace

std::optional<TrackingMesh> generate_mesh(const cv::Mat& mask, const cv::Mat& depth_m, const core::Camera& camera,
                                          const MeshGeneratorOptions& options) {
  if (auto err = options.validate()) throw Error("MeshGeneratorOptions", *err);
  if (mask.empty() || mask.type() != CV_8U) throw Error("generate_mesh", "mask must be CV_8U");
  if (depth_m.type() != CV_32F || depth_m.size() != mask.size())
    throw Error("generate_mesh", "depth must be CV_32F of the mask's size");
  const cv::Mat object = mask != 0;
  const cv::Rect box = cv::boundingRect(object);
  if (box.area() == 0) return std::nullopt;
  const double s = options.edge_px;
  const Lattice L{Eigen::Vector2d(box.x - 0.5, box.y - 0.5), Eigen::Vector2d(s, 0),
                  Eigen::Vector2d(s / 2, s * std::sqrt(3.0) / 2.0)};
  LatticeIndex index;
  std::vector<Eigen::Vector2i> lat;
  TrackingMesh mesh;
  add_covered_faces(object, box, L, s, options.min_coverage, mesh, index, lat);
  if (mesh.faces.empty()) return std::nullopt;
  const int n = static_cast<int>(lat.size());
  mesh.edge_px = s;
  mesh.lattice.resize(2, n);
  mesh.canonical_px.resize(2, n);
  for (int i = 0; i < n; ++i) {
    mesh.lattice.col(i) = lat[static_cast<std::size_t>(i)];
    mesh.canonical_px.col(i) = L.pos(lat[static_cast<std::size_t>(i)].x(), lat[static_cast<std::size_t>(i)].y());
  }
  add_boundary_and_triplets(index, lat, mesh);
  if (!lift(object, depth_m, camera, options.lift_radius_px, mesh)) return std::nullopt;
  return mesh;
}

}  // namespace clothsense::tracking
