#pragma once
/// \file pile_analysis.hpp
/// Which item of a pile is on top, and where to grasp it [Diss §3.2.1–3.2.3]: segment the overhead image, keep the
/// segments that do not touch the border, rank them by mean disparity (or height, for RGB-D), take the innermost
/// point of the top one.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/isolation/grasp_point.hpp"
#include "clothsense/isolation/overhead_sensor.hpp"
#include "clothsense/segmentation/foreground_regions.hpp"
#include "clothsense/segmentation/graph_segmentation.hpp"
#include "clothsense/stereo/block_matching.hpp"

namespace clothsense::isolation {

struct PileAnalysisOptions {
  segmentation::GraphSegmentationOptions segmentation;  ///< [Diss §3.2.1]: k = 500 at 320x240
  /// SAD matcher [Diss §3.2.2]. Its disparity range is replaced by the calibration's when `use_rig_range`.
  stereo::BlockMatchingOptions stereo;
  bool use_rig_range = true;           ///< search the calibration's min_disparity / num_disparities
  double min_region_fraction = 0.0004; ///< regions ranked must exceed 0.04 % of the image [Diss §3.2.2]
  /// Regions ranked need at least this many pixels with a disparity (depth); [Diss §3.2.2] averages "all the pixels
  /// in the region" and names no minimum, so 1.
  int min_valid_px = 1;
  /// Beyond [Diss]: regions whose innermost pixel lies closer than this to their boundary [px] (thin strips) are not
  /// ranked. The graph-based segmentation leaves one- or two-pixel strips of blended colour along edges; a strip
  /// along an item that touches the border inherits that item's height and can win the ranking. 0 = off ([Diss]).
  double min_clearance_px = 0;
  BoundaryDistance grasp_distance = BoundaryDistance::kChamfer;  ///< [Diss §3.2.3]: chamfering
  /// Side [px] of the window around the grasp pixel whose median disparity (depth) gives the grasp depth; the
  /// region's mean is used when the window holds none. Our choice: [Diss §3.2.4] only says "the estimated height".
  int grasp_window_px = 11;
  /// Run the segmentation on a second thread while the stereo matcher runs (the two are independent; same result).
  bool parallel_stages = true;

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
  /// area > min_region_fraction of the image, valid_px >= min_valid_px and clearance_px >= min_clearance_px
  bool eligible = false;
};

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

  const RankedRegion* top_region() const { return top ? &regions[*top] : nullptr; }
};

/// Stereo path [Diss §3.2]. `left`/`right` BGR or grey, the calibration's size. Throws clothsense::Error on bad input.
PileAnalysis analyze_stereo_pile(const cv::Mat& left, const cv::Mat& right, const stereo::StereoCalibration& calibration,
                                 const PileAnalysisOptions& options = {});

/// RGB-D path (an option beside [Diss]): heights straight from depth. `T_world_camera` turns depth into height above
/// the table; without it regions are ranked by minus their mean depth. Throws clothsense::Error on bad input.
PileAnalysis analyze_rgbd_pile(const core::RgbdFrame& frame, const std::optional<Eigen::Isometry3d>& T_world_camera,
                               const PileAnalysisOptions& options = {});

/// Whichever path the images call for.
PileAnalysis analyze_pile(const OverheadImages& images, const PileAnalysisOptions& options = {});

/// The [Diss Fig. 3.20] picture of an analysis: `image` with region boundaries, the top region tinted and the grasp
/// point as a red dot.
cv::Mat draw_pile_analysis(const cv::Mat& image, const PileAnalysis& analysis);

}  // namespace clothsense::isolation
