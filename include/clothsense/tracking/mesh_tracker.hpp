#pragma once
/// \file mesh_tracker.hpp
/// Tracking the 3-D shape of a deforming garment in RGB-D video [Diss ch. 5, Fig. A.5]: per frame, segment the
/// garment (graph cut + skin detector [Diss §5.4.1]), match features to the previous frame, and minimise
///   Psi(V) = Psi_S + lambda_C Psi_C + lambda_D Psi_D + lambda_B Psi_B          [Diss Eq. 5.2]
/// by the semi-implicit scheme [Diss Eqs. 5.32–5.37]
///   (K + alpha I) X_t = alpha X_{t-1} + forces_X(V_{t-1})     (same for Y and Z)
/// with (K + alpha I) factorised once per mesh (sparse Cholesky) and only back-substituted per iteration.
/// When the data collapses (a hand releases the garment) the frame is marked lost; when it returns the mesh is
/// reinitialised from the canonical model rotated onto a least-squares plane [Diss §5.4.3].
///
/// Usage: `MeshTracker tracker(mesh, options); for (frame : video) results.push_back(tracker.track(frame));`

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/segmentation/depth_graph_cut.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/boundary_targets.hpp"
#include "clothsense/tracking/feature_correspondence.hpp"
#include "clothsense/tracking/flow_correspondence.hpp"
#include "clothsense/tracking/rigid_prediction.hpp"
#include "clothsense/tracking/support_plane.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {

/// The energy terms switched on; S (smoothness) is always on.
struct EnergyVariant {
  bool correspondence = true;  ///< Psi_C
  bool depth = true;           ///< Psi_D
  bool boundary = true;        ///< Psi_B
  /// "S+D+C", "S+D+B", "S+D+C+B" (Table 5.1), also "S+C", "S+D", "S+C+B", "S+B"; throws on anything else.
  static EnergyVariant parse(const std::string& name);
  std::string name() const;
};

/// Garment segmentation used by the tracker [Diss §5.4.1].
struct GarmentSegmentationOptions {
  /// The graph cut [Diss §5.4.1]; sigma_t = 0.15 m in the first frame (a fronto-parallel garment, as the mesh
  /// generator assumes), then see adaptive_sigma_t.
  segmentation::DepthGraphCutOptions graph_cut;
  /// Departure from Diss §5.4.1 ([Diss] calls sigma_t "the deviation at which the object moves within the depth
  /// image" and gives no value): after the first frame sigma_t = max(graph_cut.sigma_t_m, sigma_t_factor x half the
  /// 5-95 % range of the tracked mesh's vertex depths). With w_sink = 1 - w_source a pixel is garment only while
  /// |d - mu_d| < 0.83 sigma_t; a shirt turned out of plane spans about +-0.16 m, and a fixed 0.15 m cut it in half
  /// (15 of 30 out-of-plane frames lost, issue 9), while a fixed 0.3 m joined the table to a garment hanging onto it
  /// after a release (regrasp sequence). false = graph_cut.sigma_t_m in every frame.
  bool adaptive_sigma_t = true;
  double sigma_t_factor = 1.5;
  /// Departure from Diss §5.4.1: mu_d is the mean depth of the tracked mesh (after the first frame) rather than
  /// the mean of the whole image, which lies between garment and background whenever the background has depth.
  /// false = [Diss]'s image mean in every frame.
  bool mu_from_mesh = true;
  /// Departure from Diss §5.4.1 (used when mu_from_mesh): mu_d is the median of the current frame's depth read at
  /// the tracked mesh's vertex projections (readings within mu_window_m of the mesh's mean depth), not the mean
  /// depth of the mesh itself. The mesh's own depth lags a garment moving toward or away from the camera by
  /// several centimetres per frame, and with sigma_t = 0.15 m that lag cut the nearer half of the garment off
  /// (scale sequence, issue 9). false = the mesh's mean depth.
  bool mu_from_depth_under_mesh = true;
  double mu_window_m = 0.5;  ///< depth readings farther than this from the mesh's mean depth are ignored [m]
  double first_frame_mu_d_m = 0;  ///< mu_d for the first frame (0 = [Diss]'s image mean)
  /// Departure from Diss §5.4.1 (used by segment_first_frame; 0 = off = [Diss]'s single cut): after the first
  /// frame's cut, cut again up to this many times with mu_d = the median depth of the mask and sigma_t widened so
  /// that the mask's depths plus first_frame_margin_m are garment, until the mask changes by less than 1 %. A long garment
  /// held up by its top (pants: waist 0.2 m farther than the legs, which swing toward the camera) is otherwise cut
  /// in two by the 0.15 m sigma_t, and the mesh is generated on the wrong half (issue 9). Needs the table excluded
  /// (exclude_support): with a table top joined to the first cut, the median depth is the table's and the re-cut
  /// keeps the table alone.
  int first_frame_refinements = 3;
  double first_frame_margin_m = 0.05;  ///< how far in depth each re-cut may reach beyond the mask [m]
  /// Keep only one connected region (drops specks and clutter): the one overlapping the `prior` region most
  /// (the tracked mesh's projection after the first frame), else the largest.
  bool largest_component = true;
  /// Speed option: after the first frame, build the graph only over the tracked mesh's image bounding box grown
  /// by this margin [px] (the garment moves little between frames). 0 = the whole image, as [Diss].
  int roi_margin_px = 48;
  /// Departure from Diss §5.4.1 / §5.4.3 (support_plane.hpp; [Diss] cuts by depth and colour alone): drop from the
  /// garment mask every pixel less than support_margin_m above the dominant near-horizontal plane (the table top,
  /// find_support_plane), before the connected region is chosen. After a release the garment drapes onto the table
  /// at its own depth, the cut joined the two and the reinitialised mesh was laid on the table (issue 9, regrasp);
  /// pants hang down to it in every frame. kWhileLost: only in the first frame and while the tracker is lost
  /// (MeshTracker::track(frame) turns it off otherwise; segment_garment applies it whenever it is not kOff).
  /// kOff = [Diss].
  enum class SupportExclusion { kOff, kWhileLost, kAlways };
  SupportExclusion exclude_support = SupportExclusion::kAlways;
  SupportPlaneOptions support_plane;
  double support_margin_m = 0.03;  ///< cloth lying on the table (a few mm) and the table's depth noise [m]
  std::optional<std::string> validate() const;
};

