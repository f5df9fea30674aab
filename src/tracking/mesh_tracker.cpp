#include "clothsense/tracking/mesh_tracker.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/geometry/order_statistics.hpp"
#include "clothsense/geometry/plane_fit.hpp"
#include "clothsense/tracking/dense_energy.hpp"
#include "clothsense/tracking/energy_terms.hpp"

namespace clothsense::tracking {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

// ---------------------------------------------------------------------------------------------- variant
EnergyVariant EnergyVariant::parse(const std::string& name) {
  EnergyVariant v{false, false, false};
  std::string s = name;
  if (s.rfind("S", 0) != 0) throw Error("variant", "'" + name + "' must start with S (e.g. S+D+C+B)");
  std::size_t pos = 1;
  while (pos < s.size()) {
    if (s[pos] != '+' || pos + 1 >= s.size()) throw Error("variant", "malformed '" + name + "' (e.g. S+D+C+B)");
    const char t = s[pos + 1];
    if (t == 'C') v.correspondence = true;
    else if (t == 'D') v.depth = true;
    else if (t == 'B') v.boundary = true;
    else throw Error("variant", std::string("unknown term '") + t + "' in '" + name + "' (terms: C, D, B)");
    pos += 2;
  }
  return v;
}

std::string EnergyVariant::name() const {
  std::string s = "S";
  if (depth) s += "+D";
  if (correspondence) s += "+C";
  if (boundary) s += "+B";
  return s;
}

// ---------------------------------------------------------------------------------------------- options
TrackerOptions TrackerOptions::diss() {
  TrackerOptions o;
  o.predict_translation = false;  // [Diss §5.3]: the semi-implicit scheme from the previous mesh
  o.predict_rigid = false;
  o.dense.enabled = false;  // [Diss Eqs. 5.2, 5.32-5.37]: its energy and semi-implicit scheme
  // [Diss §5.2.2.2] matched features. Departure kept: SIFT (features = kSift) for SURF, which Debian's OpenCV lacks.
  o.correspondence_source = CorrespondenceSource::kFeatures;
  o.stable_alpha = false;                    // [Diss Eq. 5.32]: alpha fixed (4) in every frame
  o.segmentation.adaptive_sigma_t = false;   // [Diss §5.4.1]: sigma_t = graph_cut.sigma_t_m = 0.15 m in every frame
  // Departure from Diss §5.4.1 kept in the preset (as the pose experiment's [Diss] run): mu_d stays the tracked
  // mesh's mean depth (segmentation.mu_from_mesh), where [Diss] takes the image's mean depth, which lies between
  // the held garment and the background; --image-mean-mu gives [Diss]'s.
  o.segmentation.mu_from_depth_under_mesh = false;
  o.segmentation.first_frame_refinements = 0;  // [Diss §5.4.1]: one cut of the first frame
  o.segmentation.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;  // the table stays in the mask
  o.track_while_lost = false;                      // [Diss §5.4.3]: "the algorithm halts momentarily"
  o.placement = Placement::kPrincipalAxes;         // [Diss §5.4.3]: least-squares plane and principal axes
  o.recover_on_regrasp = false;                    // [Diss §5.4.3]: the mask area alone
  o.metric_area = false;                           // pixel areas
  return o;
}

std::optional<std::string> DenseOptions::validate() const {
  if (!(lambda_s >= 0 && lambda_r >= 0 && lambda_f >= 0 && lambda_p >= 0 && lambda_b >= 0))
    return "the lambdas must be >= 0";
  if (!(huber_m > 0)) return "huber_m must be positive";
  if (max_iterations < 1 || max_iterations > 1000) return "max_iterations must be in [1, 1000]";
  if (!(convergence_m >= 0)) return "convergence_m must be >= 0";
  if (auto e = flow.validate()) return "flow: " + *e;
  return std::nullopt;
}

std::optional<std::string> TrackerOptions::validate() const {
  if (!(lambda_c >= 0 && lambda_b >= 0 && lambda_d >= 0)) return "the lambdas must be >= 0";
  if (!(alpha > 0)) return "alpha must be positive";
  if (max_iterations < 1 || max_iterations > 10000) return "max_iterations must be in [1, 10000]";
  if (!(convergence_m >= 0)) return "convergence_m must be >= 0";
  if (boundary_step_px < 0) return "boundary_step_px must be >= 0";
  if (max_features < 0) return "max_features must be >= 0";
  if (auto e = matching.validate()) return "matching: " + *e;
  if (auto e = flow.validate()) return "flow: " + *e;
  if (auto e = rigid.validate()) return "rigid: " + *e;
  if (auto e = dense.validate()) return "dense: " + *e;
  if (!(max_frame_motion_m > 0)) return "max_frame_motion_m must be positive";
  if (auto e = segmentation.validate()) return "segmentation: " + *e;
  for (double f : {lost_area_fraction, lost_visible_fraction, recovered_area_fraction})
    if (!(f >= 0 && f <= 1)) return "loss fractions must be in [0, 1]";
  if (!(regrasp_span_fraction >= 0 && regrasp_span_fraction <= 2)) return "regrasp_span_fraction must be in [0, 2]";
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------- depth samples
std::vector<DepthSample> sample_depth(const Eigen::Matrix3Xd& V, const cv::Mat& depth_m, const cv::Mat& mask,
                                      const core::Camera& camera) {
  std::vector<DepthSample> out;
  out.reserve(static_cast<std::size_t>(V.cols()));
  auto ok = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < depth_m.cols && y < depth_m.rows && mask.at<uchar>(y, x) &&
           depth_m.at<float>(y, x) > 0;
  };
  for (int i = 0; i < V.cols(); ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = camera.project(V.col(i));
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) continue;
    const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
    const double fx = p.x() - x0, fy = p.y() - y0;
    if (ok(x0, y0) && ok(x0 + 1, y0) && ok(x0, y0 + 1) && ok(x0 + 1, y0 + 1)) {
      const double d = (1 - fx) * (1 - fy) * depth_m.at<float>(y0, x0) + fx * (1 - fy) * depth_m.at<float>(y0, x0 + 1) +
                       (1 - fx) * fy * depth_m.at<float>(y0 + 1, x0) + fx * fy * depth_m.at<float>(y0 + 1, x0 + 1);
      out.push_back({i, d});
      continue;
    }
    const int xr = static_cast<int>(std::lround(p.x())), yr = static_cast<int>(std::lround(p.y()));
    double best = 1e9, d = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (ok(xr + dx, yr + dy)) {
          const double dist = (xr + dx - p.x()) * (xr + dx - p.x()) + (yr + dy - p.y()) * (yr + dy - p.y());
          if (dist < best) {
            best = dist;
            d = depth_m.at<float>(yr + dy, xr + dx);
          }
        }
    if (d > 0) out.push_back({i, d});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- tracker
struct MeshTracker::Impl {
  Eigen::SparseMatrix<double> K;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;  // factorisation of (K + alpha I)
  double alpha = 0;                                           // the alpha factorised
  void factorise(double a) {
    Eigen::SparseMatrix<double> I(K.rows(), K.cols());
    I.setIdentity();
    solver.compute(K + a * I);
    if (solver.info() != Eigen::Success) throw Error("MeshTracker", "factorisation of K + alpha I failed");
    alpha = a;
  }
  std::unique_ptr<FeatureDetector> detector;
  std::shared_ptr<FrameCache> cache;  // optional, shared with the other trackers of the video
  std::vector<int> boundary_vertices;
  Features previous_features;
  cv::Mat previous_color, previous_mask;  // for the flow correspondences
  Eigen::Matrix3Xd previous_vertices;
  bool have_previous = false;
  bool lost = false;
  double reference_area = 0;
  double reference_visible = 1;  // visible fraction after the first frame's fit
  std::optional<Eigen::Vector3d> previous_centroid;  // of the garment's 3-D points

  // The dense energy (TrackerOptions::dense): the flow, Psi_R's one-rings and rest shape, and the system
  // lambda_S K + 2 lambda_R L whose diagonal takes the data weights, its pattern analysed once.
  std::unique_ptr<DenseFlow> dense_flow;
  cv::Mat previous_depth;
  std::vector<VertexTarget> dense_targets;  // this frame's
  ArapModel arap;
  Eigen::SparseMatrix<double> dense_base;
  Eigen::VectorXd dense_base_diagonal;
  std::vector<double*> dense_diagonal;  // the diagonal entries of dense_system
  Eigen::SparseMatrix<double> dense_system;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> dense_solver;
  void prepare_dense(const Eigen::SparseMatrix<double>& L, const DenseOptions& o) {
    const int n = static_cast<int>(K.rows());
    Eigen::SparseMatrix<double> I(n, n);
    I.setIdentity();
    dense_base = o.lambda_s * K + 2 * o.lambda_r * L + 0.0 * I;  // every diagonal entry present
    dense_base.makeCompressed();
    dense_system = dense_base;
    dense_base_diagonal = dense_base.diagonal();
    dense_diagonal.assign(static_cast<std::size_t>(n), nullptr);
    for (int i = 0; i < n; ++i) dense_diagonal[static_cast<std::size_t>(i)] = &dense_system.coeffRef(i, i);
    dense_solver.analyzePattern(dense_system);
  }
};

namespace {
std::optional<Eigen::Vector3d> masked_centroid(const core::RgbdFrame& f, const cv::Mat& mask) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long n = 0;
  // Every pixel: a subsampled grid makes the centroid jitter by a fraction of a pixel as the silhouette moves.
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const float z = f.depth_m.at<float>(y, x);
      if (mask.at<uchar>(y, x) && z > 0) {
        sum += f.camera.back_project(x, y, z);
        ++n;
      }
    }
  if (n < 20) return std::nullopt;
  return sum / static_cast<double>(n);
}
}  // namespace

