#pragma once
/// \file plane_fit.hpp
/// Planes fitted to 3-D points: the least-squares plane (through the centroid, normal along the scatter matrix's
/// smallest eigenvector) and RANSAC over three-point hypotheses refined by least squares on the inliers
/// [Fischler81]. Used for the table under a garment (fit_depth_plane: unfolding's fit_table_plane and isolation's
/// support plane; tracking's find_support_plane with its own hooks) and for the plane a tracked garment lies in (the reinitialisation of [Diss §5.4.3]).
///
/// Usage: `if (auto fit = fit_plane_ransac(points, {0.01, 300, seed})) height = fit->plane.distance(p);`

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"

namespace clothsense::geometry {

/// The centroid of a point set and its scatter matrix S = sum_i (p_i - centroid)(p_i - centroid)^T (3 x 3 [m²]).
struct Scatter {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
};
/// The scatter of `points` (summed in order). Throws clothsense::Error when `points` is empty.
Scatter scatter_of(const std::vector<Eigen::Vector3d>& points);
/// The scatter of the points `indices` of `points`, in double: the same sums in the same order as the overload
/// above on those points (so the same bits), without copying them. Throws clothsense::Error when `indices` is empty.
Scatter scatter_of(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& indices);

/// Centroid and principal axes of a point set.
struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the points [m]
  /// Eigenvectors of the scatter matrix S = sum_i (p_i - centroid)(p_i - centroid)^T as columns, by ascending
  /// eigenvalue: (normal of the least-squares plane, minor axis, major axis). Unit length up to rounding; the sign
  /// of each column is the eigen solver's.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< of S, ascending [m²]
};

/// The centroid and the eigen decomposition of the scatter matrix (scatter_of; Eigen's iterative
/// SelfAdjointEigenSolver) of `points`. Throws clothsense::Error when `points` is empty.
PrincipalAxes principal_axes(const std::vector<Eigen::Vector3d>& points);

/// The plane normal . p + offset = 0; |normal| = 1. distance() is signed: positive on the side the normal points to.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;  ///< [m]
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// The least-squares plane of `points` (at least 3): through the centroid, normal = principal_axes(points).axes.col(0)
/// normalised; it minimises the sum of squared point-to-plane distances. The normal's sign is the eigen solver's.
/// Throws clothsense::Error with fewer than 3 points.
Plane least_squares_plane(const std::vector<Eigen::Vector3d>& points);

struct PlaneRansacOptions {
  double inlier_m = 0.01;    ///< a point within this distance [m] of a plane supports it (the default inlier test)
  int iterations = 300;      ///< three-point hypotheses drawn
  std::uint64_t seed = 1;    ///< seeds the draws: the same points and seed give the same plane
  int score_stride = 1;      ///< hypotheses are scored on every score_stride-th point (refinement uses them all)
  /// > 0: the stride is raised to max(score_stride, points / max_scored_points), so that about this many points
  /// score each hypothesis however many there are; 0 = score_stride as given.
  int max_scored_points = 0;
  int refinements = 1;       ///< least-squares rounds, each on the inliers of the plane of the round before
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// How a caller adapts the RANSAC fit; every member is optional.
struct PlaneRansacHooks {
  /// Indices of the points the three points of a hypothesis are drawn from (empty = all points).
  std::vector<int> candidates;
  /// Sees each hypothesis (normal unit, offset = -normal . first point); may flip its sign; false rejects it.
  std::function<bool(Plane&)> accept;
  /// Whether point i supports `plane` (empty = |plane.distance(point i)| < inlier_m).
  std::function<bool(int i, const Plane& plane)> inlier;
};

struct PlaneRansacFit {
  Plane plane;                  ///< after the refinements (the best hypothesis if no round had 3 inliers)
  Plane hypothesis;             ///< the best hypothesis, before refinement
  int score = 0;                ///< the best hypothesis's inliers among the scored points (every score_stride-th)
  int hypothesis_inliers = 0;   ///< the best hypothesis's inliers among all points
  int inliers = 0;              ///< the final plane's inliers among all points
};

/// RANSAC: `iterations` hypotheses through three points drawn uniformly (with replacement) from the candidates by
/// core::Rng(seed); collinear draws (|cross| < 1e-9) are skipped, the rest passed to hooks.accept; the hypothesis
/// with the most inliers among the scored points wins (the first on ties). Then `refinements` rounds of
/// least_squares_plane on the current plane's inliers (a round with fewer than 3 stops), each normal turned to
/// the side of the plane before it. nullopt when no hypothesis was accepted. Throws clothsense::Error on invalid
/// options or a candidate index out of range.
std::optional<PlaneRansacFit> fit_plane_ransac(const std::vector<Eigen::Vector3d>& points,
                                               const PlaneRansacOptions& options, const PlaneRansacHooks& hooks = {});

/// The plane under an overhead depth image (the table under a pile or a cloth): fit_plane_ransac on the camera-frame
/// 3-D points of every stride_px-th pixel in x and y (from (0, 0)) with depth > 0 (`depth_m` CV_32F metres of
/// `camera`'s size), the fitted plane turned so that the camera centre lies on its positive side (plane.offset >= 0;
/// `hypothesis` is left as fitted). `points` (optional) receives the number of points sampled. nullopt with fewer
/// than 3 points or no plane. Callers check the depth image; throws clothsense::Error on invalid options.
std::optional<PlaneRansacFit> fit_depth_plane(const cv::Mat& depth_m, const core::Camera& camera, int stride_px,
                                              const PlaneRansacOptions& options, int* points = nullptr);

}  // namespace clothsense::geometry
