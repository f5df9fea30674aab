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
/// Usage: `TrackerStart s = MeshTracker::start(video[0], options, skin);`
///        `if (s.tracker) for (t = 1; t < n; ++t) results.push_back(s.tracker->track(video[t]));`

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/boundary_targets.hpp"
#include "clothsense/tracking/dense_flow.hpp"
#include "clothsense/tracking/feature_correspondence.hpp"
#include "clothsense/tracking/flow_correspondence.hpp"
#include "clothsense/tracking/frame_cache.hpp"
#include "clothsense/tracking/garment_segmentation.hpp"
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

/// Beyond [Diss] (TrackerOptions::dense): the dense energy of dense_energy.hpp minimised per frame by a Gauss-Newton
/// scheme with majorised data terms,
///   (lambda_S K + 2 lambda_R L + diag(h)) X = lambda_R b_X + sum_terms h_term t_term,X      (same for Y and Z)
/// where, at the iterate V^k: R_i and b are Psi_R's rotations and right-hand side (arap_rhs); the flow targets t_i
/// weigh h = lambda_F w_i rho_i (rho_i = min(1, huber_m / |v_i^k - t_i|), Huber); the depth term is majorised by
/// lambda_P |v_i - (v_i^k - (n . (v_i^k - p)) n)|^2 (the iterate projected onto the seen plane; (n.x)^2 <= |x|^2), and
/// Psi_B's pairs weigh lambda_B [Diss Eq. 5.15]. The matrix changes with h only on its diagonal: its pattern is
/// analysed once per mesh and factorised numerically per iteration. The mesh is first moved by the rigid motion
/// fitted to the flow targets (rigid_prediction.hpp, when TrackerOptions::predict_rigid).
struct DenseOptions {
  /// false = [Diss]'s correspondence and depth terms and its semi-implicit scheme. Default true: the best measured
  /// (docs/results.md, pose: "S+D+C+B dense").
  bool enabled = true;
  double lambda_s = 1.0;      ///< lambda_S, [Diss]'s smoothness K [Diss Eq. 5.10] (0 = off)
  /// lambda_R, as-rigid-as-possible against the first frame's fitted mesh (0 = off). Chosen on the seed-1 pose
  /// sequences (translate, two shirts: RMSE 3-D 26.5 mm at 1, 23.4 at 10, 24.3 at 30).
  double lambda_r = 10.0;
  double lambda_f = 1.0;      ///< lambda_F, dense flow targets
  double lambda_p = 1.0;      ///< lambda_P, depth
  /// true: point-to-plane (n . (v - p))^2; false: [Diss Eq. 5.14]'s (d - z)^2 (n = e_z, majorised the same way).
  bool point_to_plane = true;
  double lambda_b = 0.8;      ///< lambda_B of [Diss Eq. 5.15] (TrackerOptions::variant.boundary switches it)
  double huber_m = 0.01;      ///< Huber threshold of the flow residuals [m]
  int max_iterations = 30;    ///< Gauss-Newton iterations per frame, in [1, 1000]
  double convergence_m = 1e-5;  ///< stop when no vertex moved more than this in an iteration [m]
  DenseFlowOptions flow;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

struct TrackerOptions {
  double lambda_c = 1.3;  ///< lambda_C [Diss §5.5]
  double lambda_b = 0.8;  ///< lambda_B [Diss §5.5]
  double lambda_d = 0.6;  ///< lambda_D [Diss §5.5]
  /// alpha, the adaptation rate of the semi-implicit scheme [Diss Eq. 5.32] ([Diss] gives no value). The explicit
  /// data terms are stable while their per-vertex stiffness stays below about 2 alpha.
  double alpha = 4.0;
  /// Departure from Diss §5.3 (false = alpha fixed): per frame, alpha is raised to the largest per-vertex stiffness
  /// of the data terms (Gershgorin bound: lambda_D per depth sample, lambda_B per boundary pair, lambda_C beta_i per
  /// correspondence) when that exceeds it, so the explicit data step cannot diverge under many matched features.
  /// The minimiser does not depend on alpha (at convergence K V = forces(V)); only the steps do. Default true.
  bool stable_alpha = true;
  EnergyVariant variant;  ///< default S+D+C+B, [Diss]'s full method
  BoundaryVariant boundary_variant = BoundaryVariant::kNearestPoint;  ///< [Diss Eq. 5.15]; Fig. 5.5 as option
  int max_iterations = 100;         ///< iterate to convergence or this many [Diss Fig. A.5, 4c]; in [1, 10000]
  double convergence_m = 1e-5;      ///< stop when no vertex moved more than this in an iteration [m]
  /// Boundary points every this many contour pixels; 0 = one per mesh edge length, so the two sums of Eq. 5.15
  /// weigh about the same.
  int boundary_step_px = 0;
  /// Departure from Diss §5.3 (an option; false = [Diss]): before minimising, move the mesh by the shift of the
  /// centroid of the garment's 3-D points since the previous frame. The semi-implicit scheme moves the smooth
  /// (rigid) modes of the mesh only by alpha / (alpha + h) per iteration, h the small average data stiffness, so
  /// without a prediction a mesh lags a garment moving several centimetres per frame.
  bool predict_translation = true;
  /// Departure from Diss §5.3 (false = [Diss]): before minimising, move the mesh by a rigid motion fitted to this
  /// frame's correspondences by RANSAC (see rigid_prediction.hpp); where none is found, the translation prediction
  /// (if on) is used. Default true: with flow correspondences the best measured (docs/results.md, pose).
  bool predict_rigid = true;
  RigidPredictionOptions rigid;
  /// A guard, not in [Diss]: a result moving some vertex farther than this [m] from the previous frame's mesh (or
  /// not finite) is taken for a diverged solve and dropped (the previous mesh stands; TrackFrameResult::diverged).
  /// A held garment moves a few centimetres per frame. Default 0.5 m.
  double max_frame_motion_m = 0.5;