MeshTracker::MeshTracker(TrackingMesh mesh, TrackerOptions options,
                         std::shared_ptr<const segmentation::SkinDetector> skin)
    : mesh_(std::move(mesh)), options_(std::move(options)), skin_(std::move(skin)), impl_(std::make_unique<Impl>()) {
  if (auto e = options_.validate()) throw Error("TrackerOptions", *e);
  if (mesh_.size() == 0 || mesh_.faces.empty()) throw Error("MeshTracker", "the mesh is empty");
  // [Diss Eq. 5.10] K = K_col^T K_col, constant for the mesh: factorise (K + alpha I) once [Diss Eq. 5.35].
  impl_->K = smoothness_matrix(collinear_matrix(mesh_));
  impl_->factorise(options_.alpha);
  impl_->detector = make_feature_detector(options_.features, options_.max_features);
  impl_->boundary_vertices = mesh_.boundary_vertices();
  reference_ = mesh_.vertices;
  if (options_.dense.enabled) {
    // Psi_R's rest shape: the generated mesh for the first frame, then the first frame's fit (track()).
    impl_->arap = arap_model(mesh_.vertices, mesh_.faces);
    impl_->prepare_dense(arap_laplacian(impl_->arap), options_.dense);
    impl_->dense_flow = std::make_unique<DenseFlow>(options_.dense.flow);
  }
}

