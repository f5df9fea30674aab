#include "clothsense/unfolding/unfold_planner.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::unfolding {

const char* to_string(DirectionRule rule) {
  switch (rule) {
    case DirectionRule::kAllCornersOnPeakSurface: return "all_corners_on_peak_surface";
    case DirectionRule::kCandidatesOnPeakRidge: return "candidates_on_peak_ridge";
  }
  return "?";
}

const char* to_string(Planner planner) { return planner == Planner::kDiss ? "diss" : "flap"; }

UnfoldOptions UnfoldOptions::diss() {
  UnfoldOptions o;
  o.planner = Planner::kDiss;                   // [Diss §4.3]
  o.height_smoothing_sigma_px = 0;  // [Diss §4.3.3]: its simulated image was clean
  o.clip_to_workspace = false;      // not in [Diss]
  o.direction_rule = DirectionRule::kAllCornersOnPeakSurface;  // [Diss App. A.4]
  o.corners.outer_contour_only = false;  // [Diss §4.3.2]: Harris on the mask as it is, holes included
  o.fold_layer_ratio = 0;                // the flap planner's, not [Diss]'s
  return o;
}

std::optional<std::string> UnfoldOptions::validate() const {
  if (!(peak_fraction > 0 && peak_fraction <= 1)) return "peak_fraction must be in (0, 1]";
  if (auto e = corners.validate()) return "corners: " + *e;
  if (!(discontinuity_th_m > 0)) return "discontinuity_th_m must be positive";
  if (!(height_smoothing_sigma_px >= 0 && height_smoothing_sigma_px <= 50))
    return "height_smoothing_sigma_px must be in [0, 50]";
  if (!(corner_match_radius_px >= 0)) return "corner_match_radius_px must be >= 0";
  if (!(away_distance_m > 0)) return "away_distance_m must be positive";
  if (!(toward_fraction > 0)) return "toward_fraction must be positive";
  if (!(lift_height_m >= 0)) return "lift_height_m must be >= 0";
  if (clip_to_workspace && !(workspace_x_max_m > workspace_x_min_m && workspace_y_max_m > workspace_y_min_m))
    return "the workspace rectangle is empty";
  if (!(phase1_step_deg > 0 && phase1_step_deg <= 360)) return "phase1_step_deg must be in (0, 360]";
  if (!(pc_flat_mu_m > 0)) return "pc_flat_mu_m must be positive";
  if (!(fold_layer_ratio >= 0 && fold_layer_ratio <= 10)) return "fold_layer_ratio must be in [0, 10]";
  return std::nullopt;
}

namespace {

void check(const HeightImage& image, const UnfoldOptions& options) {
  if (auto e = options.validate()) throw Error("unfold options", *e);
  image.validate("unfold planner input");
}

bool near_mask(const cv::Mat& mask, const cv::Point2d& p, double radius) {
  const int r = static_cast<int>(std::ceil(radius));
  const int cx = static_cast<int>(std::lround(p.x)), cy = static_cast<int>(std::lround(p.y));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > radius * radius) continue;
      const int x = cx + dx, y = cy + dy;
      if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<std::uint8_t>(y, x)) return true;
    }
  return false;
}

cv::Point2d mask_centroid(const cv::Mat& mask, int* area) {
  const cv::Moments m = cv::moments(mask, true);
  if (area) *area = static_cast<int>(std::lround(m.m00));
  if (m.m00 <= 0) return {0, 0};
  return {m.m10 / m.m00, m.m01 / m.m00};
}

}  // namespace

FoldAnalysis analyse_folds(const HeightImage& image, const UnfoldOptions& options) {
  check(image, options);
  FoldAnalysis a;
  a.cloth_centroid_px = mask_centroid(image.cloth_mask, &a.cloth_area_px);
  cv::Mat E = image.height_m;
  if (options.height_smoothing_sigma_px > 0) {
    // Departure from Diss §4.3.3 (only when enabled): smooth E over the cloth (normalised
    // convolution, so the table does not bleed in) before steps one and three.
    cv::Mat w, num;
    image.cloth_mask.convertTo(w, CV_32F, 1.0 / 255.0);
    cv::GaussianBlur(image.height_m, num, cv::Size(), options.height_smoothing_sigma_px);
    cv::GaussianBlur(w, w, cv::Size(), options.height_smoothing_sigma_px);
    E = cv::Mat::zeros(num.size(), CV_32F);
    cv::divide(num, cv::max(w, 1e-6), E);
    E.setTo(0.0f, ~image.cloth_mask);
  }
  if (a.cloth_area_px == 0) {
    a.continuity = cv::Mat::zeros(image.height_m.size(), CV_8U);
    a.ridge.mask = a.continuity.clone();
    return a;
  }
  a.ridge = find_peak_ridge(E, image.cloth_mask, options.peak_fraction);              // step one, Eq. 4.1
  a.corners = find_mask_corners(image.cloth_mask, options.corners);                   // step two, C_L
  a.discontinuities = find_discontinuities(E, image.cloth_mask, options.discontinuity_th_m);  // step three, Eq. 4.2
  a.continuity = continuity_region(a.ridge.mask, a.discontinuities.dc, image.cloth_mask);    // step four, C_P
  // [Diss Eq. 4.3]  C_C = C_L ∩ C_P: the corners on the peak's surface.
  for (std::size_t i = 0; i < a.corners.size(); ++i) {
    const cv::Point2d p = a.corners[i].position_px;
    if (near_mask(a.continuity, p, options.corner_match_radius_px)) a.peak_corners.push_back(static_cast<int>(i));
    a.corner_on_ridge.push_back(near_mask(a.ridge.mask, p, options.corner_match_radius_px));
  }
  return a;
}