/// The garment mask of a frame: graph cut on depth and colour with the skin detector's pixels pushed to the
/// background. `skin` may be null (no skin detection). `mu_d_m` overrides the options' mu_d when > 0; `roi`
/// (optional) limits the graph to a rectangle. `prior` (optional, CV_8U of the frame's size): where the garment is
/// expected; with largest_component the region overlapping it most is kept (the largest if none does).
/// Departure from Diss §5.4.1: [Diss] keeps the whole cut; a table at the garment's depth is cut with it (issue 9:
/// the quick shirt's first-frame mesh was laid over the table).
cv::Mat segment_garment(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                        const GarmentSegmentationOptions& options, double mu_d_m = 0, const cv::Rect& roi = {},
                        const cv::Mat& prior = {});

/// The garment mask of a sequence's first frame, the one the mesh is generated on [Diss §5.4.2]: segment_garment
/// with mu_d = options.first_frame_mu_d_m (0 = [Diss]'s image mean) and the central prior, then the
/// first_frame_refinements (see GarmentSegmentationOptions). MeshTracker::track segments its first frame with it.
cv::Mat segment_first_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                            const GarmentSegmentationOptions& options);

/// Departure from Diss §5.4.1 (an option for callers; [Diss]'s detector is trained once, on hand-labelled images):
/// a copy of `skin` that has also seen the first frame's central ninth as not-skin. The camera faces the held
/// garment and the hands hold its top corners, so the centre is garment; a garment whose colour lies in the skin
/// chroma range (a tan shirt: 57 % of its pixels taken for skin in the demo, issue 9) is then no longer cut away
/// with the hands. `weight` = how many times those pixels are counted. Returns `skin` itself when it is null or
/// untrained. Measured on the demo's tan shirt (seed 1): skin on the garment 57 % -> 30 % (weight 4), 0 % (weight
/// 20, but then the hands join the garment and the mean surface error rises from 10 to 133 mm); frames lost 31 -> 19.
std::shared_ptr<const segmentation::SkinDetector> adapt_skin_to_first_frame(
    const std::shared_ptr<const segmentation::SkinDetector>& skin, const core::RgbdFrame& frame, int weight = 4);

