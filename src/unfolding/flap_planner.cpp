#include "clothsense/unfolding/flap_planner.hpp"

#include <cmath>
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

}  // namespace

FlapAnalysis analyse_flap(const HeightImage& image, const UnfoldOptions& options, int min_fold_pixels) {
  image.validate("analyse_flap");
  if (auto e = options.validate()) throw Error("analyse_flap", *e);
  FlapAnalysis f;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat raised = image.cloth_mask & (image.height_m >= options.pc_flat_mu_m);
  cv::morphologyEx(raised, f.raised, cv::MORPH_OPEN, kernel);
  f.flap = core::largest_component(f.raised);
  // The cloth's outline, two pixels wide: a flap's fold line lies on it (the crease is the cloth's edge there).
  cv::Mat inner;
  cv::erode(image.cloth_mask, inner, kernel, {-1, -1}, 2);
  const cv::Mat outline = image.cloth_mask & ~inner;
  std::vector<cv::Point> on_fold;
  cv::findNonZero(f.flap & outline, on_fold);
  f.fold_pixels = static_cast<int>(on_fold.size());
  if (f.fold_pixels < std::max(2, min_fold_pixels)) return f;
  cv::Vec4f line;
  cv::fitLine(on_fold, line, cv::DIST_L2, 0, 0.01, 0.01);
  f.fold_direction = {line[0], line[1]};
  f.fold_point = {line[2], line[3]};
  std::vector<cv::Point> flap_px;
  cv::findNonZero(f.flap, flap_px);
  double best = -1;
  for (const cv::Point& p : flap_px) {
    const double d = std::abs(signed_distance(cv::Point2d(p), f.fold_point, f.fold_direction));
    if (d > best) best = d, f.tip = p;
  }
  f.found = best > 2.0;  // a flap of a few pixels' depth is noise on the fold line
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
  const cv::Point2d target = g - 2 * signed_distance(g, f.fold_point, f.fold_direction) * normal;
  const Eigen::Vector3d gw = image.view.pixel_to_world(g.x, g.y, 0.0), tw = image.view.pixel_to_world(target.x, target.y, 0.0);
  PlanResult r;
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