  FeatureKind features = FeatureKind::kSift;  ///< Departure from Diss §5.2.2.2: SIFT instead of SURF
  int max_features = 600;                     ///< per frame, 0 = all the detector finds
  MatchOptions matching;
  /// Departure from Diss §5.2.2.2 (kFeatures = [Diss]): where Psi_C's correspondences come from. kFlow (default, the
  /// best measured) follows a grid of points over the previous mesh by optical flow (see flow_correspondence.hpp);
  /// `features`, `max_features` and `matching` are then unused.
  CorrespondenceSource correspondence_source = CorrespondenceSource::kFlow;
  FlowOptions flow;

  /// Beyond [Diss] (off = [Diss]'s energy; on by default): the dense energy (see DenseOptions). When on, it replaces
  /// Psi_C and Psi_D
  /// and the semi-implicit scheme; correspondence_source, features and stable_alpha are then unused.
  DenseOptions dense;

  GarmentSegmentationOptions segmentation;

  // Loss of data and reinitialisation [Diss §5.4.3].
  double lost_area_fraction = 0.5;     ///< lost when the mask area drops below this fraction of the first frame's
  /// ... or the fraction of vertices projecting onto the mask drops below this fraction of the first frame's
  double lost_visible_fraction = 0.5;
  double recovered_area_fraction = 0.75;  ///< data is back once the mask area is this fraction of the first frame's
  /// Departure from Diss §5.4.3 ([Diss] gives no rule): the mask areas are compared in square metres, i.e. the
  /// pixel area times the squared median depth of the mask, so that a garment carried away from the camera is not
  /// taken for a collapsed one. false = pixel areas. Default true.
  bool metric_area = true;
  bool reinitialise = true;  ///< false: keep tracking through the loss without reinitialising (Fig. 5.15 middle)
  /// Departure from Diss §5.4.3 ("the algorithm halts momentarily"; an option): while lost, keep minimising the
  /// energy on the frame's data (as reinitialise = false does) instead of holding the last good mesh, and still
  /// reinitialise once the data is back. false = [Diss]: the mesh is frozen while lost.
  bool track_while_lost = true;
  /// How place_canonical_model turns the canonical model in its plane and where it moves it.
  /// kPrincipalAxes = [Diss §5.4.3]'s least-squares plane (about X and Y), the major axis of the data (about Z),
  /// the centroid of the data. kGraspPoints (default), Departure from Diss §5.4.3: the garment is regrasped by its
  /// two top corners [Diss §5.5.5], so the model's hand-to-hand direction (the grasp points seen in the first frame,
  /// see find_grasp_points) is turned onto the current one and the hands' midpoint onto the current hands'
  /// midpoint, with the plane normal as close to the least-squares one as that allows (the major axis and centroid
  /// of a half-spread garment are unreliable). Needs a skin detector and two grasp points in both frames; else
  /// kPrincipalAxes.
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

