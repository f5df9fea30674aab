#include "clothsense/unfolding/flap_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/error.hpp"
#include "clothsense/core/mask_regions.hpp"

namespace clothsense::unfolding {

namespace {

// Signed distance of `p` to the line through `a` with unit direction `d` [px].
double signed_distance(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& d) {
  return (p.x - a.x) * d.y - (p.y - a.y) * d.x;
}

// Whether the ray of pixel `p` meets the table plane in front of the camera (TableView::pixel_to_world's condition).
bool reaches_table(const TableView& view, const cv::Point2d& p) {
  if (view.is_orthographic()) return true;
  const Eigen::Vector3d ray_c((p.x - view.camera.cx) / view.camera.fx, (p.y - view.camera.cy) / view.camera.fy, 1.0);
  const Eigen::Vector3d d = view.T_world_camera.linear() * ray_c;
  const double s = -view.T_world_camera.translation().z() / d.z();
  return s > 0 && std::isfinite(s);
}

struct FittedLine {
  cv::Point2d point{0, 0}, direction{1, 0};  // a point and the unit direction [px]
  double rms_px = 0;                         // RMS distance of the points to the line [px]
};

// The line of `pts` (at least 2) fitted with `distance` (cv::DIST_L2: least squares; cv::DIST_HUBER: robust, so
// that a few speckle pixels do not bend it) and its RMS residual.
FittedLine fit_line(const std::vector<cv::Point>& pts, int distance = cv::DIST_L2) {
  cv::Vec4f v;
  cv::fitLine(pts, v, distance, 0, 0.01, 0.01);
  FittedLine l;
  l.direction = {v[0], v[1]};
  l.point = {v[2], v[3]};
  double s2 = 0;
  for (const cv::Point& p : pts) {
    const double d = signed_distance(cv::Point2d(p), l.point, l.direction);
    s2 += d * d;
  }
  l.rms_px = std::sqrt(s2 / static_cast<double>(pts.size()));
  return l;
}

// Whether `pts` lie on a straight line: their RMS distance to their Huber line is at most `tol_px`. `line` receives
// that line.
bool straight(const std::vector<cv::Point>& pts, double tol_px, FittedLine* line) {
  *line = fit_line(pts, cv::DIST_HUBER);
  return line->rms_px <= tol_px;
}

// The raised-layer threshold: options.pc_flat_mu_m, or fold_layer_ratio times the single layer's height b when that
// is lower; b is the 25th percentile of E over `where` (most of a folded cloth is one layer).
double raised_threshold(const HeightImage& image, const cv::Mat& where, const UnfoldOptions& options) {
  double threshold = options.pc_flat_mu_m;
  if (options.fold_layer_ratio <= 0) return threshold;
  std::vector<float> h;
  h.reserve(static_cast<std::size_t>(cv::countNonZero(where)));
  for (int y = 0; y < image.height_m.rows; ++y) {
    const float* e = image.height_m.ptr<float>(y);
    const std::uint8_t* m = where.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.height_m.cols; ++x)
      if (m[x]) h.push_back(e[x]);
  }
  if (h.empty()) return threshold;
  const auto q = h.begin() + static_cast<std::ptrdiff_t>(h.size() / 4);
  std::nth_element(h.begin(), q, h.end());
  if (*q > 0) threshold = std::min(threshold, options.fold_layer_ratio * static_cast<double>(*q));
  return threshold;
}

// A corner flap: `region` meets the outline at `on_fold` along the straight `contact`, the fold line; the free corner
// is the region's pixel farthest from it. Found when that corner lies more than 2 px from the line (a flap of a few
// pixels' depth is noise on the fold line).
void set_corner_flap(const cv::Mat& region, const std::vector<cv::Point>& on_fold, const FittedLine& contact,
                     FlapAnalysis& f) {
  std::vector<cv::Point> flap_px;
  cv::findNonZero(region, flap_px);
  double best = -1;
  for (const cv::Point& p : flap_px) {
    const double d = std::abs(signed_distance(cv::Point2d(p), contact.point, contact.direction));
    if (d > best) best = d, f.tip = p;
  }
  f.flap = region;
  f.fold_pixels = static_cast<int>(on_fold.size());
  f.fold_point = contact.point;
  f.fold_direction = contact.direction;
  f.found = best > 2.0;
}

// A folded band (a cuff, a leg folded back): `region`'s edge inside the cloth, the hem `h`, is straight; the fold line
// is parallel to it through the outline contact farthest from it, the free corner the hem's pixel nearest the
// region's centroid `c`. False (f untouched) when the contact lies within 2 px of the hem.
bool set_band_flap(const cv::Mat& region, const std::vector<cv::Point>& on_fold, const FittedLine& h,
                   const cv::Point2d& c, FlapAnalysis& f) {
  double far = 0, side = 0;  // the contact's farthest distance from the hem, and on which side it lies
  for (const cv::Point& p : on_fold) {
    const double d = signed_distance(cv::Point2d(p), h.point, h.direction);
    far = std::max(far, std::abs(d));
    side += d;
  }
  if (far <= 2.0) return false;
  const cv::Point2d normal(h.direction.y, -h.direction.x);  // signed_distance grows along it
  const cv::Point2d on_hem = h.point + (c - h.point).dot(h.direction) * h.direction;
  std::vector<cv::Point> flap_px;
  cv::findNonZero(region, flap_px);
  double best = 1e18;
  for (const cv::Point& p : flap_px) {
    const double d2 = (cv::Point2d(p) - on_hem).dot(cv::Point2d(p) - on_hem);
    if (d2 < best) best = d2, f.tip = p;
  }
  f.flap = region;
  f.fold_pixels = static_cast<int>(on_fold.size());
  f.fold_direction = h.direction;
  f.fold_point = h.point + (side >= 0 ? far : -far) * normal;
  f.found = true;
  return true;
}

}  // namespace

