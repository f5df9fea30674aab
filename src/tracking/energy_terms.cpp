#include "clothsense/tracking/energy_terms.hpp"

#include <Eigen/SparseCore>

#include "clothsense/core/error.hpp"

namespace clothsense::tracking {

Eigen::SparseMatrix<double> collinear_matrix(const TrackingMesh& mesh) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(mesh.triplets.size() * 3);
  int row = 0;
  for (const auto& t : mesh.triplets) {
    entries.emplace_back(row, t[0], 1.0);
    entries.emplace_back(row, t[1], -2.0);
    entries.emplace_back(row, t[2], 1.0);
    ++row;
  }
  Eigen::SparseMatrix<double> K_col(static_cast<Eigen::Index>(mesh.triplets.size()), mesh.size());
  K_col.setFromTriplets(entries.begin(), entries.end());
  return K_col;
}

Eigen::SparseMatrix<double> smoothness_matrix(const Eigen::SparseMatrix<double>& K_col) {
  // [Diss Eq. 5.10] K = K_col^T K_col
  Eigen::SparseMatrix<double> K = K_col.transpose() * K_col;
  K.makeCompressed();
  return K;
}

double smoothness_energy(const Eigen::Matrix3Xd& V, const Eigen::SparseMatrix<double>& K,
                         Eigen::Matrix3Xd* gradient) {
  if (K.rows() != V.cols() || K.cols() != V.cols()) throw Error("smoothness_energy", "K does not match V");
  // (K V^T) is n x 3: columns K X, K Y, K Z [Diss Eqs. 5.19-5.21]
  const Eigen::MatrixXd KV = K * V.transpose();
  if (gradient) *gradient = KV.transpose();
  // [Diss Eq. 5.10] 1/2 (X^T K X + Y^T K Y + Z^T K Z)
  return 0.5 * (V.transpose().array() * KV.array()).sum();
}

double correspondence_energy(const Eigen::Matrix3Xd& V, const std::vector<Correspondence>& C,
                             Eigen::Matrix3Xd* gradient) {
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (const auto& c : C) {
    // [Diss Eq. 5.12] T_V = beta_i v_i + beta_j v_j + beta_k v_k
    const Eigen::Vector3d T = c.beta[0] * V.col(c.triangle[0]) + c.beta[1] * V.col(c.triangle[1]) +
                              c.beta[2] * V.col(c.triangle[2]);
    const Eigen::Vector3d r = c.target_m - T;
    e += 0.5 * r.squaredNorm();  // [Diss Eq. 5.13]
    if (gradient)
      for (int k = 0; k < 3; ++k) gradient->col(c.triangle[static_cast<std::size_t>(k)]) -= c.beta[k] * r;  // Eqs. 5.23-5.25
  }
  return e;
}

double depth_energy(const Eigen::Matrix3Xd& V, const std::vector<DepthSample>& D, Eigen::Matrix3Xd* gradient) {
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (const auto& d : D) {
    const double r = d.depth_m - V(2, d.vertex);  // d(x_i, y_i) - z_i
    e += 0.5 * r * r;                             // [Diss Eq. 5.14]
    if (gradient) (*gradient)(2, d.vertex) -= r;  // [Diss Eq. 5.27], sign as used in Eq. 5.37
  }
  return e;
}

double boundary_energy(const Eigen::Matrix3Xd& V, const std::vector<BoundaryPair>& pairs,
                       Eigen::Matrix3Xd* gradient) {
  if (gradient) gradient->setZero(3, V.cols());
  double e = 0;
  for (const auto& p : pairs) {
    const Eigen::Vector3d r = p.target_m - V.col(p.vertex);
    e += 0.5 * r.squaredNorm();                  // [Diss Eq. 5.15]
    if (gradient) gradient->col(p.vertex) -= r;  // [Diss Eqs. 5.29-5.31]
  }
  return e;
}

}  // namespace clothsense::tracking