/// The central ninth of the image as a CV_8U prior for segment_garment's first frame (the camera faces the held
/// garment).
cv::Mat central_prior(const cv::Size& size);
/// The median valid depth [m] of the central ninth of the image: the first frame's mu_d when the camera faces the
/// held garment ([Diss]'s image mean lies between garment and wall). 0 without any valid depth there.
/// `exclude` (optional, CV_8U of the frame's size): pixels left out, e.g. support_pixels(): between a pair of
/// pants' legs the table behind outnumbered the legs and mu_d landed on it (issue 9, in-plane pants).
double central_depth_m(const core::RgbdFrame& frame, const cv::Mat& exclude = {});
/// The pixels segment_garment drops as support (GarmentSegmentationOptions::exclude_support): CV_8U, 255 on or
/// under the support plane; empty when the option is kOff or no plane is found.
cv::Mat support_pixels(const core::RgbdFrame& frame, const GarmentSegmentationOptions& options);

struct TrackerOptions {
  double lambda_c = 1.3;  ///< lambda_C [Diss §5.5]
  double lambda_b = 0.8;  ///< lambda_B [Diss §5.5]
  double lambda_d = 0.6;  ///< lambda_D [Diss §5.5]
  /// alpha, the adaptation rate of the semi-implicit scheme [Diss Eq. 5.32] ([Diss] gives no value). The explicit
  /// data terms are stable while their per-vertex stiffness stays below about 2 alpha.
  double alpha = 4.0;
  /// Departure from Diss §5.3 (an option; false = alpha fixed): per frame, alpha is raised to the largest per-vertex
  /// stiffness of the data terms when that exceeds it. The data forces are explicit: a vertex under many matched
  /// features (a richly printed shirt) got a stiffness above 2 alpha and the solve diverged to 1e30 m (issue 9,
  /// 12-article run). The minimiser does not depend on alpha (at convergence K V = forces(V)); only the steps do.
  bool stable_alpha = true;
  EnergyVariant variant;  ///< default S+D+C+B, [Diss]'s full method
  BoundaryVariant boundary_variant = BoundaryVariant::kNearestPoint;  ///< [Diss Eq. 5.15]; Fig. 5.5 as option
  int max_iterations = 100;         ///< iterate to convergence or this many [Diss Fig. A.5, 4c]
  double convergence_m = 1e-5;      ///< stop when no vertex moved more than this in an iteration [m]
  /// Boundary points every this many contour pixels; 0 = one per mesh edge length, so the two sums of Eq. 5.15
  /// weigh about the same.
  int boundary_step_px = 0;
  /// Departure from Diss §5.3 (an option; false = [Diss]): before minimising, move the mesh by the shift of the
  /// centroid of the garment's 3-D points since the previous frame. The semi-implicit scheme moves the smooth
  /// (rigid) modes of the mesh only by alpha / (alpha + h) per iteration, h the small average data stiffness, so
  /// without a prediction a mesh lags a garment moving several centimetres per frame.
  bool predict_translation = true;
  /// Departure from Diss §5.3 (an option; false = [Diss]): before minimising, move the mesh by a rigid motion fitted
  /// to this frame's correspondences by RANSAC (see rigid_prediction.hpp); where none is found, the translation
  /// prediction (if on) is used.
  bool predict_rigid = false;
  RigidPredictionOptions rigid;
  /// A result moving some vertex farther than this from the previous frame's mesh (or not finite) is taken for a
  /// diverged solve and dropped (the previous mesh stands; TrackFrameResult::diverged). A held garment moves a few
  /// centimetres per frame.
  double max_frame_motion_m = 0.5;