void MeshTracker::use_frame_cache(std::shared_ptr<FrameCache> cache) {
  if (cache) cache->hold(skin_);
  impl_->cache = std::move(cache);
}

MeshTracker::~MeshTracker() = default;
MeshTracker::MeshTracker(MeshTracker&&) noexcept = default;
MeshTracker& MeshTracker::operator=(MeshTracker&&) noexcept = default;

TrackFrameResult MeshTracker::track(const core::RgbdFrame& frame) {
  const auto t0 = Clock::now();
  if (frames_ == 0) {
    const cv::Mat mask = segment_first_frame(frame, skin_.get(), options_.segmentation, impl_->cache.get());
    return track_segmented(frame, mask, options_.segmentation.first_frame_mu_d_m, ms_since(t0));
  }
  const TrackedSegmentation seg =
      segment_tracked_frame(frame, skin_.get(), options_.segmentation, mesh_, impl_->lost, impl_->cache.get());
  return track_segmented(frame, seg.mask, seg.mu_d_m, ms_since(t0));
}

TrackFrameResult MeshTracker::track_segmented(const core::RgbdFrame& frame, const cv::Mat& mask, double mu_d_m,
                                              double segmentation_ms) {
  TrackFrameResult r = track(frame, mask);
  r.mu_d_m = mu_d_m;
  r.times.segmentation_ms = segmentation_ms;
  r.times.total_ms += segmentation_ms;
  return r;
}

std::optional<std::string> TrackerStartOptions::validate() const {
  if (adapt_skin_weight < 0 || adapt_skin_weight > 1000) return "adapt_skin_weight must be in [0, 1000]";
  if (!mask.empty() && mask.type() != CV_8U) return "mask must be CV_8U";
  if (auto e = mesh.validate()) return "mesh: " + *e;
  return std::nullopt;
}

TrackerStart MeshTracker::start(const core::RgbdFrame& first_frame, TrackerOptions options,
                                std::shared_ptr<const segmentation::SkinDetector> skin,
                                const TrackerStartOptions& start) {
  first_frame.validate("MeshTracker::start");
  if (auto e = start.validate()) throw Error("TrackerStartOptions", *e);
  if (!start.mask.empty() && start.mask.size() != first_frame.depth_m.size())
    throw Error("MeshTracker::start", "the given mask must be of the frame's size");
  if (auto e = options.validate()) throw Error("TrackerOptions", *e);
  if (start.adapt_skin_weight > 0) skin = adapt_skin_to_first_frame(skin, first_frame, start.adapt_skin_weight);
  FrameCache* cache = start.cache.get();
  if (cache) cache->hold(skin);
  if (start.first_frame_mu == TrackerStartOptions::FirstFrameMu::kCentralDepth)
    options.segmentation.first_frame_mu_d_m =
        central_depth_m(first_frame, support_pixels(first_frame, options.segmentation, cache));
  const auto t0 = Clock::now();
  const bool given = !start.mask.empty();
  const cv::Mat mask =
      given ? start.mask : segment_first_frame(first_frame, skin.get(), options.segmentation, cache);
  const double segmentation_ms = ms_since(t0);
  TrackerStart out;
  auto mesh = generate_mesh(mask, first_frame.depth_m, first_frame.camera, start.mesh);
  if (!mesh) {
    out.first.mask = mask != 0;
    out.first.lost = true;
    return out;
  }
  out.tracker.emplace(std::move(*mesh), std::move(options), std::move(skin));
  out.tracker->use_frame_cache(start.cache);
  out.first = given ? out.tracker->track(first_frame, mask)
                    : out.tracker->track_segmented(first_frame, mask,
                                                   out.tracker->options().segmentation.first_frame_mu_d_m,
                                                   segmentation_ms);
  return out;
}