  /// The `diss` preset: [Diss ch. 5]'s method with every departure above switched off (no prediction, fixed alpha
  /// and sigma_t, one cut of the first frame, matched features, pixel areas, the table kept in the mask, the mesh
  /// frozen while lost, principal-axes placement, recovery by mask area). Two departures stay, as in the pose
  /// experiment: SIFT instead of SURF (not in Debian's OpenCV) and mu_d read under the mesh ([Diss]'s image mean
  /// lies between garment and background in a held-garment view). The default-constructed options are the best
  /// measured: the dense energy with the rigid prediction ("S+D+C+B dense" in docs/results.md).
  static TrackerOptions diss();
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
  double mu_d_m = 0;              ///< mu_d the segmentation used [m] (0 = [Diss]'s image mean, or no segmentation: a given mask)
  /// Grasp points found (first frame and lost frames, with a skin detector; -1 = not looked for) and the distance
  /// between the outer two [m].
  int grasp_points = -1;
  double grasp_span_m = 0;
  StageTimes times;
};

/// How MeshTracker::start begins a sequence: the callers' choices for the first frame.
struct TrackerStartOptions {
  /// Where the first frame's mu_d comes from. kCentralDepth: Departure from Diss §5.4.1, the median valid depth of
  /// the image's central ninth without the support plane's pixels (central_depth_m(frame, support_pixels(frame,
  /// options.segmentation))): the camera faces the held garment, and [Diss]'s image mean lies between garment and
  /// background. kFromOptions: options.segmentation.first_frame_mu_d_m as given (0 = [Diss]'s image mean).
  enum class FirstFrameMu { kCentralDepth, kFromOptions };
  FirstFrameMu first_frame_mu = FirstFrameMu::kCentralDepth;
  /// > 0: the skin detector is first adapted to the first frame with this weight (adapt_skin_to_first_frame,
  /// a departure from Diss §5.4.1) and the tracker keeps the adapted copy (MeshTracker::skin()). 0 = as given.
  int adapt_skin_weight = 0;
  /// The first frame's garment mask (CV_8U of the frame's size, non-zero = garment), e.g. ground truth or a mask
  /// file: used instead of segment_first_frame and tracked with track(frame, mask). Empty = segment the frame.
  cv::Mat mask;
  MeshGeneratorOptions mesh;  ///< the mesh generated on the first frame's mask [Diss §5.4.2]
  /// Optional: the frame work shared with other trackers of the same video (frame_cache.hpp), kept by the tracker
  /// for every frame (MeshTracker::use_frame_cache). The results do not depend on it.
  std::shared_ptr<FrameCache> cache;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

struct TrackerStart;

class MeshTracker {
 public:
  /// Starts tracking a sequence: mu_d of the first frame (TrackerStartOptions::first_frame_mu), its garment mask
  /// (segment_first_frame with the possibly adapted skin detector, or the given mask), the mesh generated on it
  /// [Diss §5.4.2], the tracker, and the first frame tracked on that same mask (segmented once). The tracker's
  /// options() carry the mu_d used. Without a garment in the first frame (empty mask, or no depth on it) the
  /// result has no tracker, and its `first` holds only the mask, with lost = true. Throws clothsense::Error on
  /// invalid options, an invalid frame or a given mask of the wrong type or size.
  static TrackerStart start(const core::RgbdFrame& first_frame, TrackerOptions options,
                            std::shared_ptr<const segmentation::SkinDetector> skin = nullptr,
                            const TrackerStartOptions& start = {});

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