  FeatureKind features = FeatureKind::kSift;  ///< Departure from Diss §5.2.2.2: SIFT instead of SURF
  int max_features = 600;                     ///< per frame, 0 = all the detector finds
  MatchOptions matching;
  /// Departure from Diss §5.2.2.2 (an option; kFeatures = [Diss]): where Psi_C's correspondences come from. kFlow
  /// follows a grid of points over the previous mesh by optical flow (see flow_correspondence.hpp); `features`,
  /// `max_features` and `matching` are then unused.
  CorrespondenceSource correspondence_source = CorrespondenceSource::kFeatures;
  FlowOptions flow;

  GarmentSegmentationOptions segmentation;

  // Loss of data and reinitialisation [Diss §5.4.3].
  double lost_area_fraction = 0.5;     ///< lost when the mask area drops below this fraction of the first frame's
  /// ... or the fraction of vertices projecting onto the mask drops below this fraction of the first frame's
  double lost_visible_fraction = 0.5;
  double recovered_area_fraction = 0.75;  ///< data is back once the mask area is this fraction of the first frame's
  /// Departure from Diss §5.4.3 ([Diss] gives no rule; an option): the mask areas are compared in square metres,
  /// i.e. the pixel area times the squared median depth of the mask, so that a garment carried away from the
  /// camera (scale sequence: 0.37 of its first pixel area at the far end) is not taken for a collapsed one.
  /// false = pixel areas.
  bool metric_area = true;
  bool reinitialise = true;  ///< false: keep tracking through the loss without reinitialising (Fig. 5.15 middle)
  /// Departure from Diss §5.4.3 ("the algorithm halts momentarily"; an option): while lost, keep minimising the
  /// energy on the frame's data (as reinitialise = false does) instead of holding the last good mesh, and still
  /// reinitialise once the data is back. false = [Diss]: the mesh is frozen while lost.
  bool track_while_lost = true;
  /// How place_canonical_model turns the canonical model in its plane and where it moves it.
  /// kPrincipalAxes = [Diss §5.4.3]'s least-squares plane (about X and Y), the major axis of the data (about Z),
  /// the centroid of the data. kGraspPoints: Departure from Diss §5.4.3: the garment is regrasped by its two top
  /// corners [Diss §5.5.5], so the model's hand-to-hand direction (the grasp points seen in the first frame, see
  /// find_grasp_points) is turned onto the current one and the hands' midpoint onto the current hands' midpoint,
  /// with the plane normal as close to the least-squares one as that allows; the major axis of a half-spread or
  /// twisted garment turned the model by up to 90 degrees and its centroid, pulled down by a hanging sleeve, moved
  /// it (issue 9, regrasp). Needs a skin detector and two grasp points in both frames; else kPrincipalAxes.
  enum class Placement { kPrincipalAxes, kGraspPoints };
  Placement placement = Placement::kGraspPoints;
  /// Departure from Diss §5.4.3 ([Diss] gives no rule; an option): while lost, the data counts as back only once two
  /// hands hold the garment again ([Diss §5.5.5]: "whenever the object is regrasped by a second arm"), at least
  /// regrasp_span_fraction of the first frame's hand-to-hand distance apart (the garment spread again), besides the
  /// area test. Needs a skin detector (without one, or without two grasp points in the first frame, the area test
  /// alone decides). false = the area test alone.
  bool recover_on_regrasp = true;
  double regrasp_span_fraction = 0.8;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// Wall time of each stage of one frame [ms].
struct StageTimes {
  double segmentation_ms = 0, features_ms = 0, matching_ms = 0, solve_ms = 0, total_ms = 0;
};

/// What track() found in one frame.
struct TrackFrameResult {
  Eigen::Matrix3Xd vertices;      ///< estimated V [m], camera frame (the last good mesh while lost)
  std::vector<char> visible;      ///< 1 = the vertex projects onto the garment mask
  cv::Mat mask;                   ///< CV_8U garment mask used
  bool lost = false;              ///< data lost: the mesh was not updated
  bool reinitialised = false;     ///< the mesh was rebuilt from the canonical model in this frame
  int iterations = 0;             ///< semi-implicit iterations run
  double last_step_m = 0;         ///< largest vertex move in the last iteration [m]
  bool converged = false;
  /// features detected (with kFlow: grid points seeded); matches kept (with kFlow: points followed forward and
  /// back consistently); correspondences tied to the mesh; boundary points; depth samples.
  int features = 0, matches = 0, correspondences = 0, boundary_points = 0, depth_samples = 0;
  double mask_area_fraction = 0;  ///< mask area / first frame's mask area (in m² when options.metric_area)
  double visible_fraction = 0;    ///< fraction of vertices projecting onto the mask
  double energy = 0;              ///< Psi(V) at the result with the data of the last iteration
  int rigid_inliers = 0;          ///< correspondences agreeing with the rigid prediction (0 = none made)
  bool diverged = false;          ///< the solve diverged and its result was dropped (see max_frame_motion_m)
  double alpha = 0;               ///< the alpha the solve used (see TrackerOptions::stable_alpha)
  double mu_d_m = 0;              ///< mu_d the segmentation used [m] (0 = [Diss]'s image mean; track(frame) only)
  /// Grasp points found (first frame and lost frames, with a skin detector; -1 = not looked for) and the distance
  /// between the outer two [m].
  int grasp_points = -1;
  double grasp_span_m = 0;
  StageTimes times;
};

class MeshTracker {
 public:
  /// Precomputes K = K_col^T K_col and factorises (K + alpha I). `skin` (optional) is shared, not copied.
  /// Throws clothsense::Error on invalid options or an empty mesh.
  MeshTracker(TrackingMesh mesh, TrackerOptions options,
              std::shared_ptr<const segmentation::SkinDetector> skin = nullptr);
  ~MeshTracker();
  MeshTracker(MeshTracker&&) noexcept;
  MeshTracker& operator=(MeshTracker&&) noexcept;