namespace {
// The garment's 3-D points (every 2nd pixel of the mask with depth), camera frame [m].
std::vector<Eigen::Vector3d> garment_points(const core::RgbdFrame& frame, const cv::Mat& mask) {
  std::vector<Eigen::Vector3d> pts;
  for (int y = 0; y < mask.rows; y += 2)
    for (int x = 0; x < mask.cols; x += 2) {
      const float z = frame.depth_m.at<float>(y, x);
      if (mask.at<uchar>(y, x) && z > 0) pts.push_back(frame.camera.back_project(x, y, z));
    }
  return pts;
}

// The least-squares plane of the points and its in-plane axes: columns (normal, minor axis, major axis), the normal
// toward the camera (-z).
geometry::PrincipalAxes oriented_axes(const std::vector<Eigen::Vector3d>& pts) {
  geometry::PrincipalAxes a = geometry::principal_axes(pts);
  if (a.axes(2, 0) > 0) a.axes.col(0) = -a.axes.col(0);
  return a;
}

// The frame (e1 = unit hand-to-hand direction, e3 = the plane normal made orthogonal to e1, e2 = e3 x e1).
bool grasp_frame(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& normal,
                 Eigen::Matrix3d& F) {
  const Eigen::Vector3d e1 = (b - a).normalized();
  Eigen::Vector3d e3 = normal - normal.dot(e1) * e1;
  if (!(e1.allFinite() && e3.norm() > 1e-6)) return false;
  e3.normalize();
  F.col(0) = e1;
  F.col(1) = e3.cross(e1);
  F.col(2) = e3;
  return true;
}

// The fraction of V's vertices projecting onto the mask.
double fraction_on_mask(const Eigen::Matrix3Xd& V, const cv::Mat& mask, const core::Camera& camera) {
  int inside = 0;
  for (int i = 0; i < V.cols(); ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = camera.project(V.col(i));
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x)) ++inside;
  }
  return static_cast<double>(inside) / static_cast<double>(V.cols());
}
}  // namespace

std::optional<Eigen::Matrix3Xd> MeshTracker::place_canonical_model(const core::RgbdFrame& frame, const cv::Mat& mask,
                                                                   const std::vector<GraspPoint>& grasp) const {
  const std::vector<Eigen::Vector3d> pts = garment_points(frame, mask);
  if (pts.size() < 30) return std::nullopt;
  std::vector<Eigen::Vector3d> model(static_cast<std::size_t>(reference_.cols()));
  for (int i = 0; i < reference_.cols(); ++i) model[static_cast<std::size_t>(i)] = reference_.col(i);
  const geometry::PrincipalAxes data = oriented_axes(pts), canonical = oriented_axes(model);
  if (options_.placement == TrackerOptions::Placement::kGraspPoints && grasp.size() == 2 &&
      reference_grasp_.size() == 2) {
    // Departure from Diss §5.4.3 (see TrackerOptions::placement): the grasp frame of the model onto that of the
    // data, and the hands' midpoint of the first frame onto the current one.
    Eigen::Matrix3d F_model, F_data;
    const Eigen::Vector3d &m0 = reference_grasp_[0].point_m, &m1 = reference_grasp_[1].point_m;
    const Eigen::Vector3d &d0 = grasp[0].point_m, &d1 = grasp[1].point_m;
    if (grasp_frame(m0, m1, canonical.axes.col(0), F_model) && grasp_frame(d0, d1, data.axes.col(0), F_data)) {
      const Eigen::Matrix3d R = F_data * F_model.transpose();
      return Eigen::Matrix3Xd((R * (reference_.colwise() - 0.5 * (m0 + m1))).colwise() + 0.5 * (d0 + d1));
    }
  }
  // Rotation about X and Y: the model's plane normal onto the data's.
  const Eigen::Matrix3d R1 =
      Eigen::Quaterniond::FromTwoVectors(canonical.axes.col(0), data.axes.col(0)).toRotationMatrix();
  // Rotation about the normal (Z): the model's major axis onto the data's (two candidates, 180 degrees apart).
  const Eigen::Vector3d n = data.axes.col(0);
  const Eigen::Vector3d a_model = R1 * canonical.axes.col(2), a_data = data.axes.col(2);
  const double theta = std::atan2(n.dot(a_model.cross(a_data)), a_model.dot(a_data));
  std::optional<Eigen::Matrix3Xd> best;
  double best_score = -1, best_angle = 0;
  for (double th : {theta, theta + M_PI}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(th, n).toRotationMatrix() * R1;
    Eigen::Matrix3Xd V = (R * (reference_.colwise() - canonical.centroid)).colwise() + data.centroid;
    const double score = fraction_on_mask(V, mask, frame.camera);
    const double angle = Eigen::AngleAxisd(R).angle();
    // Prefer the better overlap; within 5 % prefer the smaller rotation from the canonical pose.
    if (!best || score > best_score + 0.05 || (std::abs(score - best_score) <= 0.05 && angle < best_angle)) {
      best = V;
      best_score = score;
      best_angle = angle;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------- track stages
namespace {
// The mask area the loss test compares [px], times the squared median depth of the mask [m²] with `metric`
// (TrackerOptions::metric_area): pixel area x depth² ~ area in m² x f².
double loss_area(const core::RgbdFrame& frame, const cv::Mat& mask, bool metric) {
  double area = cv::countNonZero(mask);
  if (!metric || !(area > 0)) return area;
  std::vector<float> z;
  for (int y = 0; y < mask.rows; y += 2)
    for (int x = 0; x < mask.cols; x += 2)
      if (mask.at<uchar>(y, x) && frame.depth_m.at<float>(y, x) > 0) z.push_back(frame.depth_m.at<float>(y, x));
  if (z.empty()) return area;
  const float median = geometry::median_in_place(z);
  return area * (static_cast<double>(median) * median);
}

// Marks the vertices of V projecting onto the mask in `visible`; returns their fraction.
double mark_visible(const Eigen::Matrix3Xd& V, const cv::Mat& mask, const core::Camera& cam,
                    std::vector<char>& visible) {
  const int n = static_cast<int>(V.cols());
  visible.assign(static_cast<std::size_t>(n), 0);
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = cam.project(V.col(i));
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x)) {
      visible[static_cast<std::size_t>(i)] = 1;
      ++count;
    }
  }
  return static_cast<double>(count) / n;
}
}  // namespace

