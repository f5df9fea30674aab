#include "clothsense/tracking/mesh_tracker.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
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
std::optional<std::string> GarmentSegmentationOptions::validate() const {
  if (auto e = graph_cut.validate()) return "graph_cut: " + *e;
  if (!(first_frame_mu_d_m >= 0)) return "first_frame_mu_d_m must be >= 0";
  if (roi_margin_px < 0) return "roi_margin_px must be >= 0";
  if (!(mu_window_m > 0)) return "mu_window_m must be positive";
  if (!(sigma_t_factor > 0)) return "sigma_t_factor must be positive";
  if (first_frame_refinements < 0 || first_frame_refinements > 20) return "first_frame_refinements must be in [0, 20]";
  if (!(first_frame_margin_m >= 0)) return "first_frame_margin_m must be >= 0";
  if (auto e = support_plane.validate()) return "support_plane: " + *e;
  if (!(support_margin_m >= 0)) return "support_margin_m must be >= 0";
  return std::nullopt;
}

std::optional<std::string> TrackerOptions::validate() const {
  if (!(lambda_c >= 0 && lambda_b >= 0 && lambda_d >= 0)) return "the lambdas must be >= 0";
  if (!(alpha > 0)) return "alpha must be positive";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(convergence_m >= 0)) return "convergence_m must be >= 0";
  if (boundary_step_px < 0) return "boundary_step_px must be >= 0";
  if (max_features < 0) return "max_features must be >= 0";
  if (auto e = matching.validate()) return "matching: " + *e;
  if (auto e = flow.validate()) return "flow: " + *e;
  if (auto e = rigid.validate()) return "rigid: " + *e;
  if (!(max_frame_motion_m > 0)) return "max_frame_motion_m must be positive";
  if (auto e = segmentation.validate()) return "segmentation: " + *e;
  for (double f : {lost_area_fraction, lost_visible_fraction, recovered_area_fraction})
    if (!(f >= 0 && f <= 1)) return "loss fractions must be in [0, 1]";
  if (!(regrasp_span_fraction >= 0 && regrasp_span_fraction <= 2)) return "regrasp_span_fraction must be in [0, 2]";
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------- segmentation
double central_depth_m(const core::RgbdFrame& f, const cv::Mat& exclude) {
  if (!exclude.empty() && (exclude.type() != CV_8U || exclude.size() != f.depth_m.size()))
    throw Error("central_depth_m", "exclude must be CV_8U of the frame's size");
  const cv::Rect c(f.depth_m.cols / 3, f.depth_m.rows / 3, f.depth_m.cols / 3, f.depth_m.rows / 3);
  std::vector<float> z;
  for (int y = c.y; y < c.y + c.height; ++y)
    for (int x = c.x; x < c.x + c.width; ++x)
      if (f.depth_m.at<float>(y, x) > 0 && (exclude.empty() || !exclude.at<uchar>(y, x)))
        z.push_back(f.depth_m.at<float>(y, x));
  if (z.empty()) return 0;
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

cv::Mat support_pixels(const core::RgbdFrame& frame, const GarmentSegmentationOptions& options) {
  if (options.exclude_support == GarmentSegmentationOptions::SupportExclusion::kOff) return {};
  const auto plane = find_support_plane(frame, options.support_plane);
  if (!plane) return {};
  return support_plane_mask(frame, *plane, options.support_margin_m);
}

std::shared_ptr<const segmentation::SkinDetector> adapt_skin_to_first_frame(
    const std::shared_ptr<const segmentation::SkinDetector>& skin, const core::RgbdFrame& frame, int weight) {
  if (!skin || !skin->trained()) return skin;
  if (weight < 1 || weight > 1000) throw Error("adapt_skin_to_first_frame", "weight must be in [1, 1000]");
  frame.validate("adapt_skin_to_first_frame");
  auto adapted = std::make_shared<segmentation::SkinDetector>(*skin);
  const cv::Mat centre = central_prior(frame.color.size());
  const cv::Mat not_skin = cv::Mat::zeros(frame.color.size(), CV_8U);
  for (int k = 0; k < weight; ++k) adapted->add_training_image(frame.color, not_skin, centre);  // Departure (see above)
  return adapted;
}

cv::Mat central_prior(const cv::Size& size) {
  cv::Mat p = cv::Mat::zeros(size, CV_8U);
  p(cv::Rect(size.width / 3, size.height / 3, size.width / 3, size.height / 3)).setTo(255);
  return p;
}

cv::Mat segment_garment(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                        const GarmentSegmentationOptions& options, double mu_d_m, const cv::Rect& roi,
                        const cv::Mat& prior) {
  if (!prior.empty() && (prior.type() != CV_8U || prior.size() != frame.depth_m.size()))
    throw Error("segment_garment", "prior must be CV_8U of the frame's size");
  if (auto e = options.validate()) throw Error("GarmentSegmentationOptions", *e);
  frame.validate("segment_garment");
  cv::Mat skin_mask;
  if (skin && skin->trained()) skin_mask = skin->detect(frame.color);
  segmentation::DepthGraphCutOptions g = options.graph_cut;
  if (mu_d_m > 0) g.mu_d_m = mu_d_m;
  cv::Mat fg = segmentation::depth_graph_cut(frame.color, frame.depth_m, skin_mask, g, roi).foreground;
  if (options.exclude_support != GarmentSegmentationOptions::SupportExclusion::kOff) {
    // Departure from Diss §5.4.1 / §5.4.3 (see GarmentSegmentationOptions::exclude_support): no table top.
    if (const auto plane = find_support_plane(frame, options.support_plane))
      fg.setTo(0, support_plane_mask(frame, *plane, options.support_margin_m, fg));
  }
  if (options.largest_component && cv::countNonZero(fg) > 0) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
    int best = 0, best_area = 0;
    for (int i = 1; i < n; ++i)
      if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
        best_area = stats.at<int>(i, cv::CC_STAT_AREA);
        best = i;
      }
    if (!prior.empty()) {
      // Departure from Diss §5.4.1 (see the declaration): the region overlapping the prior most.
      std::vector<int> overlap(static_cast<std::size_t>(n), 0);
      for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x)
          if (prior.at<uchar>(y, x)) ++overlap[static_cast<std::size_t>(labels.at<int>(y, x))];
      int best_overlap = 0;
      for (int i = 1; i < n; ++i)
        if (overlap[static_cast<std::size_t>(i)] > best_overlap) {
          best_overlap = overlap[static_cast<std::size_t>(i)];
          best = i;
        }
    }
    fg = labels == best;
  }
  return fg;
}

