#pragma once
/// \file flow_correspondence.hpp
/// Dense correspondences for the correspondence term, from pyramidal Lucas-Kanade optical flow [Bouguet00]
/// (OpenCV's calcOpticalFlowPyrLK) instead of matched features.
///
/// Departure from Diss §5.2.2.2 (an option, `TrackerOptions::correspondence_source`; [Diss]'s SURF-like
/// feature matching stays the default): [Diss] ties sparse matched features to the mesh; tens of them, partly
/// wrong, let the vertices slide along the cloth. Here a regular grid of points over the
/// previous mesh's projection (one per mesh edge length by default, i.e. about one per vertex) is followed by
/// optical flow from the previous colour frame to the current one and kept only where the flow is
/// well-conditioned (LK's minimum eigenvalue) and consistent forward and backward. Each kept point is tied to
/// its triangle of the previous mesh by barycentric coordinates exactly as a matched feature is [Diss Eq. 5.11],
/// and its target is the flowed point back-projected with the current depth, so Psi_C keeps its form
/// [Diss Eqs. 5.12-5.13].

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/tracking/energy_terms.hpp"
#include "clothsense/tracking/mesh_correspondence.hpp"

namespace clothsense::tracking {

/// How the correspondences of Psi_C are found.
enum class CorrespondenceSource {
  kFeatures,  ///< [Diss §5.2.2.2]: detected features matched by descriptor distance (see feature_correspondence.hpp)
  kFlow,      ///< Departure (an option): a grid of points followed by optical flow (this file)
};
/// "features" / "flow" -> source; throws clothsense::Error for anything else.
CorrespondenceSource correspondence_source_from_string(const std::string& name);
std::string to_string(CorrespondenceSource source);

struct FlowOptions {
  double spacing_px = 0;         ///< grid spacing over the previous mesh's projection [px]; 0 = one mesh edge length
  int window_px = 21;            ///< LK window side [px] (odd)
  int pyramid_levels = 3;        ///< LK pyramid levels above the full image (reach ~ window x 2^levels / 2)
  double max_forward_backward_px = 1.0;  ///< a point flowed forward then back must land this close [px]
  /// LK's minimum eigenvalue of the spatial gradient matrix (OpenCV's minEigThreshold, per pixel of the window):
  /// points on textureless cloth fall below it and are dropped.
  double min_eigenvalue = 1e-3;
  double max_motion_px = 40.0;   ///< flows longer than this (beyond the global guess) are dropped [px]
  /// Coarse to fine for motion beyond LK's reach: when fewer than a quarter of the points survive the flow and the
  /// garment mask's centroid moved more than this between the frames [px], the flow is run again with every point
  /// starting from that shift (max_motion_px then bounds the flow beyond it), and the run keeping more points wins.
  /// A real garment moved 24 cm between two frames is ~120 px at 1 m: every flow was dropped. 0 = never.
  double global_guess_px = 20.0;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// What flow_correspondences did, for logs and tests.
struct FlowStats {
  int seeded = 0;      ///< grid points on the previous mesh and mask
  int tracked = 0;     ///< found by LK forward and backward
  int consistent = 0;  ///< within max_forward_backward_px and max_motion_px
  int kept = 0;        ///< tied to a triangle with a depth reading on the current mask
  cv::Point2f guess_px{0, 0};  ///< the garment's shift the kept flow started from ((0, 0): the plain flow was kept)
};

/// Dense Psi_C correspondences by optical flow (see the file comment). `previous_image` and `current_image`: BGR
/// or grey of the camera's size; `previous_mask`: CV_8U garment mask of the previous frame (empty = the mesh's
/// projection only); `mask`: the current garment mask. `edge_px`: the mesh's edge length in the image, the
/// default grid spacing. Throws clothsense::Error on mismatched sizes or invalid options.
std::vector<Correspondence> flow_correspondences(const cv::Mat& previous_image, const cv::Mat& current_image,
                                                 const cv::Mat& previous_mask, const Eigen::Matrix3Xd& V_prev,
                                                 const std::vector<std::array<int, 3>>& faces, double edge_px,
                                                 const core::Camera& camera, const cv::Mat& depth_m,
                                                 const cv::Mat& mask, const FlowOptions& options,
                                                 FlowStats* stats = nullptr);

}  // namespace clothsense::tracking