FlapAnalysis analyse_flap(const HeightImage& image, const UnfoldOptions& options, int min_fold_pixels) {
  image.validate("analyse_flap");
  if (auto e = options.validate()) throw Error("analyse_flap", *e);
  FlapAnalysis f;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  // The cloth's outline, 2 px wide (plus the 2 sigma over which smoothed heights fall off at the edge): a flap's
  // fold line lies on it (the crease is the cloth's edge there).
  const int ring_px = 2 + static_cast<int>(std::ceil(2 * image.smoothing_sigma_px));
  cv::Mat inner;
  cv::erode(image.cloth_mask, inner, kernel, {-1, -1}, ring_px);
  const cv::Mat outline = image.cloth_mask & ~inner;
  // The single layer's height is read inside the outline (on the whole cloth when nothing lies inside it).
  f.raised_threshold_m = raised_threshold(image, cv::countNonZero(inner) > 0 ? inner : image.cloth_mask, options);
  cv::Mat raised = image.cloth_mask & (image.height_m >= f.raised_threshold_m);
  cv::morphologyEx(raised, f.raised, cv::MORPH_OPEN, kernel);
  // The raised regions, largest first; the first that shows a straight fold line is the flap. Two kinds:
  //  - a folded corner: the region meets the outline along one straight segment, the fold line; its free corner is
  //    the region's pixel farthest from that line (the only test for the largest region until issue 18);
  //  - beyond that, a folded band (a cuff, a leg folded back): the region meets the outline on three sides, and
  //    its one edge inside the cloth, the hem, is straight; the fold line is parallel to the hem through the
  //    farthest contact, the free corner the hem's point nearest the region's centroid.
  // A line is straight when its pixels' RMS distance to it is at most 1 px plus half the outline's width; a flap
  // holds at least 2 % of the cloth.
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(f.raised, labels, stats, centroids, 8, CV_32S);
  std::vector<int> order;
  for (int i = 1; i < count; ++i) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  constexpr int kMaxCandidates = 4;  // regions tried
  const double tol_px = 1.0 + 0.5 * ring_px;
  // A flap holds at least 2 % of the cloth (smaller raised regions are a seam, a wrinkle's crest or noise).
  const int min_area_px = std::max(1, cv::countNonZero(image.cloth_mask) / 50);
  cv::Mat outline_band;
  cv::dilate(outline, outline_band, kernel);
  for (std::size_t k = 0; k < order.size() && k < static_cast<std::size_t>(kMaxCandidates); ++k) {
    const cv::Mat region = labels == order[k];
    std::vector<cv::Point> on_fold;
    cv::findNonZero(region & outline, on_fold);
    if (static_cast<int>(on_fold.size()) < std::max(2, min_fold_pixels)) continue;
    if (stats.at<int>(order[k], cv::CC_STAT_AREA) < min_area_px) break;  // smaller ones follow
    FittedLine contact;
    const bool contact_straight = straight(on_fold, tol_px, &contact);
    if (contact_straight) {
      set_corner_flap(region, on_fold, contact, f);
      if (f.found) return f;
      continue;
    }
    // A folded band: its edge inside the cloth (boundary pixels away from the outline) is the hem.
    cv::Mat eroded;
    cv::erode(region, eroded, kernel);
    std::vector<cv::Point> hem;
    cv::findNonZero(region & ~eroded & ~outline_band, hem);
    if (static_cast<int>(hem.size()) < std::max(2, min_fold_pixels)) continue;
    FittedLine h;
    const bool hem_straight = straight(hem, tol_px, &h);
    if (!hem_straight) continue;
    const cv::Point2d c(centroids.at<double>(order[k], 0), centroids.at<double>(order[k], 1));
    if (set_band_flap(region, on_fold, h, c, f)) return f;
  }
  // No straight fold line: the largest region's contact, straight or not (the flap planner as it was before).
  const cv::Mat raised_px = f.raised;
  const double threshold_m = f.raised_threshold_m;
  f = FlapAnalysis{};
  f.raised = raised_px;
  f.raised_threshold_m = threshold_m;
  f.flap = core::largest_component(f.raised);
  std::vector<cv::Point> on_fold;
  cv::findNonZero(f.flap & outline, on_fold);
  if (static_cast<int>(on_fold.size()) >= std::max(2, min_fold_pixels)) set_corner_flap(f.flap, on_fold, fit_line(on_fold), f);
  else f.fold_pixels = static_cast<int>(on_fold.size());
  return f;
}