std::vector<GraspPoint> MeshTracker::grasp_stage(const core::RgbdFrame& frame, TrackFrameResult& r, bool collapsed) {
  // The hands holding the garment: in the first frame, and while lost for the recovery test and the placement.
  const bool use_grasp = options_.recover_on_regrasp || options_.placement == TrackerOptions::Placement::kGraspPoints;
  const bool look = frames_ == 0 || (options_.reinitialise && (impl_->lost || collapsed));
  if (!(use_grasp && skin_ && skin_->trained() && look)) return {};
  const cv::Mat skin = impl_->cache ? impl_->cache->skin_mask(frame, *skin_) : skin_->detect(frame.color);
  std::vector<GraspPoint> grasp = find_grasp_points(frame, skin, r.mask);
  if (grasp.size() > 2) grasp = {grasp.front(), grasp.back()};  // the outer two: the garment's top corners
  r.grasp_points = static_cast<int>(grasp.size());
  if (grasp.size() == 2) r.grasp_span_m = (grasp[1].point_m - grasp[0].point_m).norm();
  if (frames_ == 0 && grasp.size() == 2) reference_grasp_ = grasp;
  return grasp;
}

bool MeshTracker::loss_stage(const core::RgbdFrame& frame, TrackFrameResult& r) {
  Impl& s = *impl_;
  // [Diss §5.4.3] loss of data: the mask collapses (garment released and crumpled) or the mesh falls off it.
  r.visible_fraction = mark_visible(mesh_.vertices, r.mask, frame.camera, r.visible);
  const bool collapsed = frames_ > 0 && (r.mask_area_fraction < options_.lost_area_fraction ||
                                         r.visible_fraction < options_.lost_visible_fraction * s.reference_visible);
  const std::vector<GraspPoint> grasp = grasp_stage(frame, r, collapsed);
  if (!options_.reinitialise) {
    r.lost = collapsed;  // reported, but tracking goes on through it
    return true;
  }
  if (!s.lost && collapsed) s.lost = true;
  if (!s.lost) return true;
  bool back = r.mask_area_fraction >= options_.recovered_area_fraction;
  if (back && options_.recover_on_regrasp && reference_grasp_.size() == 2 && skin_ && skin_->trained()) {
    // Departure from Diss §5.4.3 (see TrackerOptions::recover_on_regrasp): two hands hold it, spread again.
    const double span0 = (reference_grasp_[1].point_m - reference_grasp_[0].point_m).norm();
    back = grasp.size() == 2 && r.grasp_span_m >= options_.regrasp_span_fraction * span0;
  }
  if (back) {
    if (auto V = place_canonical_model(frame, r.mask, grasp)) {
      mesh_.vertices = *V;
      r.reinitialised = true;
      s.lost = false;
    }
  }
  if (!s.lost) return true;
  r.lost = true;
  // Departure from Diss §5.4.3 (see TrackerOptions::track_while_lost): minimise on through the loss.
  return options_.track_while_lost;
}

std::vector<Correspondence> MeshTracker::correspondence_stage(const core::RgbdFrame& frame, const Features& current,
                                                              TrackFrameResult& r) {
  // Correspondences with the previous frame [Diss §5.2.2].
  const auto t0 = Clock::now();
  Impl& s = *impl_;
  std::vector<Correspondence> C;
  s.dense_targets.clear();
  if (options_.variant.correspondence && s.have_previous && !r.reinitialised) {
    if (options_.dense.enabled) {
      // Beyond [Diss]: a target for every visible vertex from dense flow (dense_flow.hpp); as correspondences on
      // the vertices themselves (beta = (1, 0, 0)) for the rigid prediction.
      DenseFlowStats fs;
      s.dense_targets = s.dense_flow->targets(s.previous_color, s.previous_depth, s.previous_mask, frame.color,
                                              frame.depth_m, r.mask, s.previous_vertices, frame.camera, &fs);
      r.features = fs.visible;
      r.matches = fs.consistent;
      for (const auto& t : s.dense_targets) {
        Correspondence c;
        c.triangle = {t.vertex, t.vertex, t.vertex};
        c.beta = Eigen::Vector3d(1, 0, 0);
        c.target_m = t.target_m;
        C.push_back(c);
      }
    } else if (options_.correspondence_source == CorrespondenceSource::kFlow) {
      // Departure from Diss §5.2.2.2 (see TrackerOptions::correspondence_source): dense optical flow.
      FlowStats fs;
      C = flow_correspondences(s.previous_color, frame.color, s.previous_mask, s.previous_vertices, mesh_.faces,
                               mesh_.edge_px, frame.camera, frame.depth_m, r.mask, options_.flow, &fs);
      r.features = fs.seeded;
      r.matches = fs.consistent;
    } else {
      const auto matches = match_features(s.previous_features, current, options_.matching);
      r.matches = static_cast<int>(matches.size());
      C = build_correspondences(s.previous_features, current, matches, s.previous_vertices, mesh_.faces,
                                frame.camera, frame.depth_m, r.mask);
    }
  }
  r.correspondences = static_cast<int>(C.size());
  r.times.matching_ms = ms_since(t0);
  return C;
}

