#pragma once
/// \file pile_analysis.hpp
/// Which item of a pile is on top, and where to grasp it [Diss §3.2.1–3.2.3]: segment the overhead image, keep the
/// foreground segments, rank them by mean disparity (or height, for RGB-D), take the innermost point of the top one.
/// [Diss]'s foreground is the segments that do not touch the border (PileAnalysisOptions::diss()); by default an
/// RGB-D frame's foreground is the segments above the support plane, which may touch the border (a pile larger than
/// the view is normal).

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/geometry/plane_fit.hpp"
#include "clothsense/isolation/grasp_point.hpp"
#include "clothsense/isolation/overhead_sensor.hpp"
#include "clothsense/segmentation/foreground_regions.hpp"
#include "clothsense/segmentation/graph_segmentation.hpp"
#include "clothsense/stereo/block_matching.hpp"

namespace clothsense::isolation {

/// Beyond [Diss], RGB-D only: the foreground is what lies above the support plane (the table) instead of the segments
/// off the image border [Diss §3.2.1]. The plane is the world's z = 0 when the camera pose is known, else fitted to
/// the depth by RANSAC (geometry::fit_plane_ransac, as unfolding::fit_table_plane does).
struct SupportForegroundOptions {
  bool enabled = true;            ///< false: [Diss §3.2.1]'s border rule for RGB-D frames too
  /// A depth pixel this far above the support plane is on the pile [m]. A flat garment at 1.1–1.3 m is a few mm
  /// above the table, about one Kinect depth step there (~4 mm at 1.2 m); the floor of the CloPeMa frames is flat to
  /// a few mm after the fit.
  double min_height_m = 0.003;
  /// A segment is foreground when at least this fraction of its depth pixels lies min_height_m above the plane.
  double min_above_fraction = 0.5;
  /// Smallest foreground region ranked, fraction of the image. Replaces min_region_fraction on this path: touching
  /// the border is allowed here, so seams, stitches and labels of the garment are foreground too, and a grasp
  /// region should hold a gripper (0.2 % of 640x480 is a 28 px square, ~5 cm at 1.2 m).
  double min_region_fraction = 0.002;
  /// Ranked regions must also hold a disc of this radius [m] (clearance_px z / fx at the region's mean depth; a gripper
  /// grasping at the region's innermost point needs about this much cloth around it) beside
  /// min_clearance_px: the strips of blended colour along a garment's edge are 1–2 px wide at the segmentation's
  /// 320 px, so their width in image pixels grows with the image (7 px at 1280x1024), while a gripper's does not.
  double min_clearance_m = 0.015;
  // The fit, when no pose is given (unfolding::TablePlaneOptions's values; hypotheses scored on ~3000 of the points):
  double inlier_m = 0.01;             ///< RANSAC inlier distance [m]
  int iterations = 300;               ///< RANSAC hypotheses
  int stride_px = 4;                  ///< fit on every stride-th pixel in x and y (of a 640-wide image; scaled)
  std::uint64_t seed = 1;             ///< seeds the RANSAC draws
  /// No plane is accepted with fewer inliers (fraction of the sampled depth pixels); then every segment with depth is
  /// foreground (no table in view: the pile fills it), ranked by minus its mean depth.
  double min_inlier_fraction = 0.2;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// The stereo options of the defaults: [Diss §3.2.2]'s 11x11 SAD, gain matching and left-right check on StereoBM, with
/// its uniqueness test (15 %) and speckle filter (regions < 100 px within 2 px) on.
stereo::BlockMatchingOptions filtered_stereo_options();

/// Settings of the pile analysis. Default-constructed: the best method measured (the isolation experiment's
/// "guarded" variant: clearance guard and texture threshold, plus the support-plane foreground for RGB-D);
/// diss(): [Diss §3.2] exactly.
struct PileAnalysisOptions {
  segmentation::GraphSegmentationOptions segmentation;  ///< [Diss §3.2.1]: k = 500 at 320x240
  /// SAD matcher [Diss §3.2.2] on StereoBM, filtered (diss(): unfiltered). Its disparity range is replaced by the
  /// calibration's when `use_rig_range`.
  stereo::BlockMatchingOptions stereo = filtered_stereo_options();
  /// Search the calibration's min_disparity / num_disparities (for bm and sgbm widened to a multiple of 16, toward
  /// smaller disparities where there is room).
  bool use_rig_range = true;
  double min_region_fraction = 0.0004; ///< regions ranked must exceed 0.04 % of the image [Diss §3.2.2]
  /// Regions ranked need at least this many pixels with a disparity (depth); [Diss §3.2.2] averages "all the pixels
  /// in the region" and names no minimum, so 1.
  int min_valid_px = 1;
  /// Beyond [Diss]: regions whose innermost pixel lies closer than this to their boundary [px] (thin strips) are not
  /// ranked. The graph-based segmentation leaves one- or two-pixel strips of blended colour along edges; a strip
  /// along an item that touches the border inherits that item's height and can win the ranking. 0 = off ([Diss]).
  double min_clearance_px = 3;
  BoundaryDistance grasp_distance = BoundaryDistance::kChamfer;  ///< [Diss §3.2.3]: chamfering
  /// Side [px] of the window around the grasp pixel whose median disparity (depth) gives the grasp depth; the
  /// region's mean is used when the window holds none. Our choice: [Diss §3.2.4] only says "the estimated height".
  int grasp_window_px = 11;
  /// Run the segmentation on a second thread while the stereo matcher runs (the two are independent; same result).
  bool parallel_stages = true;
  SupportForegroundOptions support;  ///< RGB-D foreground above the support plane (beyond [Diss]; off in diss())