std::vector<double> phase1_angles_rad(const UnfoldOptions& options) {
  // [Diss §4.2] "pulling at individual corners every d degrees (d is set to be 45)", counter-clockwise;
  // [Diss §4.4.1] the sequence 0, 45, 90, …, 315 with 0 toward the image bottom.
  std::vector<double> a;
  const int n = static_cast<int>(std::floor(360.0 / options.phase1_step_deg + 1e-9));
  for (int i = 0; i < n; ++i) a.push_back(i * options.phase1_step_deg * M_PI / 180.0);
  return a;
}

std::optional<cv::Point> boundary_point(const cv::Mat& mask, const cv::Point2d& c, double angle_rad) {
  const cv::Point2d dir = image_direction(angle_rad);
  std::optional<cv::Point> last;
  const double max_t = std::hypot(mask.cols, mask.rows);
  for (double t = 0; t <= max_t; t += 0.5) {
    const int x = static_cast<int>(std::lround(c.x + t * dir.x)), y = static_cast<int>(std::lround(c.y + t * dir.y));
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) break;
    if (mask.at<std::uint8_t>(y, x)) last = cv::Point(x, y);
  }
  return last;
}

PullAction make_pull(const HeightImage& image, cv::Point grasp_px, double direction_rad, double distance_m,
                     const UnfoldOptions& options) {
  PullAction a;
  a.grasp_px = grasp_px;
  a.grasp_point_m = image.surface_point(grasp_px.x, grasp_px.y);
  a.direction_rad = std::fmod(direction_rad + 4 * M_PI, 2 * M_PI);
  a.direction_px = image_direction(a.direction_rad);
  // The image direction on the table: map a short step along it to the plane z = 0.
  constexpr double kStepPx = 10.0;
  const Eigen::Vector3d w0 = image.view.pixel_to_world(grasp_px.x, grasp_px.y, 0.0);
  const Eigen::Vector3d w1 =
      image.view.pixel_to_world(grasp_px.x + kStepPx * a.direction_px.x, grasp_px.y + kStepPx * a.direction_px.y, 0.0);
  Eigen::Vector3d d = w1 - w0;
  d.z() = 0;
  a.direction_world = d.normalized();
  if (options.clip_to_workspace) {
    // Departure from Diss §4.3.6 (only when enabled): the target stays inside the workspace.
    const Eigen::Vector2d p(a.grasp_point_m.x(), a.grasp_point_m.y()), d2(a.direction_world.x(), a.direction_world.y());
    double t_max = distance_m;
    const double lo[2] = {options.workspace_x_min_m, options.workspace_y_min_m};
    const double hi[2] = {options.workspace_x_max_m, options.workspace_y_max_m};
    for (int k = 0; k < 2; ++k) {
      if (d2(k) > 1e-12) t_max = std::min(t_max, (hi[k] - p(k)) / d2(k));
      if (d2(k) < -1e-12) t_max = std::min(t_max, (lo[k] - p(k)) / d2(k));
    }
    distance_m = std::max(0.0, t_max);
  }
  a.distance_m = distance_m;
  a.target_point_m = a.grasp_point_m + distance_m * a.direction_world;
  const Eigen::Vector2d t = image.view.world_to_pixel(Eigen::Vector3d(a.target_point_m.x(), a.target_point_m.y(), 0.0));
  a.target_px = {t.x(), t.y()};
  a.lift_height_m = options.lift_height_m;
  return a;
}