BoundaryContour MeshTracker::boundary_stage(const core::RgbdFrame& frame, TrackFrameResult& r) const {
  // Boundary points G of this frame [Diss §5.2.4].
  BoundaryContour G;
  if (options_.variant.boundary) {
    const int step = options_.boundary_step_px > 0 ? options_.boundary_step_px
                                                   : std::max(1, static_cast<int>(std::lround(mesh_.edge_px)));
    if (options_.boundary_variant == BoundaryVariant::kNearestPoint) {
      G = extract_boundary(r.mask, frame.depth_m, frame.camera, step);
    } else {
      // [Diss Fig. 5.5] centroids of contour groups, one group per boundary vertex
      G = contour_centroids(extract_boundary(r.mask, frame.depth_m, frame.camera, 1),
                            static_cast<int>(impl_->boundary_vertices.size()));
    }
  }
  r.boundary_points = static_cast<int>(G.size());
  return G;
}

Eigen::Matrix3Xd MeshTracker::prediction_stage(const core::RgbdFrame& frame, const std::vector<Correspondence>& C,
                                               TrackFrameResult& r) {
  // Departure from Diss §5.3 (see TrackerOptions::predict_rigid, predict_translation): the mesh moved before the
  // minimisation, by a rigid motion fitted to the correspondences, else by the shift of the garment's centroid.
  Impl& s = *impl_;
  Eigen::Matrix3Xd V = mesh_.vertices;
  const auto centroid = masked_centroid(frame, r.mask);
  std::optional<RigidPrediction> rigid;
  if (options_.predict_rigid && !r.reinitialised && !C.empty())
    rigid = predict_rigid_motion(V, C, options_.rigid, 0x5EED0000ULL + static_cast<std::uint64_t>(frames_));
  if (rigid) {
    V = rigid->motion * V;
    r.rigid_inliers = rigid->inliers;
  } else if (options_.predict_translation && !r.reinitialised && centroid && s.previous_centroid) {
    V.colwise() += *centroid - *s.previous_centroid;
  }
  s.previous_centroid = centroid;
  return V;
}

void MeshTracker::stabilise_alpha(const DataTerms& data) {
  // Departure from Diss §5.3 (see TrackerOptions::stable_alpha): alpha at least the largest per-vertex data
  // stiffness h_i (Gershgorin bound of the data terms' Hessian: lambda_D per depth sample, lambda_B per boundary
  // pair, lambda_C beta_i per correspondence on the vertex); (K + alpha I) is refactorised when alpha changes.
  std::vector<double> h(static_cast<std::size_t>(mesh_.size()), 0.0);
  for (const auto& d : data.depth) h[static_cast<std::size_t>(d.vertex)] += options_.lambda_d;
  for (const auto& b : data.boundary) h[static_cast<std::size_t>(b.vertex)] += options_.lambda_b;
  for (const auto& c : *data.correspondences)
    for (int k = 0; k < 3; ++k)
      h[static_cast<std::size_t>(c.triangle[static_cast<std::size_t>(k)])] += options_.lambda_c * c.beta(k);
  const double want = std::max(options_.alpha, *std::max_element(h.begin(), h.end()));
  if (want != impl_->alpha) impl_->factorise(want);
}

Eigen::Matrix3Xd MeshTracker::data_force(const core::RgbdFrame& frame, const cv::Mat& mask, const Eigen::Matrix3Xd& V,
                                         DataTerms& data) const {
  // -sum_terms lambda grad Psi_term(V) with this iteration's data (depth samples and boundary pairs at V).
  Eigen::Matrix3Xd grad(3, V.cols()), force = Eigen::Matrix3Xd::Zero(3, V.cols());
  if (options_.variant.depth) {
    data.depth = sample_depth(V, frame.depth_m, mask, frame.camera);
    depth_energy(V, data.depth, &grad);
    force -= options_.lambda_d * grad;
  }
  if (options_.variant.boundary && data.contour->size() > 0) {
    data.boundary = boundary_pairs(V, impl_->boundary_vertices, *data.contour, frame.camera);
    boundary_energy(V, data.boundary, &grad);
    force -= options_.lambda_b * grad;
  }
  if (!data.correspondences->empty()) {
    correspondence_energy(V, *data.correspondences, &grad);
    force -= options_.lambda_c * grad;
  }
  return force;
}

