#pragma once
/// \file mesh_correspondence.hpp
/// Tying image points to the previous mesh for the correspondence term Psi_C [Diss §5.2.2.1, Eq. 5.11]: the
/// triangle id image of a projected mesh, and point pairs (previous -> current image position) turned into
/// correspondences. Shared by the feature matches (feature_correspondence.hpp) and the optical flow
/// (flow_correspondence.hpp).

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/tracking/energy_terms.hpp"

namespace clothsense::tracking {

/// Triangle id image of a mesh projected with `camera`: CV_32S, -1 where no triangle, else the face index.
cv::Mat triangle_id_image(const Eigen::Matrix3Xd& V, const std::vector<std::array<int, 3>>& faces,
                          const core::Camera& camera);

/// Point pairs (previous image position -> current image position) turned into Psi_C correspondences: the previous
/// point tied to its triangle of the projected previous mesh V_prev by barycentric coordinates [Diss Eq. 5.11]
/// (`ids` = triangle_id_image(V_prev, faces, camera)), its target the current point back-projected with the
/// current depth. Pairs whose previous point is on no triangle, whose current point is off `mask` (CV_8U, empty =
/// everywhere) or has no depth are dropped. Shared by the feature matches and the flow.
std::vector<Correspondence> correspondences_from_points(const std::vector<cv::Point2f>& previous,
                                                        const std::vector<cv::Point2f>& current, const cv::Mat& ids,
                                                        const Eigen::Matrix3Xd& V_prev,
                                                        const std::vector<std::array<int, 3>>& faces,
                                                        const core::Camera& camera, const cv::Mat& depth_m,
                                                        const cv::Mat& mask);

}  // namespace clothsense::tracking