PlanResult plan_phase1(const HeightImage& image, int direction_index, const UnfoldOptions& options) {
  check(image, options);
  const std::vector<double> angles = phase1_angles_rad(options);
  if (direction_index < 0 || direction_index >= static_cast<int>(angles.size()))
    throw Error("plan_phase1", "direction index " + std::to_string(direction_index) + " is not in 0.." +
                                   std::to_string(angles.size() - 1));
  PlanResult r;
  r.analysis.cloth_centroid_px = mask_centroid(image.cloth_mask, &r.analysis.cloth_area_px);
  if (r.analysis.cloth_area_px == 0) {
    r.note = "no cloth in the image";
    return r;
  }
  const double d = angles[direction_index];
  // [Diss App. A.4 1(a)] locate all corner positions on the cloth.
  r.analysis.corners = find_mask_corners(image.cloth_mask, options.corners);
  // 1(b)i. the point on the cloth d degrees from the centroid (the cloth's edge along that ray).
  const auto edge = boundary_point(image.cloth_mask, r.analysis.cloth_centroid_px, d);
  if (!edge) {
    r.note = "no cloth along the ray";
    return r;
  }
  // 1(b)ii. the corner closest to it.
  cv::Point grasp = *edge;
  int best = -1;
  double best_d2 = 1e300;
  for (std::size_t i = 0; i < r.analysis.corners.size(); ++i) {
    const cv::Point2d q = r.analysis.corners[i].grasp_px;
    const double d2 = (q.x - edge->x) * (q.x - edge->x) + (q.y - edge->y) * (q.y - edge->y);
    if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(i);
  }
  if (best >= 0) grasp = r.analysis.corners[best].grasp_px;
  // 1(b)iii. grasp the corner and move the cloth outward from the centroid at d degrees.
  PullAction a = make_pull(image, grasp, d, options.away_distance_m, options);
  a.phase = PullPhase::kPhase1;
  a.toward_centroid = false;
  a.direction_index = direction_index;
  a.corner_index = best;
  r.action = a;
  r.note = best >= 0 ? "phase 1: corner nearest to the edge point" : "phase 1: no corner found, edge point itself";
  return r;
}

PlanResult plan_phase2(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options) {
  PlanResult r;
  r.analysis = analyse_folds(image, options);
  const FoldAnalysis& a = r.analysis;
  if (a.cloth_area_px == 0) {
    r.note = "no cloth in the image";
    return r;
  }
  if (a.corners.empty()) {
    r.note = "no corners on the cloth";
    return r;
  }
  // [Diss §4.3.6] candidates: the corners with C_C = 1; "the final grasp point is selected arbitrarily".
  std::vector<int> candidates = a.peak_corners;
  bool fallback = false;
  if (candidates.empty()) {
    // Departure from Diss §4.3.6 (which does not say what happens when C_C is empty): choose among
    // all corners C_L, and pull toward the centroid (the peak is then on a fold of its own).
    fallback = true;
    for (std::size_t i = 0; i < a.corners.size(); ++i) candidates.push_back(static_cast<int>(i));
  }
  core::Rng rng(seed);
  const int pick = candidates[rng.uniform_int(0, static_cast<int>(candidates.size()) - 1)];
  const MaskCorner& c = a.corners[pick];
  // Direction: "if all corners lie on the peak region surface, pull away from the centroid;
  // otherwise the cloth is assumed to contain a fold, and it is pulled toward the centroid".
  bool away = false;
  if (!fallback) {
    if (options.direction_rule == DirectionRule::kAllCornersOnPeakSurface) {
      away = a.peak_corners.size() == a.corners.size();
    } else {
      away = true;
      for (int i : a.peak_corners) away = away && a.corner_on_ridge[i];
    }
  }
  const cv::Point2d g(c.grasp_px.x, c.grasp_px.y);
  const cv::Point2d to_centroid = a.cloth_centroid_px - g;
  PullAction act;
  if (away) {
    const double angle = std::hypot(to_centroid.x, to_centroid.y) > 1e-9 ? image_angle_rad(-to_centroid.x, -to_centroid.y)
                                                                         : c.orientation_rad;
    act = make_pull(image, c.grasp_px, angle, options.away_distance_m, options);
  } else {
    const Eigen::Vector3d gw = image.view.pixel_to_world(g.x, g.y, 0.0);
    const Eigen::Vector3d cw = image.view.pixel_to_world(a.cloth_centroid_px.x, a.cloth_centroid_px.y, 0.0);
    const double dist = options.toward_fraction * (cw - gw).norm();
    const double angle = std::hypot(to_centroid.x, to_centroid.y) > 1e-9 ? image_angle_rad(to_centroid.x, to_centroid.y)
                                                                         : c.orientation_rad + M_PI;
    act = make_pull(image, c.grasp_px, angle, std::max(dist, 1e-3), options);
  }
  act.phase = PullPhase::kPhase2;
  act.toward_centroid = !away;
  act.corner_index = pick;
  r.action = act;
  if (fallback)
    r.note = "C_C empty: a corner of C_L, pulled toward the centroid (our fallback)";
  else if (away)
    r.note = options.direction_rule == DirectionRule::kAllCornersOnPeakSurface
                 ? "all corners on the peak's surface (C_C = C_L): pull away from the centroid"
                 : "every corner of C_C on the peak ridge: pull away from the centroid";
  else
    r.note = options.direction_rule == DirectionRule::kAllCornersOnPeakSurface
                 ? "some corners off the peak's surface (a fold): pull toward the centroid"
                 : "a corner of C_C off the peak ridge (a fold): pull toward the centroid";
  return r;
}

}  // namespace clothsense::unfolding