void MeshTracker::solve_stage(const core::RgbdFrame& frame, DataTerms& data, Eigen::Matrix3Xd& V,
                              TrackFrameResult& r) {
  // Semi-implicit minimisation [Diss Eqs. 5.32-5.37]:
  //   (K + alpha I) X_t = alpha X_{t-1} + lambda_C sum (x_c - X_{t-1}^T B) B
  //                       + lambda_B sum (g - X_{t-1}^T F_i) F_i  (+ lambda_D sum (d - Z^T F_i) F_i for Z)
  // i.e. rhs = alpha V_{t-1} - sum_terms lambda grad Psi_term(V_{t-1}).
  Impl& s = *impl_;
  for (int it = 0; it < options_.max_iterations; ++it) {
    const Eigen::Matrix3Xd force = data_force(frame, r.mask, V, data);
    if (it == 0 && options_.stable_alpha) stabilise_alpha(data);
    r.alpha = s.alpha;
    const Eigen::MatrixXd rhs = (s.alpha * V + force).transpose();  // n x 3: columns X, Y, Z
    const Eigen::MatrixXd sol = s.solver.solve(rhs);                 // back-substitution only
    const Eigen::Matrix3Xd V_new = sol.transpose();
    r.last_step_m = (V_new - V).colwise().norm().maxCoeff();
    V = V_new;
    r.iterations = it + 1;
    if (r.last_step_m < options_.convergence_m) {
      r.converged = true;
      break;
    }
  }
  r.depth_samples = static_cast<int>(data.depth.size());
  // Psi(V) [Diss Eq. 5.2] with the data of the last iteration.
  r.energy = smoothness_energy(V, s.K);
  if (options_.variant.depth) r.energy += options_.lambda_d * depth_energy(V, data.depth);
  if (options_.variant.boundary) r.energy += options_.lambda_b * boundary_energy(V, data.boundary);
  if (!data.correspondences->empty())
    r.energy += options_.lambda_c * correspondence_energy(V, *data.correspondences);
}

void MeshTracker::dense_solve_stage(const core::RgbdFrame& frame, DataTerms& data, Eigen::Matrix3Xd& V,
                                    TrackFrameResult& r) {
  // Beyond [Diss]: Gauss-Newton on the dense energy with majorised data terms (see DenseOptions):
  //   (lambda_S K + 2 lambda_R L + diag(h)) X = lambda_R b_X + sum h t_X      (same for Y and Z)
  const DenseOptions& o = options_.dense;
  Impl& s = *impl_;
  const int n = mesh_.size();
  constexpr double kProximal = 1e-6;  // keeps the system definite where a vertex has no data (mesh translation)
  std::vector<PlaneSample> planes;
  for (int it = 0; it < o.max_iterations; ++it) {
    Eigen::Matrix3Xd rhs = Eigen::Matrix3Xd::Zero(3, n);
    Eigen::VectorXd h = Eigen::VectorXd::Constant(n, kProximal);
    rhs = kProximal * V;
    if (o.lambda_r > 0) rhs += o.lambda_r * arap_rhs(s.arap, arap_rotations(V, s.arap));  // Psi_R, R_i at V^k
    for (const auto& t : s.dense_targets) {  // Psi_F, Huber-weighted
      const double res = (V.col(t.vertex) - t.target_m).norm();
      const double wgt = o.lambda_f * t.weight * (res > o.huber_m ? o.huber_m / res : 1.0);
      h[t.vertex] += wgt;
      rhs.col(t.vertex) += wgt * t.target_m;
    }
    if (options_.variant.depth) {  // Psi_P majorised: the iterate projected onto the seen plane
      planes = sample_depth_planes(V, frame.depth_m, r.mask, frame.camera);
      for (auto& p : planes) {
        if (!o.point_to_plane) p.normal = Eigen::Vector3d::UnitZ();  // [Diss Eq. 5.14]: (d - z)^2
        const Eigen::Vector3d v = V.col(p.vertex);
        h[p.vertex] += o.lambda_p;
        rhs.col(p.vertex) += o.lambda_p * (v - p.normal.dot(v - p.point_m) * p.normal);
      }
    }
    if (options_.variant.boundary && data.contour->size() > 0) {  // Psi_B [Diss Eq. 5.15]
      data.boundary = boundary_pairs(V, s.boundary_vertices, *data.contour, frame.camera);
      for (const auto& b : data.boundary) {
        h[b.vertex] += o.lambda_b;
        rhs.col(b.vertex) += o.lambda_b * b.target_m;
      }
    }
    for (int i = 0; i < n; ++i) *s.dense_diagonal[static_cast<std::size_t>(i)] = s.dense_base_diagonal[i] + h[i];
    s.dense_solver.factorize(s.dense_system);
    if (s.dense_solver.info() != Eigen::Success) throw Error("MeshTracker", "factorisation of the dense system failed");
    const Eigen::Matrix3Xd V_new = Eigen::MatrixXd(s.dense_solver.solve(Eigen::MatrixXd(rhs.transpose()))).transpose();
    r.last_step_m = (V_new - V).colwise().norm().maxCoeff();
    V = V_new;
    r.iterations = it + 1;
    if (r.last_step_m < o.convergence_m) {
      r.converged = true;
      break;
    }
  }
  r.depth_samples = static_cast<int>(planes.size());
  // Psi(V) with the data of the last iteration.
  r.energy = o.lambda_s * smoothness_energy(V, s.K) + o.lambda_r * arap_energy(V, s.arap) +
             o.lambda_f * dense_flow_energy(V, s.dense_targets);
  if (options_.variant.depth) r.energy += o.lambda_p * point_to_plane_energy(V, planes);
  if (options_.variant.boundary) r.energy += o.lambda_b * boundary_energy(V, data.boundary);
}

void MeshTracker::guard_stage(Eigen::Matrix3Xd& V, TrackFrameResult& r) const {
  // A guard, not in [Diss]: the explicit data forces can make the semi-implicit step diverge. Such a result is
  // not kept: the previous mesh stands (see TrackerOptions::max_frame_motion_m).
  if (frames_ > 0 &&
      (!V.allFinite() || (V - mesh_.vertices).colwise().norm().maxCoeff() > options_.max_frame_motion_m)) {
    r.diverged = true;
    V = mesh_.vertices;
  }
}

