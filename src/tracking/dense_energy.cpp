#include "clothsense/tracking/dense_energy.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"

namespace clothsense::tracking {

ArapModel arap_model(const Eigen::Matrix3Xd& rest, const std::vector<std::array<int, 3>>& faces) {
  ArapModel m;
  m.rest = rest;
  const int n = static_cast<int>(rest.cols());
  m.rings.assign(static_cast<std::size_t>(n), {});
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
      if (a < 0 || b < 0 || a >= n || b >= n) throw Error("arap_model", "a face index lies outside the vertices");
      m.rings[static_cast<std::size_t>(a)].push_back(b);
      m.rings[static_cast<std::size_t>(b)].push_back(a);
    }
  for (auto& r : m.rings) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return m;
}

std::vector<Eigen::Matrix3d> arap_rotations(const Eigen::Matrix3Xd& V, const ArapModel& model) {
  if (V.cols() != model.size()) throw Error("arap_rotations", "V does not match the rest shape");
  std::vector<Eigen::Matrix3d> R(static_cast<std::size_t>(model.size()), Eigen::Matrix3d::Identity());
  for (int i = 0; i < model.size(); ++i) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int j : model.rings[static_cast<std::size_t>(i)])
      S += (model.rest.col(i) - model.rest.col(j)) * (V.col(i) - V.col(j)).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d U = svd.matrixU(), W = svd.matrixV();
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (W * U.transpose()).determinant() < 0 ? -1.0 : 1.0;  // a rotation, not a reflection
    R[static_cast<std::size_t>(i)] = W * D * U.transpose();
  }
  return R;
}

double arap_energy(const Eigen::Matrix3Xd& V, const ArapModel& model, Eigen::Matrix3Xd* gradient,
                   const std::vector<Eigen::Matrix3d>* rotations) {
  std::vector<Eigen::Matrix3d> own;
  if (!rotations) own = arap_rotations(V, model);
  const std::vector<Eigen::Matrix3d>& R = rotations ? *rotations : own;
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (int i = 0; i < model.size(); ++i)
    for (int j : model.rings[static_cast<std::size_t>(i)]) {
      const Eigen::Vector3d rij = model.rest.col(i) - model.rest.col(j);
      e += 0.5 * ((V.col(i) - V.col(j)) - R[static_cast<std::size_t>(i)] * rij).squaredNorm();
      // d/dv_i of the (i, j) and (j, i) terms: 2 (v_i - v_j) - (R_i + R_j)(r_i - r_j)
      if (gradient)
        gradient->col(i) += 2 * (V.col(i) - V.col(j)) -
                            (R[static_cast<std::size_t>(i)] + R[static_cast<std::size_t>(j)]) * rij;
    }
  return e;
}

Eigen::Matrix3Xd arap_rhs(const ArapModel& model, const std::vector<Eigen::Matrix3d>& R) {
  Eigen::Matrix3Xd b = Eigen::Matrix3Xd::Zero(3, model.size());
  for (int i = 0; i < model.size(); ++i)
    for (int j : model.rings[static_cast<std::size_t>(i)])
      b.col(i) += (R[static_cast<std::size_t>(i)] + R[static_cast<std::size_t>(j)]) *
                  (model.rest.col(i) - model.rest.col(j));
  return b;
}

Eigen::SparseMatrix<double> arap_laplacian(const ArapModel& model) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < model.size(); ++i) {
    const auto& ring = model.rings[static_cast<std::size_t>(i)];
    t.emplace_back(i, i, static_cast<double>(ring.size()));
    for (int j : ring) t.emplace_back(i, j, -1.0);
  }
  Eigen::SparseMatrix<double> L(model.size(), model.size());
  L.setFromTriplets(t.begin(), t.end());
  L.makeCompressed();
  return L;
}

double dense_flow_energy(const Eigen::Matrix3Xd& V, const std::vector<VertexTarget>& targets,
                         Eigen::Matrix3Xd* gradient) {
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (const auto& t : targets) {
    const Eigen::Vector3d r = t.target_m - V.col(t.vertex);
    e += 0.5 * t.weight * r.squaredNorm();
    if (gradient) gradient->col(t.vertex) -= t.weight * r;
  }
  return e;
}

std::vector<PlaneSample> sample_depth_planes(const Eigen::Matrix3Xd& V, const cv::Mat& depth_m, const cv::Mat& mask,
                                             const core::Camera& camera, int normal_radius_px) {
  const std::vector<DepthSample> D = sample_depth(V, depth_m, mask, camera);
  std::vector<PlaneSample> out;
  out.reserve(D.size());
  auto point = [&](int x, int y, double z_ref, Eigen::Vector3d& p) {
    if (x < 0 || y < 0 || x >= depth_m.cols || y >= depth_m.rows || !mask.at<uchar>(y, x)) return false;
    const float z = depth_m.at<float>(y, x);
    if (!(z > 0) || std::abs(z - z_ref) > 0.03) return false;
    p = camera.back_project(x, y, z);
    return true;
  };
  const int r = std::max(1, normal_radius_px);
  for (const auto& d : D) {
    const Eigen::Vector2d q = camera.project(V.col(d.vertex));
    PlaneSample s;
    s.vertex = d.vertex;
    s.point_m = camera.back_project(q.x(), q.y(), d.depth_m);
    s.normal = -s.point_m.normalized();  // the viewing ray, where the depth gives no normal
    const int x = static_cast<int>(std::lround(q.x())), y = static_cast<int>(std::lround(q.y()));
    Eigen::Vector3d xm, xp, ym, yp;
    if (point(x - r, y, d.depth_m, xm) && point(x + r, y, d.depth_m, xp) && point(x, y - r, d.depth_m, ym) &&
        point(x, y + r, d.depth_m, yp)) {
      const Eigen::Vector3d n = (xp - xm).cross(yp - ym);
      if (n.norm() > 0) s.normal = n.normalized();
    }
    out.push_back(s);
  }
  return out;
}

double point_to_plane_energy(const Eigen::Matrix3Xd& V, const std::vector<PlaneSample>& samples,
                             Eigen::Matrix3Xd* gradient) {
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (const auto& s : samples) {
    const double r = s.normal.dot(V.col(s.vertex) - s.point_m);
    e += 0.5 * r * r;
    if (gradient) gradient->col(s.vertex) += r * s.normal;
  }
  return e;
}

}  // namespace clothsense::tracking