namespace {
// Half the 5-95 % range of the depths [m].
double half_depth_range(std::vector<double> z) {
  if (z.empty()) return 0;
  std::sort(z.begin(), z.end());
  return 0.5 * (z[z.size() * 95 / 100] - z[z.size() * 5 / 100]);
}
}  // namespace

cv::Mat segment_first_frame(const core::RgbdFrame& frame, const segmentation::SkinDetector* skin,
                            const GarmentSegmentationOptions& options) {
  const cv::Mat centre = central_prior(frame.depth_m.size());
  cv::Mat mask = segment_garment(frame, skin, options, options.first_frame_mu_d_m, {}, centre);
  GarmentSegmentationOptions o = options;
  for (int k = 0; k < options.first_frame_refinements; ++k) {
    // Departure from Diss §5.4.1 (see first_frame_refinements): mu_d and sigma_t from the mask just cut.
    std::vector<double> z;
    for (int y = 0; y < mask.rows; y += 2)
      for (int x = 0; x < mask.cols; x += 2)
        if (mask.at<uchar>(y, x) && frame.depth_m.at<float>(y, x) > 0) z.push_back(frame.depth_m.at<float>(y, x));
    if (z.size() < 20) break;
    std::sort(z.begin(), z.end());
    const double mu = z[z.size() / 2];  // the median
    // With w_sink = 1 - w_source a pixel is garment while |d - mu_d| < sigma_t sqrt(ln 2) [Diss Eq. 5.38]: widen
    // sigma_t so that the mask's depths (1-99 %) plus first_frame_margin_m pass, i.e. the cut may grow by the
    // margin into depth continuing the garment.
    const double reach = std::max(mu - z[z.size() / 100], z[z.size() * 99 / 100] - mu) + options.first_frame_margin_m;
    o.graph_cut.sigma_t_m = std::max(options.graph_cut.sigma_t_m, reach / std::sqrt(std::log(2.0)));
    const cv::Mat next = segment_garment(frame, skin, o, mu, {}, mask);
    cv::Mat changed;
    cv::bitwise_xor(next, mask, changed);
    const int area = std::max(1, cv::countNonZero(mask));
    mask = next;
    if (cv::countNonZero(changed) < area / 100) break;
  }
  return mask;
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
  std::vector<int> boundary_vertices;
  Features previous_features;
  cv::Mat previous_color, previous_mask;  // for the flow correspondences
  Eigen::Matrix3Xd previous_vertices;
  bool have_previous = false;
  bool lost = false;
  double reference_area = 0;
  double reference_visible = 1;  // visible fraction after the first frame's fit
  std::optional<Eigen::Vector3d> previous_centroid;  // of the garment's 3-D points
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
}

