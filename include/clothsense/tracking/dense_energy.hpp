#pragma once
/// \file dense_energy.hpp
/// The terms of the dense tracking energy, beyond [Diss §5.2] (the dense variant, `TrackerOptions::dense`):
///   Psi(V) = lambda_S Psi_S(V) + lambda_R Psi_R(V) + lambda_F Psi_F(V) + lambda_P Psi_P(V) + lambda_B Psi_B(V)
/// with [Diss]'s smoothness Psi_S = 1/2 tr(V K V^T) [Diss Eq. 5.10] and boundary term Psi_B [Diss Eq. 5.15], and
///   Psi_R  as-rigid-as-possible [Sorkine07]: the mesh's edges against those of a rest shape, each vertex's
///          one-ring turned by its own best rotation (K does not resist rotation or sliding; Psi_R does);
///   Psi_F  the dense flow targets (dense_flow.hpp), one per visible vertex, instead of [Diss Eq. 5.13]'s sparse
///          matches;
///   Psi_P  point-to-plane depth: each vertex against the tangent plane of the depth seen at its projection,
///          instead of [Diss Eq. 5.14]'s z difference (which pulls a vertex on a slanted surface along z, sideways
///          over the cloth).
/// Each with its value and gradient (3 x n) for fixed data, checked against finite differences in the tests.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/tracking/dense_flow.hpp"

namespace clothsense::tracking {

/// The rest shape and one-rings of Psi_R.
struct ArapModel {
  Eigen::Matrix3Xd rest;                   ///< 3 x n, r_1 .. r_n [m]
  std::vector<std::vector<int>> rings;     ///< rings[i] = N(i), the vertices sharing an edge with i (sorted)
  int size() const { return static_cast<int>(rest.cols()); }
};
/// One-rings from the triangles; `rest` 3 x n. Throws clothsense::Error on a face index outside [0, n).
ArapModel arap_model(const Eigen::Matrix3Xd& rest, const std::vector<std::array<int, 3>>& faces);

/// R_i = argmin_{R in SO(3)} sum_{j in N(i)} |(v_i - v_j) - R (r_i - r_j)|^2: with S_i = sum_j (r_i - r_j)(v_i - v_j)^T
/// = U Sigma W^T, R_i = W diag(1, 1, det(W U^T)) U^T [Sorkine07].
std::vector<Eigen::Matrix3d> arap_rotations(const Eigen::Matrix3Xd& V, const ArapModel& model);

/// Psi_R(V) = 1/2 sum_i sum_{j in N(i)} |(v_i - v_j) - R_i (r_i - r_j)|^2 with the R_i of arap_rotations(V) (so it is
/// 0 for every rotation and translation of the rest shape). Gradient (the R_i optimal, so they add none):
///   d Psi_R / d v_i = sum_{j in N(i)} 2 (v_i - v_j) - (R_i + R_j)(r_i - r_j)  =  2 (L V^T)_i - b_i,
/// L the graph Laplacian of the rings (arap_laplacian). `rotations`: given, else computed.
double arap_energy(const Eigen::Matrix3Xd& V, const ArapModel& model, Eigen::Matrix3Xd* gradient = nullptr,
                   const std::vector<Eigen::Matrix3d>* rotations = nullptr);
/// b (3 x n) of the gradient above: b_i = sum_{j in N(i)} (R_i + R_j)(r_i - r_j).
Eigen::Matrix3Xd arap_rhs(const ArapModel& model, const std::vector<Eigen::Matrix3d>& rotations);
/// L (n x n): L_ii = |N(i)|, L_ij = -1 for j in N(i). Psi_R's Hessian for fixed rotations is 2 L per coordinate.
Eigen::SparseMatrix<double> arap_laplacian(const ArapModel& model);

/// Psi_F = 1/2 sum_t w_t |t_t - v_{i(t)}|^2 over the vertex targets (dense_flow.hpp); gradient -w (t - v) at i(t).
double dense_flow_energy(const Eigen::Matrix3Xd& V, const std::vector<VertexTarget>& targets,
                         Eigen::Matrix3Xd* gradient = nullptr);

/// One sample of Psi_P: vertex i against the plane through `point_m` (the depth seen at its projection) with unit
/// normal `normal` (from the depth image around it).
struct PlaneSample {
  int vertex = 0;
  Eigen::Vector3d point_m, normal;
};
/// The depth seen at each vertex's projection (as sample_depth: bilinear on the mask, else the nearest pixel within
/// 1 px) back-projected, and the normal of the depth image there, from the back-projected pixels `normal_radius_px`
/// to either side (on the mask, within 3 cm of the centre's depth); where the depth gives no normal, the viewing ray.
std::vector<PlaneSample> sample_depth_planes(const Eigen::Matrix3Xd& V, const cv::Mat& depth_m, const cv::Mat& mask,
                                             const core::Camera& camera, int normal_radius_px = 3);
/// Psi_P = 1/2 sum_s (n_s . (v_{i(s)} - p_s))^2; gradient (n . (v - p)) n at i(s).
double point_to_plane_energy(const Eigen::Matrix3Xd& V, const std::vector<PlaneSample>& samples,
                             Eigen::Matrix3Xd* gradient = nullptr);

}  // namespace clothsense::tracking
