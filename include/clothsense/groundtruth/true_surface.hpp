#pragma once
/// \file true_surface.hpp
/// The true garment surface of a simulated frame and the nearest point on it, for the tracking scores of the pose
/// experiment and the demo.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "clothsense/geometry/kdtree.hpp"

namespace clothsense::groundtruth {

// Closest point on triangle (a, b, c) to p, as barycentric coordinates [Ericson05, §5.1.5].
Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c);

// A triangle mesh [m] with what nearest_on_surface needs.
struct TrueSurface {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  std::vector<std::vector<int>> faces_of;  // per vertex, the faces using it
  double max_edge_m = 0;
  std::shared_ptr<const geometry::KdTree3> tree;  // over v
  // Throws clothsense::Error naming `where` if a face indexes no vertex.
  TrueSurface(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<int, 3>> faces, const std::string& where);
};

// A point of the surface: face, barycentric coordinates, position.
struct SurfacePoint {
  int face = 0;
  Eigen::Vector3d beta{1, 0, 0};
  Eigen::Vector3d point{0, 0, 0};
};
// The surface point nearest to p (exact; p itself on face 0 if the surface has no face).
SurfacePoint nearest_on_surface(const Eigen::Vector3d& p, const TrueSurface& s);
// The position of a surface point of an earlier frame on this frame's surface (same topology).
Eigen::Vector3d position(const SurfacePoint& a, const TrueSurface& s);
// RMS over the columns of V of the distance to the surface [m]; NaN without vertices or faces.
double surface_rms_m(const Eigen::Matrix3Xd& V, const TrueSurface& s);

}  // namespace clothsense::groundtruth