MeshTracker::~MeshTracker() = default;
MeshTracker::MeshTracker(MeshTracker&&) noexcept = default;
MeshTracker& MeshTracker::operator=(MeshTracker&&) noexcept = default;

TrackFrameResult MeshTracker::track(const core::RgbdFrame& frame) {
  const auto t0 = Clock::now();
  double mu = 0;
  if (frames_ == 0) {
    mu = options_.segmentation.first_frame_mu_d_m;
  } else if (options_.segmentation.mu_from_mesh) {
    mu = mesh_.vertices.row(2).mean();  // Departure from Diss §5.4.1 (see GarmentSegmentationOptions)
    if (options_.segmentation.mu_from_depth_under_mesh) {
      // Departure from Diss §5.4.1: the median depth this frame reads under the mesh (see the options).
      std::vector<float> z;
      z.reserve(static_cast<std::size_t>(mesh_.size()));
      for (int i = 0; i < mesh_.size(); ++i) {
        if (!(mesh_.vertices(2, i) > 0)) continue;
        const Eigen::Vector2d p = frame.camera.project(mesh_.vertices.col(i));
        const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
        if (x < 0 || y < 0 || x >= frame.depth_m.cols || y >= frame.depth_m.rows) continue;
        const float d = frame.depth_m.at<float>(y, x);
        if (d > 0 && std::abs(d - mu) < options_.segmentation.mu_window_m) z.push_back(d);
      }
      if (z.size() * 4 >= static_cast<std::size_t>(mesh_.size())) {  // at least a quarter of the mesh reads depth
        std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
        mu = z[z.size() / 2];
      }
    }
  }
  cv::Rect roi;
  if (frames_ > 0 && options_.segmentation.roi_margin_px > 0 && !impl_->lost) {
    // Speed option: the graph over the tracked mesh's bounding box plus a margin.
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (int i = 0; i < mesh_.size(); ++i) {
      if (!(mesh_.vertices(2, i) > 0)) continue;
      const Eigen::Vector2d p = frame.camera.project(mesh_.vertices.col(i));
      x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
    }
    const int m = options_.segmentation.roi_margin_px;
    if (x1 >= x0)
      roi = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)) - m, static_cast<int>(std::floor(y0)) - m),
                     cv::Point(static_cast<int>(std::ceil(x1)) + m + 1, static_cast<int>(std::ceil(y1)) + m + 1)) &
            cv::Rect(0, 0, frame.depth_m.cols, frame.depth_m.rows);
  }
  cv::Mat prior;
  prior = triangle_id_image(mesh_.vertices, mesh_.faces, frame.camera) >= 0;
  GarmentSegmentationOptions seg = options_.segmentation;
  if (seg.exclude_support == GarmentSegmentationOptions::SupportExclusion::kWhileLost && frames_ > 0 && !impl_->lost)
    seg.exclude_support = GarmentSegmentationOptions::SupportExclusion::kOff;
  if (frames_ > 0 && seg.adaptive_sigma_t) {
    // Departure from Diss §5.4.1 (see GarmentSegmentationOptions::adaptive_sigma_t): sigma_t from the mesh's depth.
    std::vector<double> z;
    z.reserve(static_cast<std::size_t>(mesh_.size()));
    for (int i = 0; i < mesh_.size(); ++i) z.push_back(mesh_.vertices(2, i));
    seg.graph_cut.sigma_t_m = std::max(seg.graph_cut.sigma_t_m, seg.sigma_t_factor * half_depth_range(std::move(z)));
  }
  const cv::Mat mask = frames_ == 0 ? segment_first_frame(frame, skin_.get(), seg)
                                    : segment_garment(frame, skin_.get(), seg, mu, roi, prior);
  const double seg_ms = ms_since(t0);
  TrackFrameResult r = track(frame, mask);
  r.mu_d_m = mu;
  r.times.segmentation_ms = seg_ms;
  r.times.total_ms += seg_ms;
  return r;
}

