#pragma once
/// \file garment_segmentation.hpp
/// The garment mask the tracker works on [Diss §5.4.1]: a graph cut on depth and colour around the garment depth
/// mu_d, the skin detector's pixels pushed to the background; for the first frame (the one the mesh is generated on
/// [Diss §5.4.2]) with a central prior and re-cuts, for later frames with mu_d, sigma_t and the graph's region taken
/// from the tracked mesh.
///
/// Usage: `cv::Mat m0 = segment_first_frame(frame0, skin, options);`
///        `cv::Mat m = segment_tracked_frame(frame, skin, options, V, lost);`

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/segmentation/depth_graph_cut.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/support_plane.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {

class FrameCache;  // frame_cache.hpp

/// Garment segmentation used by the tracker [Diss §5.4.1]. Departures from [Diss] are marked; the measurements
/// behind them are in docs/results.md ("Tracking: why the departures").
/// FrameCache compares every field (same_options in frame_cache.cpp): a new field goes there too.
struct GarmentSegmentationOptions {
  /// The graph cut [Diss §5.4.1, Eq. 5.38]: sigma_t = 0.15 m in the first frame (a fronto-parallel garment, as the
  /// mesh generator assumes), later see adaptive_sigma_t.
  segmentation::DepthGraphCutOptions graph_cut;
  /// Departure from Diss §5.4.1 ([Diss] gives no value for sigma_t): after the first frame sigma_t =
  /// max(graph_cut.sigma_t_m, sigma_t_factor x half the 5-95 % range of the tracked mesh's vertex depths), so a
  /// garment turned out of plane stays inside |d - mu_d| < sigma_t sqrt(ln 2). false = graph_cut.sigma_t_m in
  /// every frame. Default true, factor 1.5.
  bool adaptive_sigma_t = true;
  double sigma_t_factor = 1.5;
  /// Departure from Diss §5.4.1: after the first frame mu_d is the mean depth of the tracked mesh, not the mean of
  /// the whole image (which lies between garment and background). false = [Diss]'s image mean in every frame.
  bool mu_from_mesh = true;
  /// Departure from Diss §5.4.1 (with mu_from_mesh): mu_d is the median of this frame's depth read at the tracked
  /// mesh's vertex projections (readings within mu_window_m of the mesh's mean depth), which follows a garment
  /// moving along the optical axis; the mesh's own depth lags it. false = the mesh's mean depth.
  bool mu_from_depth_under_mesh = true;
  double mu_window_m = 0.5;  ///< depth readings farther than this from the mesh's mean depth are ignored [m]
  double first_frame_mu_d_m = 0;  ///< mu_d for the first frame [m] (0 = [Diss]'s image mean)
  /// Departure from Diss §5.4.1 (segment_first_frame; 0 = [Diss]'s single cut): after the first frame's cut, cut
  /// again up to this many times with mu_d = the median depth of the mask and sigma_t widened so that the mask's
  /// 1-99 % depths plus first_frame_margin_m are garment, until the mask changes by less than 1 %. Keeps a long
  /// garment held by its top (pants, whose legs swing toward the camera) in one piece. Needs exclude_support: with
  /// the table joined to the first cut, the median depth would be the table's. Default 3.
  int first_frame_refinements = 3;
  double first_frame_margin_m = 0.05;  ///< how far in depth each re-cut may reach beyond the mask [m]
  /// Keep only one connected region (drops specks and clutter): the one overlapping the `prior` region most
  /// (the tracked mesh's projection after the first frame, the image centre in it), else the largest.
  bool largest_component = true;
  /// Speed option: after the first frame, build the graph only over the tracked mesh's image bounding box grown
  /// by this margin [px] (the garment moves little between frames). 0 = the whole image, as [Diss]. Default 48.
  int roi_margin_px = 48;
  /// Departure from Diss §5.4.1 / §5.4.3 (support_plane.hpp; [Diss] cuts by depth and colour alone): drop from the
  /// garment mask every pixel less than support_margin_m above the dominant near-horizontal plane (the table top,
  /// find_support_plane) before the connected region is chosen, so that a garment draped onto the table after a
  /// release is not joined to it. kAlways (default): in every frame. kWhileLost: only in the first frame and
  /// while the tracker is lost (segment_tracked_frame turns it off otherwise; segment_garment applies it whenever
  /// it is not kOff). kOff = [Diss].
  enum class SupportExclusion { kOff, kWhileLost, kAlways };
  SupportExclusion exclude_support = SupportExclusion::kAlways;
  SupportPlaneOptions support_plane;
  double support_margin_m = 0.03;  ///< cloth lying on the table (a few mm) and the table's depth noise [m]
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// The garment mask (CV_8U, 255 = garment) of a frame [Diss §5.4.1]: graph cut on depth and colour with the skin
/// detector's pixels pushed to the background, then (departures) the support plane dropped and one connected region
/// kept (GarmentSegmentationOptions). `skin` may be null (no skin detection). `mu_d_m` [m] overrides the options'
/// mu_d when > 0; `roi` (optional) limits the graph to a rectangle. `prior` (optional, CV_8U of the frame's size):
/// where the garment is expected; with largest_component the region overlapping it most is kept (the largest if
/// none does). `cache` (optional): the frame's skin mask and support plane taken from it (the same result).
/// Throws clothsense::Error on invalid options, frame or prior.
cv::Mat segment_garment(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                        const GarmentSegmentationOptions& options, double mu_d_m = 0, const cv::Rect& roi = {},
                        const cv::Mat& prior = {}, FrameCache* cache = nullptr);

/// The garment mask of a sequence's first frame, the one the mesh is generated on [Diss §5.4.2]: segment_garment
/// with mu_d = options.first_frame_mu_d_m (0 = [Diss]'s image mean) and the central prior, then the
/// first_frame_refinements. MeshTracker::start (and track() on a tracker's first frame) segments with it.
/// `cache` (optional): as segment_garment's.
cv::Mat segment_first_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                            const GarmentSegmentationOptions& options, FrameCache* cache = nullptr);

/// Departure from Diss §5.4.1 (an option for callers, TrackerStartOptions::adapt_skin_weight; [Diss]'s detector is
/// trained once, on hand-labelled images): a copy of `skin` that has also seen the first frame's central ninth as
/// not-skin, `weight` times (in [1, 1000], default 4). The camera faces the held garment and the hands hold its top
/// corners, so the centre is garment; a garment whose colour lies in the skin chroma range is then no longer cut
/// away with the hands. A large weight lets the hands join the garment. Returns `skin` itself when it is null or
/// untrained.
std::shared_ptr<const segmentation::SkinDetector> adapt_skin_to_first_frame(
    const std::shared_ptr<const segmentation::SkinDetector>& skin, const core::RgbdFrame& frame, int weight = 4);

/// The central ninth of the image as a CV_8U prior (255 inside) for the first frame's cut: the camera faces the
/// held garment.
cv::Mat central_prior(const cv::Size& size);
/// The median valid depth [m] of the central ninth of the image: the first frame's mu_d when the camera faces the
/// held garment (TrackerStartOptions::FirstFrameMu::kCentralDepth). 0 without any valid depth there. `exclude`
/// (optional, CV_8U of the frame's size): pixels left out, e.g. support_pixels() (the table seen between a pair of
/// pants' legs).
double central_depth_m(const core::RgbdFrame& frame, const cv::Mat& exclude = {});
/// The pixels segment_garment drops as support (GarmentSegmentationOptions::exclude_support): CV_8U, 255 on or
/// under the support plane; empty when the option is kOff or no plane is found. `cache` (optional): the plane and
/// its pixels taken from it (a copy is returned).
cv::Mat support_pixels(const core::RgbdFrame& frame, const GarmentSegmentationOptions& options,
                       FrameCache* cache = nullptr);

// ------------------------------------------------------------------------------------- frames after the first
/// mu_d [m] for a frame after the first, from the tracked mesh V (3 x n, camera frame): with mu_from_mesh the mesh's
/// mean depth, and with mu_from_depth_under_mesh the median of this frame's depth read at V's projections (only
/// readings within mu_window_m of that mean; used when at least a quarter of the vertices read one). 0 (= [Diss]'s
/// image mean) when mu_from_mesh is off.
double tracked_mu_d_m(const core::RgbdFrame& frame, const Eigen::Matrix3Xd& V,
                      const GarmentSegmentationOptions& options);

/// The graph's region for a frame after the first (GarmentSegmentationOptions::roi_margin_px): the bounding box of
/// V's projection grown by `margin_px` [px], clipped to the image. Empty (= the whole image) when margin_px is 0 or
/// no vertex lies in front of the camera.
cv::Rect tracked_roi(const Eigen::Matrix3Xd& V, const core::RgbdFrame& frame, int margin_px);

/// The segmentation options for a frame after the first: exclude_support kWhileLost becomes kOff unless `lost`;
/// with adaptive_sigma_t, sigma_t = max(graph_cut.sigma_t_m, sigma_t_factor x half the 5-95 % range of V's depths).
GarmentSegmentationOptions tracked_frame_options(const GarmentSegmentationOptions& options, const Eigen::Matrix3Xd& V,
                                                 bool lost);

/// A frame's garment mask (CV_8U, 255 = garment) and the mu_d [m] its cut used (0 = [Diss]'s image mean).
struct TrackedSegmentation {
  cv::Mat mask;
  double mu_d_m = 0;
};
/// The garment mask of a frame after the first [Diss §5.4.1]: segment_garment with mu_d = tracked_mu_d_m, the
/// options of tracked_frame_options, the graph over tracked_roi (the whole image while `lost`) and the mesh's
/// projection as the prior. What MeshTracker::track(frame) uses after the first frame. `cache` (optional): as
/// segment_garment's.
TrackedSegmentation segment_tracked_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                                          const GarmentSegmentationOptions& options, const TrackingMesh& mesh,
                                          bool lost, FrameCache* cache = nullptr);

}  // namespace clothsense::tracking