  /// Tracks one frame, segmenting it first. The first call fits the mesh to its frame without correspondences.
  TrackFrameResult track(const core::RgbdFrame& frame);
  /// Tracks one frame with a given garment mask (CV_8U, non-zero = garment), e.g. ground truth.
  TrackFrameResult track(const core::RgbdFrame& frame, const cv::Mat& mask);

  const TrackingMesh& mesh() const { return mesh_; }  ///< topology and the current V
  /// The canonical model used for reinitialisation: the mesh after the first frame's fit.
  const Eigen::Matrix3Xd& reference_vertices() const { return reference_; }
  const TrackerOptions& options() const { return options_; }
  int frames_tracked() const { return frames_; }

  /// [Diss §5.4.3] places the canonical model on the data: least-squares plane of the masked 3-D points, the
  /// model rotated from its own plane onto it (about X and Y), turned in the plane (about Z) to match the
  /// principal axis of the data, and moved to the data's centroid. nullopt if too few points.
  /// With Placement::kGraspPoints and two grasp points in `grasp` and in the first frame (reference_grasp_points())
  /// the model is placed by them instead (see TrackerOptions::placement).
  std::optional<Eigen::Matrix3Xd> place_canonical_model(const core::RgbdFrame& frame, const cv::Mat& mask,
                                                        const std::vector<GraspPoint>& grasp = {}) const;
  /// The grasp points seen in the first frame (empty without a skin detector or when none was found).
  const std::vector<GraspPoint>& reference_grasp_points() const { return reference_grasp_; }

 private:
  struct Impl;
  TrackingMesh mesh_;
  TrackerOptions options_;
  std::shared_ptr<const segmentation::SkinDetector> skin_;
  Eigen::Matrix3Xd reference_;
  std::vector<GraspPoint> reference_grasp_;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

/// The depth image d at each vertex's projection [Diss §5.2.3]: bilinear where the four pixels around it are on
/// the mask with a reading, else the nearest such pixel within 1 px; vertices with neither get no sample.
std::vector<DepthSample> sample_depth(const Eigen::Matrix3Xd& V, const cv::Mat& depth_m, const cv::Mat& mask,
                                      const core::Camera& camera);

/// Draws the mesh on a copy of `color` in the style of [Diss Fig. 5.16]: edges in `edge_bgr`, boundary vertices
/// as dots. Vertices behind the camera are skipped.
cv::Mat draw_mesh_overlay(const cv::Mat& color, const TrackingMesh& mesh, const Eigen::Matrix3Xd& V,
                          const core::Camera& camera, const cv::Scalar& edge_bgr = cv::Scalar(255, 80, 0));

}  // namespace clothsense::tracking