std::optional<Eigen::Matrix3Xd> MeshTracker::place_canonical_model(const core::RgbdFrame& frame, const cv::Mat& mask,
                                                                   const std::vector<GraspPoint>& grasp) const {
  // 3-D points of the garment (every 2nd pixel).
  std::vector<Eigen::Vector3d> pts;
  for (int y = 0; y < mask.rows; y += 2)
    for (int x = 0; x < mask.cols; x += 2) {
      const float z = frame.depth_m.at<float>(y, x);
      if (mask.at<uchar>(y, x) && z > 0) pts.push_back(frame.camera.back_project(x, y, z));
    }
  if (pts.size() < 30) return std::nullopt;
  auto plane = [](const auto& get, int n, Eigen::Vector3d& centroid, Eigen::Matrix3d& axes) {
    centroid.setZero();
    for (int i = 0; i < n; ++i) centroid += get(i);
    centroid /= n;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d = get(i) - centroid;
      C += d * d.transpose();
    }
    // Least-squares plane: the normal is the eigenvector of the smallest eigenvalue of the scatter matrix;
    // columns ascending: (normal, minor axis, major axis).
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    axes = es.eigenvectors();
    if (axes(2, 0) > 0) axes.col(0) = -axes.col(0);  // normal toward the camera (-z)
  };
  Eigen::Vector3d c_data, c_model;
  Eigen::Matrix3d ax_data, ax_model;
  plane([&](int i) { return pts[static_cast<std::size_t>(i)]; }, static_cast<int>(pts.size()), c_data, ax_data);
  plane([&](int i) { return Eigen::Vector3d(reference_.col(i)); }, static_cast<int>(reference_.cols()), c_model, ax_model);
  if (options_.placement == TrackerOptions::Placement::kGraspPoints && grasp.size() == 2 && reference_grasp_.size() == 2) {
    // Departure from Diss §5.4.3 (see TrackerOptions::placement): the frame (e1 = unit hand-to-hand direction,
    // e3 = the plane normal made orthogonal to e1, e2 = e3 x e1) of the model onto that of the data, and the
    // hands' midpoint of the first frame onto the current one.
    auto frame_of = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& normal,
                       Eigen::Matrix3d& F) {
      const Eigen::Vector3d e1 = (b - a).normalized();
      Eigen::Vector3d e3 = normal - normal.dot(e1) * e1;
      if (!(e1.allFinite() && e3.norm() > 1e-6)) return false;
      e3.normalize();
      F.col(0) = e1;
      F.col(1) = e3.cross(e1);
      F.col(2) = e3;
      return true;
    };
    Eigen::Matrix3d F_model, F_data;
    const Eigen::Vector3d &m0 = reference_grasp_[0].point_m, &m1 = reference_grasp_[1].point_m;
    const Eigen::Vector3d &d0 = grasp[0].point_m, &d1 = grasp[1].point_m;
    if (frame_of(m0, m1, ax_model.col(0), F_model) && frame_of(d0, d1, ax_data.col(0), F_data)) {
      const Eigen::Matrix3d R = F_data * F_model.transpose();
      return Eigen::Matrix3Xd((R * (reference_.colwise() - 0.5 * (m0 + m1))).colwise() + 0.5 * (d0 + d1));
    }
  }
  // Rotation about X and Y: the model's plane normal onto the data's.
  const Eigen::Matrix3d R1 = Eigen::Quaterniond::FromTwoVectors(ax_model.col(0), ax_data.col(0)).toRotationMatrix();
  // Rotation about the normal (Z): the model's major axis onto the data's (two candidates, 180 degrees apart).
  const Eigen::Vector3d n = ax_data.col(0);
  const Eigen::Vector3d a_model = R1 * ax_model.col(2), a_data = ax_data.col(2);
  const double theta = std::atan2(n.dot(a_model.cross(a_data)), a_model.dot(a_data));
  std::optional<Eigen::Matrix3Xd> best;
  double best_score = -1, best_angle = 0;
  for (double th : {theta, theta + M_PI}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(th, n).toRotationMatrix() * R1;
    Eigen::Matrix3Xd V = (R * (reference_.colwise() - c_model)).colwise() + c_data;
    int inside = 0;
    for (int i = 0; i < V.cols(); ++i) {
      if (!(V(2, i) > 0)) continue;
      const Eigen::Vector2d p = frame.camera.project(V.col(i));
      const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
      if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x)) ++inside;
    }
    const double score = static_cast<double>(inside) / static_cast<double>(V.cols());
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