PlanResult plan_flap(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options,
                     FlapAnalysis* analysis) {
  const FlapAnalysis f = analyse_flap(image, options);
  if (analysis) *analysis = f;
  if (!f.found) {
    PlanResult r = plan_phase2(image, seed, options);
    r.note = "no flap on the outline: [Diss]'s phase 2 (" + r.note + ")";
    return r;
  }
  const cv::Point2d tip(f.tip);
  const double d = signed_distance(tip, f.fold_point, f.fold_direction);
  const cv::Point2d normal(f.fold_direction.y, -f.fold_direction.x);  // signed_distance grows along it
  const cv::Point2d foot = tip - d * normal;
  const cv::Point2d g = tip + 0.1 * (foot - tip);
  const cv::Point grasp(static_cast<int>(std::lround(g.x)), static_cast<int>(std::lround(g.y)));
  cv::Point2d target = g - 2 * signed_distance(g, f.fold_point, f.fold_direction) * normal;
  // A target whose ray never meets the table (beyond the horizon of an oblique view) is moved back toward the grasp
  // until it does.
  for (int i = 0; i < 30 && !reaches_table(image.view, target); ++i) target = g + 0.5 * (target - g);
  const Eigen::Vector3d gw = image.view.pixel_to_world(g.x, g.y, 0.0), tw = image.view.pixel_to_world(target.x, target.y, 0.0);
  PlanResult r;
  // The cloth's area and centroid, as [Diss]'s analysis gives them (the JSON's cloth_pixels).
  const cv::Moments m = cv::moments(image.cloth_mask, true);
  r.analysis.cloth_area_px = static_cast<int>(m.m00);
  if (m.m00 > 0) r.analysis.cloth_centroid_px = {m.m10 / m.m00, m.m01 / m.m00};
  PullAction a = make_pull(image, grasp, image_angle_rad(target.x - g.x, target.y - g.y), (tw - gw).norm(), options);
  a.phase = PullPhase::kPhase2;
  a.toward_centroid = false;
  r.action = a;
  r.note = "flap: its free corner put down across the fold line";
  return r;
}

PlanResult plan_next(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options) {
  return options.planner == Planner::kFlap ? plan_flap(image, seed, options) : plan_phase2(image, seed, options);
}

}  // namespace clothsense::unfolding
