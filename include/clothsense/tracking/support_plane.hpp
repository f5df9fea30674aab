#pragma once
/// \file support_plane.hpp
/// The support plane under a held garment (the table) and the grasp points of the hands holding it, for the
/// tracker's segmentation and its reinitialisation after a release and regrasp [Diss §5.4.3].
///
/// Departure from Diss §5.4.3 ([Diss] reinitialises from a least-squares plane of "the 3D input data" alone): after
/// one hand lets go, the garment drapes onto the table in front of the camera, the table top near the garment's
/// depth joins the garment in the graph cut [Diss §5.4.1], and the least-squares plane (and the mesh rebuilt on
/// it) lands on the table. find_support_plane finds that table top by RANSAC among near-horizontal planes
/// (geometry::fit_plane_ransac); support_plane_mask marks the pixels on or below it, which segment_garment drops.
///
/// Usage: `if (auto p = find_support_plane(frame)) fg.setTo(0, support_plane_mask(frame, *p, 0.03));`

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::tracking {

struct SupportPlaneOptions {
  /// The support is horizontal in the world and the camera is upright (image rows run along the world's
  /// horizontal): a candidate plane's normal must lie within this angle of the camera's up direction (-y) [deg].
  /// The sensor of [Diss §5.5] looks at the held garment with a small downward pitch (ours: 15 degrees).
  double max_tilt_deg = 40;
  double inlier_m = 0.012;  ///< RANSAC inlier distance [m]: the sensor's depth noise at ~1.2 m plus margin
  /// RANSAC hypotheses (seeded: the same frame gives the same plane). Drawn from points whose local normal faces
  /// up, most of which lie on the table: a few dozen suffice.
  int iterations = 60;
  int stride_px = 4;        ///< sample every stride-th pixel in x and y
  /// Accept the best plane only with at least this fraction of the sampled valid pixels on it (a table top seen
  /// from the side covers several per cent of the image).
  double min_inlier_fraction = 0.03;
  double max_depth_m = 4.0;  ///< ignore readings beyond this [m] (walls)
  std::uint64_t seed = 1;    ///< RANSAC's generator
  std::optional<std::string> validate() const;
};

/// A plane in the camera frame: height(X) = normal . X + offset [m], normal of unit length pointing away from the
/// support toward the camera's side (offset > 0: the camera is above it).
struct SupportPlane {
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);
  double offset = 0;
  int inliers = 0;  ///< sampled pixels within inlier_m
  double height(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// The dominant near-horizontal plane of the frame below the camera: geometry::fit_plane_ransac on every stride-th
/// pixel's 3-D point, hypotheses drawn from the points whose local normal lies within max_tilt_deg of up, kept only
/// when near-horizontal with the camera above, scored on at most ~3000 of the points, an inlier within inlier_m
/// whose local normal lies within 25 degrees of the plane's; one least-squares refinement on every inlier. nullopt when no plane has enough support. Throws clothsense::Error on invalid
/// options or an invalid frame.
std::optional<SupportPlane> find_support_plane(const core::RgbdFrame& frame, const SupportPlaneOptions& options = {});

/// CV_8U, 255 where the pixel's 3-D point lies less than `margin_m` above the plane (cloth lying on the table, the
/// table itself, and everything under it); 0 elsewhere and where there is no depth. `within` (optional, CV_8U of
/// the frame's size): only its non-zero pixels are tested (the rest are 0).
cv::Mat support_plane_mask(const core::RgbdFrame& frame, const SupportPlane& plane, double margin_m,
                           const cv::Mat& within = {});

/// The grasp points of the hands holding the garment, as seen: each skin region (CV_8U `skin`, non-zero = skin)
/// of at least `min_pixels` whose dilation by `touch_px` covers at least 5 garment pixels with depth (CV_8U
/// `garment`) gives one grasp point: the per-coordinate median of those garment pixels' 3-D points (the garment
/// where the hand holds it). Sorted by image x (left first).
struct GraspPoint {
  Eigen::Vector2d pixel;    ///< mean of the contact pixels [px]
  Eigen::Vector3d point_m;  ///< camera frame [m]
  int skin_pixels = 0;      ///< size of the skin region
  int contact_pixels = 0;   ///< garment pixels with depth next to it
};
std::vector<GraspPoint> find_grasp_points(const core::RgbdFrame& frame, const cv::Mat& skin, const cv::Mat& garment,
                                          int min_pixels = 80, int touch_px = 6);

}  // namespace clothsense::tracking
