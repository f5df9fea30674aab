#pragma once
/// \file energy_terms.hpp
/// The four terms of the tracking energy [Diss §5.2, Eq. 5.2]
///   Psi(V) = Psi_S(V) + lambda_C Psi_C(V) + lambda_D Psi_D(V) + lambda_B Psi_B(V)
/// each with its value and its gradient with respect to V (3 x n, rows = X, Y, Z) for given data. The data
/// (correspondences, depth samples, boundary pairs) is gathered at the current iterate and held fixed while
/// the term is evaluated, which is how the semi-implicit scheme [Diss Eqs. 5.32–5.37] uses it.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {

/// K_col [Diss §5.2.1]: n_col x n, one row per collinear triplet (i, j, k) in E with 1, -2, 1 at columns i, j, k.
Eigen::SparseMatrix<double> collinear_matrix(const TrackingMesh& mesh);
/// K = K_col^T K_col [Diss Eq. 5.10], n x n, symmetric positive semi-definite.
Eigen::SparseMatrix<double> smoothness_matrix(const Eigen::SparseMatrix<double>& K_col);

/// [Diss Eq. 5.10]  Psi_S = 1/2 (X^T K X + Y^T K Y + Z^T K Z);  gradient [Diss Eqs. 5.19–5.21] = (K X, K Y, K Z).
double smoothness_energy(const Eigen::Matrix3Xd& V, const Eigen::SparseMatrix<double>& K,
                         Eigen::Matrix3Xd* gradient = nullptr);

/// A feature of the previous frame tied to the mesh by barycentric coordinates [Diss §5.2.2.1], matched to
/// the 3-D point c of the current frame.
struct Correspondence {
  std::array<int, 3> triangle{};   ///< vertex indices (i, j, k)
  Eigen::Vector3d beta;            ///< (beta_i, beta_j, beta_k), sum 1
  Eigen::Vector3d target_m;        ///< c_i, the matched point in the current frame [m]
};
/// [Diss Eqs. 5.12, 5.13]  T_V(c-hat) = beta_i v_i + beta_j v_j + beta_k v_k;
///                         Psi_C = 1/2 sum ||c - T_V(c-hat)||^2;
/// gradient [Diss Eqs. 5.23–5.25] = -sum (c - V B) B^T.
double correspondence_energy(const Eigen::Matrix3Xd& V, const std::vector<Correspondence>& C,
                             Eigen::Matrix3Xd* gradient = nullptr);

/// The depth image d evaluated at a vertex's projection [Diss §5.2.3].
struct DepthSample {
  int vertex = 0;
  double depth_m = 0;  ///< d(x_i, y_i)
};
/// [Diss Eq. 5.14]  Psi_D = 1/2 sum_i (d(x_i, y_i) - z_i)^2; gradient in Z only: -(d(x_i, y_i) - z_i) F_i.
/// ([Diss Eq. 5.27] prints the sum without the minus sign; Eq. 5.37 uses it with the sign shown here.)
double depth_energy(const Eigen::Matrix3Xd& V, const std::vector<DepthSample>& D,
                    Eigen::Matrix3Xd* gradient = nullptr);

/// One pair of the boundary term: a vertex and the 3-D boundary point it is pulled toward.
struct BoundaryPair {
  int vertex = 0;
  Eigen::Vector3d target_m;
};
/// [Diss Eq. 5.15]  Psi_B = 1/2 sum_{v_i in B} ||g_d(v_i) - v_i||^2 + 1/2 sum_{g_i in G} ||g_i - v_d(g_i)||^2.
/// Both sums are pairs (vertex, target): (v_i, g_d(v_i)) and (v_d(g_i), g_i). Gradient [Diss Eqs. 5.29–5.31]
/// = -sum (target - v) F^T.
double boundary_energy(const Eigen::Matrix3Xd& V, const std::vector<BoundaryPair>& pairs,
                       Eigen::Matrix3Xd* gradient = nullptr);

}  // namespace clothsense::tracking
