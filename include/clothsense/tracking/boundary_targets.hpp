#pragma once
/// \file boundary_targets.hpp
/// Data of the boundary term [Diss §5.2.4, Eq. 5.15]: the object's contour from the segmentation mask as
/// 3-D boundary points G, and the pairs (v_i, g_d(v_i)) and (v_d(g_i), g_i) of the two sums, with the
/// extended variant of [Diss Fig. 5.5] (pull toward the nearest centroid of a group of contour pixels).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/tracking/energy_terms.hpp"

namespace clothsense::tracking {

enum class BoundaryVariant {
  kNearestPoint,      ///< [Diss Eq. 5.15] as in [Diss ref. 107]: nearest contour point / nearest vertex
  kContourCentroids,  ///< [Diss Fig. 5.5, right]: the contour cut into groups; pull toward the nearest group centroid
};

/// Boundary points G: pixels along the outer contours of the mask and their 3-D points.
struct BoundaryContour {
  std::vector<Eigen::Vector2d> px;        ///< image position [px]
  std::vector<Eigen::Vector3d> points_m;  ///< back-projected with the object's depth near the pixel [m]
  std::vector<int> contour;               ///< which contour each point lies on (points are in contour order)
  std::size_t size() const { return px.size(); }
};

/// Every `step_px`-th pixel of each outer contour of `mask` (CV_8U) at least `min_length_px` long. A point's
/// depth is the median of the valid object depth (CV_32F, where mask is set) in a 5x5 window; points with
/// none are dropped.
BoundaryContour extract_boundary(const cv::Mat& mask, const cv::Mat& depth_m, const core::Camera& camera,
                                 int step_px, int min_length_px = 20);

/// [Diss Fig. 5.5] Cuts each contour into consecutive groups of (about) equal length, `groups` in all
/// (shared among contours by length), and returns the groups' centroids (2-D and 3-D).
BoundaryContour contour_centroids(const BoundaryContour& contour, int groups);

/// The pairs of [Diss Eq. 5.15] for the mesh V: for each boundary vertex its nearest boundary point, and for
/// each boundary point its nearest boundary vertex (nearest = in the image, after projection with `camera`).
std::vector<BoundaryPair> boundary_pairs(const Eigen::Matrix3Xd& V, const std::vector<int>& boundary_vertices,
                                         const BoundaryContour& G, const core::Camera& camera);

}  // namespace clothsense::tracking