  /// [Diss §3.2]'s method exactly: k = 500 at 320x240 (§3.2.1), foreground = segments off the border (§3.2.1), 11x11
  /// SAD with gain matching and left-right check, no texture threshold (§3.2.2), regions over 0.04 % of the image
  /// ranked by mean disparity, no clearance guard (§3.2.2), chamfer grasp point (§3.2.3).
  static PileAnalysisOptions diss();
  std::optional<std::string> validate() const;  ///< nullopt = valid (checks the nested options too)
};

/// A foreground region with its relative height.
struct RankedRegion {
  segmentation::Region region;
  int valid_px = 0;                 ///< pixels with a disparity (stereo) or depth (RGB-D)
  /// Stereo: mean disparity of the valid pixels [px] — [Diss §3.2.2]'s relative height. RGB-D: 0.
  double mean_disparity_px = 0;
  double mean_depth_m = 0;          ///< depth along the optical axis [m] (stereo: f B / mean disparity)
  std::optional<double> mean_height_m;  ///< height above the table [m] when the camera pose is known
  /// What is ranked, larger = higher: the mean disparity (stereo); the mean height, else minus the mean depth (RGB-D).
  double score = 0;
  double clearance_px = 0;          ///< distance of the region's innermost pixel to its boundary [px]
  /// area > min_region_fraction of the image, valid_px >= min_valid_px and clearance_px >= min_clearance_px (with the
  /// support-plane foreground: support.min_region_fraction, and also support.min_clearance_m)
  bool eligible = false;
  /// With the support-plane foreground: fraction of the valid pixels higher than support.min_height_m above it.
  std::optional<double> above_fraction;
};

/// Where the support plane of an RGB-D analysis came from.
enum class SupportSource {
  kNone,    ///< no plane: stereo, or RGB-D without a pose and without a fit (diss(), or no plane found)
  kPose,    ///< the world's z = 0 plane of the given T_world_camera
  kFitted,  ///< fitted to the depth (no pose given, support.enabled)
};

/// Why an analysis has no top item.
enum class NoTopReason {
  kNone,           ///< there is a top item
  kNoForeground,   ///< no segment is foreground (every one touches the border / none is above the support plane)
  kTooSmall,       ///< every foreground region is at most the minimum size
  kNoDepth,        ///< no foreground region of the minimum size has min_valid_px pixels with depth (disparity)
  kTooThin,        ///< every remaining region is thinner than min_clearance_px
};
const char* no_top_reason_key(NoTopReason reason);  ///< "no_foreground", "too_small", ... ("" for kNone)

/// The grasp point of the top region [Diss §3.2.3].
struct PileGrasp {
  cv::Point pixel;                            ///< (x, y) in the overhead (left) image [px]
  double clearance_px = 0;                    ///< distance to the region boundary [px]
  double depth_m = 0;                         ///< estimated depth of the cloth there [m]
  Eigen::Vector3d point_camera_m = Eigen::Vector3d::Zero();  ///< camera frame (x right, y down, z forward)
  std::optional<Eigen::Vector3d> point_world_m;              ///< world frame when the pose is known
};

struct PileAnalysis {
  segmentation::Segmentation segmentation;
  std::vector<RankedRegion> regions;          ///< the foreground regions, in label order
  std::optional<std::size_t> top;             ///< index into `regions` of the top item; nullopt if none is eligible
  std::optional<PileGrasp> grasp;             ///< set with `top`
  stereo::DisparityMap disparity;             ///< stereo path only
  double largest_region_fraction = 0;         ///< largest foreground region / image pixels (stop test, [Diss §3.2.4])
  double image_px = 0;                        ///< pixels in the image
  SupportSource support_source = SupportSource::kNone;
  /// The support plane in the camera frame, distance() = height above it [m] (set unless support_source is kNone).
  std::optional<geometry::Plane> support_plane_camera;
  std::optional<double> support_inlier_fraction;  ///< of the sampled depth pixels, when fitted
  NoTopReason no_top = NoTopReason::kNone;
  std::string no_top_message;                 ///< one sentence saying why there is no top item ("" with a top)

  const RankedRegion* top_region() const { return top ? &regions[*top] : nullptr; }
};

/// Stereo path [Diss §3.2]. `left`/`right` BGR or grey, the calibration's size. Throws clothsense::Error on bad input.
PileAnalysis analyze_stereo_pile(const cv::Mat& left, const cv::Mat& right, const stereo::StereoCalibration& calibration,
                                 const PileAnalysisOptions& options = {});

/// RGB-D path (an option beside [Diss]): heights straight from depth. `T_world_camera` turns depth into height above
/// the table; without it the support plane is fitted to the depth (options.support), and without a plane (none
/// found, or support.enabled false) regions are ranked by minus their mean depth (none found: every segment with
/// depth is foreground). Throws clothsense::Error on bad input.
PileAnalysis analyze_rgbd_pile(const core::RgbdFrame& frame, const std::optional<Eigen::Isometry3d>& T_world_camera,
                               const PileAnalysisOptions& options = {});

/// Whichever path the images call for.
PileAnalysis analyze_pile(const OverheadImages& images, const PileAnalysisOptions& options = {});

/// The [Diss Fig. 3.20] picture of an analysis: `image` with region boundaries, the top region tinted and the grasp
/// point as a red dot.
cv::Mat draw_pile_analysis(const cv::Mat& image, const PileAnalysis& analysis);

}  // namespace clothsense::isolation