TrackFrameResult MeshTracker::track(const core::RgbdFrame& frame, const cv::Mat& mask_in) {
  const auto t_start = Clock::now();
  frame.validate("frame " + std::to_string(frames_));
  if (mask_in.type() != CV_8U || mask_in.size() != frame.depth_m.size())
    throw Error("MeshTracker::track", "mask must be CV_8U of the frame's size in frame " + std::to_string(frames_));
  Impl& s = *impl_;
  const core::Camera& cam = frame.camera;
  TrackFrameResult r;
  r.mask = mask_in != 0;
  const cv::Mat& mask = r.mask;
  double area = cv::countNonZero(mask);
  if (options_.metric_area && area > 0) {
    // Departure from Diss §5.4.3 (see TrackerOptions::metric_area): pixel area x (median depth)^2 ~ area in m^2 f^2.
    std::vector<float> z;
    for (int y = 0; y < mask.rows; y += 2)
      for (int x = 0; x < mask.cols; x += 2)
        if (mask.at<uchar>(y, x) && frame.depth_m.at<float>(y, x) > 0) z.push_back(frame.depth_m.at<float>(y, x));
    if (!z.empty()) {
      std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
      area *= static_cast<double>(z[z.size() / 2]) * z[z.size() / 2];
    }
  }
  const int n = mesh_.size();
  if (frames_ == 0) s.reference_area = std::max(1e-9, area);
  r.mask_area_fraction = area / s.reference_area;

  auto visibility = [&](const Eigen::Matrix3Xd& V) {
    r.visible.assign(static_cast<std::size_t>(n), 0);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (!(V(2, i) > 0)) continue;
      const Eigen::Vector2d p = cam.project(V.col(i));
      const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
      if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uchar>(y, x)) {
        r.visible[static_cast<std::size_t>(i)] = 1;
        ++count;
      }
    }
    r.visible_fraction = static_cast<double>(count) / n;
  };

  // Features of this frame (kept for the next frame's matching).
  auto t0 = Clock::now();
  Features current;
  const bool use_flow = options_.correspondence_source == CorrespondenceSource::kFlow;
  if (options_.variant.correspondence && !use_flow) current = s.detector->detect(frame.color, mask);
  r.features = static_cast<int>(current.size());
  r.times.features_ms = ms_since(t0);

  // [Diss §5.4.3] loss of data: the mask collapses (garment released and crumpled) or the mesh falls off it.
  visibility(mesh_.vertices);
  const bool collapsed = frames_ > 0 && (r.mask_area_fraction < options_.lost_area_fraction ||
                                         r.visible_fraction < options_.lost_visible_fraction * s.reference_visible);
  // The hands holding the garment (first frame, and while lost for the recovery test and the placement).
  std::vector<GraspPoint> grasp;
  const bool use_grasp = options_.recover_on_regrasp || options_.placement == TrackerOptions::Placement::kGraspPoints;
  if (use_grasp && skin_ && skin_->trained() && (frames_ == 0 || (options_.reinitialise && (s.lost || collapsed)))) {
    grasp = find_grasp_points(frame, skin_->detect(frame.color), mask);
    if (grasp.size() > 2) grasp = {grasp.front(), grasp.back()};  // the outer two: the garment's top corners
    r.grasp_points = static_cast<int>(grasp.size());
    if (grasp.size() == 2) r.grasp_span_m = (grasp[1].point_m - grasp[0].point_m).norm();
    if (frames_ == 0 && grasp.size() == 2) reference_grasp_ = grasp;
  }
  bool reinit_now = false;
  if (options_.reinitialise) {
    if (!s.lost && collapsed) s.lost = true;
    if (s.lost) {
      bool back = r.mask_area_fraction >= options_.recovered_area_fraction;
      if (back && options_.recover_on_regrasp && reference_grasp_.size() == 2 && skin_ && skin_->trained()) {
        // Departure from Diss §5.4.3 (see TrackerOptions::recover_on_regrasp): two hands hold it, spread again.
        const double span0 = (reference_grasp_[1].point_m - reference_grasp_[0].point_m).norm();
        back = grasp.size() == 2 && r.grasp_span_m >= options_.regrasp_span_fraction * span0;
      }
      if (back) {
        if (auto V = place_canonical_model(frame, mask, grasp)) {
          mesh_.vertices = *V;
          reinit_now = true;
          s.lost = false;
        }
      }
      if (s.lost && options_.track_while_lost) {
        // Departure from Diss §5.4.3 (see TrackerOptions::track_while_lost): minimise on through the loss.
        r.lost = true;
      } else if (s.lost) {
        r.lost = true;
        r.vertices = mesh_.vertices;
        s.previous_features = std::move(current);
        s.have_previous = false;  // the features cannot be tied to the stale mesh
        ++frames_;
        r.times.total_ms = ms_since(t_start);
        return r;
      }
    }
  } else {
    r.lost = collapsed;  // reported, but tracking goes on through it
  }
  r.reinitialised = reinit_now;

  // Correspondences with the previous frame [Diss §5.2.2].
  t0 = Clock::now();
  std::vector<Correspondence> C;
  if (options_.variant.correspondence && s.have_previous && !reinit_now) {
    if (use_flow) {
      // Departure from Diss §5.2.2.2 (see TrackerOptions::correspondence_source): dense optical flow.
      FlowStats fs;
      C = flow_correspondences(s.previous_color, frame.color, s.previous_mask, s.previous_vertices, mesh_.faces,
                               mesh_.edge_px, cam, frame.depth_m, mask, options_.flow, &fs);
      r.features = fs.seeded;
      r.matches = fs.consistent;
    } else {
      const auto matches = match_features(s.previous_features, current, options_.matching);
      r.matches = static_cast<int>(matches.size());
      C = build_correspondences(s.previous_features, current, matches, s.previous_vertices, mesh_.faces, cam,
                                frame.depth_m, mask);
    }
  }
  r.correspondences = static_cast<int>(C.size());
  r.times.matching_ms = ms_since(t0);

  // Boundary points G of this frame [Diss §5.2.4].
  t0 = Clock::now();
  BoundaryContour G;
  if (options_.variant.boundary) {
    const int step = options_.boundary_step_px > 0 ? options_.boundary_step_px
                                                   : std::max(1, static_cast<int>(std::lround(mesh_.edge_px)));
    if (options_.boundary_variant == BoundaryVariant::kNearestPoint) {
      G = extract_boundary(mask, frame.depth_m, cam, step);
    } else {
      // [Diss Fig. 5.5] centroids of contour groups, one group per boundary vertex
      G = contour_centroids(extract_boundary(mask, frame.depth_m, cam, 1),
                            static_cast<int>(s.boundary_vertices.size()));
    }
  }
  r.boundary_points = static_cast<int>(G.size());

  // Semi-implicit minimisation [Diss Eqs. 5.32-5.37]:
  //   (K + alpha I) X_t = alpha X_{t-1} + lambda_C sum (x_c - X_{t-1}^T B) B
  //                       + lambda_B sum (g - X_{t-1}^T F_i) F_i  (+ lambda_D sum (d - Z^T F_i) F_i for Z)
  // i.e. rhs = alpha V_{t-1} - sum_terms lambda grad Psi_term(V_{t-1}).
  Eigen::Matrix3Xd V = mesh_.vertices;
  const auto centroid = masked_centroid(frame, mask);
  std::optional<RigidPrediction> rigid;
  if (options_.predict_rigid && !reinit_now && !C.empty())  // Departure from Diss §5.3 (see TrackerOptions)
    rigid = predict_rigid_motion(V, C, options_.rigid, 0x5EED0000ULL + static_cast<std::uint64_t>(frames_));
  if (rigid) {
    V = rigid->motion * V;
    r.rigid_inliers = rigid->inliers;
  } else if (options_.predict_translation && !reinit_now && centroid && s.previous_centroid) {
    V.colwise() += *centroid - *s.previous_centroid;  // Departure from Diss §5.3 (see TrackerOptions)
  }
  s.previous_centroid = centroid;
  Eigen::Matrix3Xd grad(3, n), force(3, n);
  std::vector<DepthSample> D;
  std::vector<BoundaryPair> Bp;
  for (int it = 0; it < options_.max_iterations; ++it) {
    force.setZero();
    if (options_.variant.depth) {
      D = sample_depth(V, frame.depth_m, mask, cam);
      depth_energy(V, D, &grad);
      force -= options_.lambda_d * grad;
    }
    if (options_.variant.boundary && G.size() > 0) {
      Bp = boundary_pairs(V, s.boundary_vertices, G, cam);
      boundary_energy(V, Bp, &grad);
      force -= options_.lambda_b * grad;
    }
    if (!C.empty()) {
      correspondence_energy(V, C, &grad);
      force -= options_.lambda_c * grad;
    }
    if (it == 0 && options_.stable_alpha) {
      // Departure from Diss §5.3 (see TrackerOptions::stable_alpha): alpha at least the largest per-vertex data
      // stiffness h_i (Gershgorin bound of the data terms' Hessian: lambda_D per depth sample, lambda_B per boundary
      // pair, lambda_C beta_i per correspondence on the vertex); (K + alpha I) is refactorised when alpha changes.
      std::vector<double> h(static_cast<std::size_t>(n), 0.0);
      for (const auto& d : D) h[static_cast<std::size_t>(d.vertex)] += options_.lambda_d;
      for (const auto& b : Bp) h[static_cast<std::size_t>(b.vertex)] += options_.lambda_b;
      for (const auto& c : C)
        for (int k = 0; k < 3; ++k) h[static_cast<std::size_t>(c.triangle[static_cast<std::size_t>(k)])] += options_.lambda_c * c.beta(k);
      const double want = std::max(options_.alpha, *std::max_element(h.begin(), h.end()));
      if (want != s.alpha) s.factorise(want);
    }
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
  r.depth_samples = static_cast<int>(D.size());
  // Psi(V) [Diss Eq. 5.2] with the data of the last iteration.
  r.energy = smoothness_energy(V, s.K);
  if (options_.variant.depth) r.energy += options_.lambda_d * depth_energy(V, D);
  if (options_.variant.boundary) r.energy += options_.lambda_b * boundary_energy(V, Bp);
  if (!C.empty()) r.energy += options_.lambda_c * correspondence_energy(V, C);
  r.times.solve_ms = ms_since(t0);

  // A guard, not in [Diss]: the explicit data forces can make the semi-implicit step diverge (a tiny mesh meeting a
  // large mask sent vertices 700 m away, issue 9). Such a result is not kept: the previous mesh stands.
  if (frames_ > 0 && (!V.allFinite() || (V - mesh_.vertices).colwise().norm().maxCoeff() > options_.max_frame_motion_m)) {
    r.diverged = true;
    V = mesh_.vertices;
  }
  mesh_.vertices = V;
  visibility(V);
  if (frames_ == 0) {
    reference_ = V;  // the canonical model: the first frame's fitted mesh
    s.reference_visible = std::max(1e-3, r.visible_fraction);
  }
  r.vertices = V;
  s.previous_features = std::move(current);
  if (use_flow) {
    s.previous_color = frame.color.clone();  // a copy: the caller may reuse the frame's buffers
    s.previous_mask = mask.clone();
  }
  s.previous_vertices = V;
  s.have_previous = true;
  ++frames_;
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
