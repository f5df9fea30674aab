#include "clothsense/tracking/rigid_prediction.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::tracking {

std::optional<std::string> RigidPredictionOptions::validate() const {
  if (!(inlier_m > 0)) return "inlier_m must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (min_inliers < 3) return "min_inliers must be >= 3";
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1)) return "min_inlier_fraction must be in [0, 1]";
  if (!(max_rotation_deg > 0) || !(max_translation_m > 0)) return "max_rotation_deg and max_translation_m must be positive";
  return std::nullopt;
}

namespace {
// Umeyama's least-squares rotation and translation (no scale) of the selected columns.
Eigen::Isometry3d fit(const Eigen::Matrix3Xd& P, const Eigen::Matrix3Xd& Q, const std::vector<int>& idx) {
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(idx.size())), b(3, static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) {
    a.col(static_cast<Eigen::Index>(k)) = P.col(idx[k]);
    b.col(static_cast<Eigen::Index>(k)) = Q.col(idx[k]);
  }
  Eigen::Isometry3d T;
  T.matrix() = Eigen::umeyama(a, b, false);
  return T;
}
}  // namespace

std::optional<RigidPrediction> predict_rigid_motion(const Eigen::Matrix3Xd& V, const std::vector<Correspondence>& C,
                                                    const RigidPredictionOptions& options, std::uint64_t seed) {
  if (auto e = options.validate()) throw Error("RigidPredictionOptions", *e);
  const int n = static_cast<int>(C.size());
  if (n < options.min_inliers) return std::nullopt;
  Eigen::Matrix3Xd P(3, n), Q(3, n);
  for (int k = 0; k < n; ++k) {
    const auto& c = C[static_cast<std::size_t>(k)];
    P.col(k) = c.beta(0) * V.col(c.triangle[0]) + c.beta(1) * V.col(c.triangle[1]) + c.beta(2) * V.col(c.triangle[2]);
    Q.col(k) = c.target_m;
  }
  const double tol2 = options.inlier_m * options.inlier_m;
  auto inliers_of = [&](const Eigen::Isometry3d& T) {
    std::vector<int> in;
    for (int k = 0; k < n; ++k)
      if ((T * Eigen::Vector3d(P.col(k)) - Q.col(k)).squaredNorm() < tol2) in.push_back(k);
    return in;
  };
  core::Rng rng(seed);
  std::vector<int> best;
  for (int it = 0; it < options.iterations; ++it) {
    const int i = rng.uniform_int(0, n - 1), j = rng.uniform_int(0, n - 1), k = rng.uniform_int(0, n - 1);
    if (i == j || j == k || i == k) continue;
    // A degenerate (nearly collinear) triple fixes no rotation about its line.
    const Eigen::Vector3d e1 = P.col(j) - P.col(i), e2 = P.col(k) - P.col(i);
    if (e1.cross(e2).norm() < 1e-3 * e1.norm() * e2.norm() + 1e-12) continue;
    const auto in = inliers_of(fit(P, Q, {i, j, k}));
    if (in.size() > best.size()) best = in;
  }
  if (static_cast<int>(best.size()) < options.min_inliers ||
      static_cast<double>(best.size()) < options.min_inlier_fraction * n)
    return std::nullopt;
  RigidPrediction out;
  out.motion = fit(P, Q, best);  // least squares on the inliers, then once more on the refined set
  const auto refined = inliers_of(out.motion);
  if (static_cast<int>(refined.size()) >= options.min_inliers) out.motion = fit(P, Q, refined);
  out.inliers = static_cast<int>(inliers_of(out.motion).size());
  const double angle_deg = Eigen::AngleAxisd(out.motion.rotation()).angle() * 180.0 / M_PI;
  const Eigen::Vector3d centroid = P.rowwise().mean();
  if (angle_deg > options.max_rotation_deg || (out.motion * centroid - centroid).norm() > options.max_translation_m)
    return std::nullopt;
  return out;
}

}  // namespace clothsense::tracking
