#pragma once
/// \file tracking_mesh.hpp
/// The triangle mesh that models a garment while it is tracked [Diss §5.1, §5.2.1, §5.4.2]: a hexagonal
/// grid of equilateral triangles laid over the first frame's mask (the canonical mesh V-hat), lifted to 3-D
/// from depth, with its boundary vertices and its collinear triplets E.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/mesh.hpp"

namespace clothsense::tracking {

struct TrackingMesh {
  Eigen::Matrix3Xd vertices;        ///< 3 x n, V = (v_1 .. v_n) in the camera frame [m]
  Eigen::Matrix2Xd canonical_px;    ///< 2 x n, the canonical mesh projected on the image plane [px]
  Eigen::Matrix2Xi lattice;         ///< 2 x n, integer lattice coordinates (a, b): p = origin + a e1 + b e2
  std::vector<std::array<int, 3>> faces;     ///< counter-clockwise in the image (y down)
  std::vector<std::array<int, 3>> triplets;  ///< E: (i, j, k), j the middle vertex [Diss §5.2.1, Fig. 5.2]
  std::vector<char> boundary;       ///< 1 = boundary vertex (on an edge of only one triangle)
  double edge_px = 0;               ///< triangle side in the canonical image [px]

  int size() const { return static_cast<int>(vertices.cols()); }
  std::vector<int> boundary_vertices() const;
  /// As a core::Mesh (float vertices, same faces) for PLY output.
  core::Mesh to_mesh() const;
};

struct MeshGeneratorOptions {
  double edge_px = 14.0;        ///< side of the equilateral triangles [px] (≈ 500 vertices on a 300x250 px garment)
  double min_coverage = 0.10;   ///< keep triangles covering MORE than this fraction of object [Diss §5.4.2]
  /// Vertices without a depth reading under them take the mean object depth within this radius [px]
  /// (fronto-parallel start [Diss §5.4.2]); if none, the mean depth of the whole mask.
  double lift_radius_px = 14.0;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// Mesh model generator [Diss §5.4.2]: a grid of equilateral triangles over the bounding box of `mask`
/// (CV_8U, non-zero = object); keeps every triangle with more than min_coverage of its area on the object,
/// the vertices those triangles use, lifted to 3-D by back-projecting the depth (CV_32F [m]) at each vertex.
/// Returns nullopt when the mask holds no triangle (nothing to track). Throws on bad sizes or types.
std::optional<TrackingMesh> generate_mesh(const cv::Mat& mask, const cv::Mat& depth_m, const core::Camera& camera,
                                          const MeshGeneratorOptions& options = {});

/// Fraction of the triangle (a, b, c) [px] covered by the mask, counted on a 4x4 sub-pixel grid of every pixel
/// the triangle touches (the pixel (x, y) is the unit square centred on (x, y)).
double triangle_coverage(const cv::Mat& mask, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& c);

/// Barycentric coordinates of the 2-D point p in the triangle (a, b, c) [Diss Eq. 5.11]; nullopt for a
/// degenerate triangle. beta sums to 1 and p = beta_i a + beta_j b + beta_k c.
std::optional<Eigen::Vector3d> barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace clothsense::tracking