  /// Takes the work on a frame that does not depend on the tracker's state (the skin mask, the support plane, the
  /// first frame's mask) from `cache`, shared with other trackers of the same video; null = compute it. The results
  /// do not depend on it. The frames given to track() must be the cache's (the same, unchanged buffers).
  void use_frame_cache(std::shared_ptr<FrameCache> cache);

  const TrackingMesh& mesh() const { return mesh_; }  ///< topology and the current V
  /// The canonical model used for reinitialisation: the mesh after the first frame's fit.
  const Eigen::Matrix3Xd& reference_vertices() const { return reference_; }
  const TrackerOptions& options() const { return options_; }
  /// The skin detector segmentation uses (null = none); after start() with adapt_skin_weight, the adapted copy.
  const std::shared_ptr<const segmentation::SkinDetector>& skin() const { return skin_; }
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
  /// The data of one frame's minimisation: fixed for the frame (correspondences, contour) or per iteration.
  struct DataTerms {
    const std::vector<Correspondence>* correspondences = nullptr;  ///< Psi_C's C
    const BoundaryContour* contour = nullptr;                        ///< Psi_B's G
    std::vector<DepthSample> depth;                                  ///< Psi_D's samples at the current V
    std::vector<BoundaryPair> boundary;                              ///< Psi_B's pairs at the current V
  };
  // The stages of track(frame, mask), in order.
  TrackFrameResult track_segmented(const core::RgbdFrame& frame, const cv::Mat& mask, double mu_d_m,
                                   double segmentation_ms);
  std::vector<GraspPoint> grasp_stage(const core::RgbdFrame& frame, TrackFrameResult& r, bool collapsed);
  bool loss_stage(const core::RgbdFrame& frame, TrackFrameResult& r);  ///< false: lost, the mesh frozen
  std::vector<Correspondence> correspondence_stage(const core::RgbdFrame& frame, const Features& current,
                                                   TrackFrameResult& r);
  BoundaryContour boundary_stage(const core::RgbdFrame& frame, TrackFrameResult& r) const;
  Eigen::Matrix3Xd prediction_stage(const core::RgbdFrame& frame, const std::vector<Correspondence>& C,
                                    TrackFrameResult& r);
  Eigen::Matrix3Xd data_force(const core::RgbdFrame& frame, const cv::Mat& mask, const Eigen::Matrix3Xd& V,
                              DataTerms& data) const;
  void stabilise_alpha(const DataTerms& data);
  void solve_stage(const core::RgbdFrame& frame, DataTerms& data, Eigen::Matrix3Xd& V, TrackFrameResult& r);
  void dense_solve_stage(const core::RgbdFrame& frame, DataTerms& data, Eigen::Matrix3Xd& V, TrackFrameResult& r);
  void guard_stage(Eigen::Matrix3Xd& V, TrackFrameResult& r) const;
  void end_frame(const core::RgbdFrame& frame, Features current, bool tracked, TrackFrameResult& r);

  TrackingMesh mesh_;
  TrackerOptions options_;
  std::shared_ptr<const segmentation::SkinDetector> skin_;
  Eigen::Matrix3Xd reference_;
  std::vector<GraspPoint> reference_grasp_;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

/// What MeshTracker::start returns.
struct TrackerStart {
  std::optional<MeshTracker> tracker;  ///< nullopt: no garment in the first frame
  TrackFrameResult first;              ///< the first frame's result (only its mask, lost = true, without a tracker)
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