void MeshTracker::end_frame(const core::RgbdFrame& frame, Features current, bool tracked, TrackFrameResult& r) {
  Impl& s = *impl_;
  s.previous_features = std::move(current);
  if (tracked) {
    if (options_.correspondence_source == CorrespondenceSource::kFlow || options_.dense.enabled) {
      s.previous_color = frame.color.clone();  // a copy: the caller may reuse the frame's buffers
      s.previous_mask = r.mask.clone();
    }
    if (options_.dense.enabled) s.previous_depth = frame.depth_m.clone();
    s.previous_vertices = r.vertices;
  }
  s.have_previous = tracked;  // after a frozen frame the features cannot be tied to the stale mesh
  ++frames_;
}

TrackFrameResult MeshTracker::track(const core::RgbdFrame& frame, const cv::Mat& mask_in) {
  const auto t_start = Clock::now();
  frame.validate("frame " + std::to_string(frames_));
  if (mask_in.type() != CV_8U || mask_in.size() != frame.depth_m.size())
    throw Error("MeshTracker::track", "mask must be CV_8U of the frame's size in frame " + std::to_string(frames_));
  Impl& s = *impl_;
  TrackFrameResult r;
  r.mask = mask_in != 0;
  const double area = loss_area(frame, r.mask, options_.metric_area);
  if (frames_ == 0) s.reference_area = std::max(1e-9, area);
  r.mask_area_fraction = area / s.reference_area;
  // Features of this frame (kept for the next frame's matching).
  auto t0 = Clock::now();
  Features current;
  if (options_.variant.correspondence && options_.correspondence_source == CorrespondenceSource::kFeatures)
    current = s.cache ? s.cache->features(frame, r.mask, options_.features, options_.max_features, *s.detector)
                      : s.detector->detect(frame.color, r.mask);
  r.features = static_cast<int>(current.size());
  r.times.features_ms = ms_since(t0);
  if (!loss_stage(frame, r)) {  // lost, the mesh frozen [Diss §5.4.3]
    r.vertices = mesh_.vertices;
    end_frame(frame, std::move(current), false, r);
    r.times.total_ms = ms_since(t_start);
    return r;
  }
  DataTerms data;
  const std::vector<Correspondence> C = correspondence_stage(frame, current, r);
  data.correspondences = &C;
  t0 = Clock::now();
  const BoundaryContour G = boundary_stage(frame, r);
  data.contour = &G;
  Eigen::Matrix3Xd V = prediction_stage(frame, C, r);
  if (options_.dense.enabled)
    dense_solve_stage(frame, data, V, r);
  else
    solve_stage(frame, data, V, r);
  r.times.solve_ms = ms_since(t0);
  guard_stage(V, r);
  mesh_.vertices = V;
  r.visible_fraction = mark_visible(V, r.mask, frame.camera, r.visible);
  if (frames_ == 0) {
    reference_ = V;  // the canonical model: the first frame's fitted mesh
    s.reference_visible = std::max(1e-3, r.visible_fraction);
    if (options_.dense.enabled) s.arap.rest = V;  // Psi_R's rest shape from here on
  }
  r.vertices = V;
  end_frame(frame, std::move(current), true, r);
  r.times.total_ms = ms_since(t_start);
  return r;
}

// ---------------------------------------------------------------------------------------------- overlay
cv::Mat draw_mesh_overlay(const cv::Mat& color, const TrackingMesh& mesh, const Eigen::Matrix3Xd& V,
                          const core::Camera& camera, const cv::Scalar& edge_bgr) {
  if (color.empty() || color.type() != CV_8UC3) throw Error("draw_mesh_overlay", "colour must be CV_8UC3");
  cv::Mat out = color.clone();
  std::vector<cv::Point> px(static_cast<std::size_t>(V.cols()));
  std::vector<char> ok(static_cast<std::size_t>(V.cols()), 0);
  for (int i = 0; i < V.cols(); ++i) {
    if (!(V(2, i) > 0)) continue;
    const Eigen::Vector2d p = camera.project(V.col(i));
    px[static_cast<std::size_t>(i)] = cv::Point(static_cast<int>(std::lround(p.x() * 4)), static_cast<int>(std::lround(p.y() * 4)));
    ok[static_cast<std::size_t>(i)] = 1;
  }
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
      if (a < b && ok[static_cast<std::size_t>(a)] && ok[static_cast<std::size_t>(b)])
        cv::line(out, px[static_cast<std::size_t>(a)], px[static_cast<std::size_t>(b)], edge_bgr, 1, cv::LINE_AA, 2);
      else if (a > b && ok[static_cast<std::size_t>(a)] && ok[static_cast<std::size_t>(b)])
        cv::line(out, px[static_cast<std::size_t>(a)], px[static_cast<std::size_t>(b)], edge_bgr, 1, cv::LINE_AA, 2);
    }
  for (int i = 0; i < V.cols(); ++i)
    if (ok[static_cast<std::size_t>(i)] && mesh.boundary[static_cast<std::size_t>(i)])
      cv::circle(out, px[static_cast<std::size_t>(i)], 2 * 4, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA, 2);
  return out;
}

}  // namespace clothsense::tracking
