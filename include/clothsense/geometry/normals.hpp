#pragma once
/// \file normals.hpp
/// Surface normals of a point cloud by principal component analysis of each point's neighbourhood,
/// oriented toward a viewpoint.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/geometry/kdtree.hpp"
#include "clothsense/geometry/pixel_grid.hpp"

namespace clothsense::geometry {

struct NormalOptions {
  /// Neighbourhood: the k nearest points (the point itself included) when radius_m == 0 ...
  int k = 10;
  /// ... else every point within radius_m [m] (at most max_neighbours of them, 0 = no cap).
  double radius_m = 0.0;
  int max_neighbours = 0;
  /// Fewer neighbours than this leave the normal undefined (NaN).
  int min_neighbours = 3;
  /// Normals point toward this point (camera frame: the camera centre is the origin) [m].
  Eigen::Vector3f viewpoint_m = Eigen::Vector3f::Zero();

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// One normal per point, unit length, n . (viewpoint - p) >= 0; NaN where undefined (too few
/// neighbours or a degenerate neighbourhood).
struct Normals {
  std::vector<Eigen::Vector3f> normals;
  /// Surface variation lambda_0 / (lambda_0 + lambda_1 + lambda_2) of the neighbourhood's covariance
  /// (0 on a plane, 1/3 for isotropic scatter); NaN where the normal is undefined.
  std::vector<float> curvature;
  std::size_t valid_count = 0;

  std::size_t size() const { return normals.size(); }
  bool valid(std::size_t i) const { return normals[i].allFinite(); }
};

/// Normals of `tree.points()`: the eigenvector of the smallest eigenvalue of the neighbourhood's
/// covariance C = 1/n sum (p_i - mean)(p_i - mean)^T, flipped toward the viewpoint.
/// Throws clothsense::Error on invalid options.
Normals estimate_normals(const KdTree3& tree, const NormalOptions& options = {});

/// The same rule with the neighbourhoods of an organised cloud's pixel grid (the same sets as the
/// kd-tree's up to the order of equal distances, so the same normals up to float rounding).
Normals estimate_normals(const PixelGrid& grid, const NormalOptions& options = {});

/// The normal of the neighbourhood of an arbitrary `query` point (not necessarily in the set), by
/// the same rule; std::nullopt when undefined.
std::optional<Eigen::Vector3f> estimate_normal_at(const KdTree3& tree, const Eigen::Vector3f& query,
                                                  const NormalOptions& options = {});

/// The same without a tree: the neighbourhood by brute force over `points` (one query's worth of
/// work, O(points)), ties by index.
std::optional<Eigen::Vector3f> estimate_normal_at(const std::vector<Eigen::Vector3f>& points,
                                                  const Eigen::Vector3f& query, const NormalOptions& options = {});

}  // namespace clothsense::geometry
