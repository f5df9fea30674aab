#include "clothsense/unfolding/plan_overlay.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace clothsense::unfolding {

cv::Mat draw_plan_overlay(const HeightImage& image, const PlanResult& plan) {
  image.validate("plan overlay");
  const FoldAnalysis& a = plan.analysis;
  double hi = 0;
  cv::minMaxLoc(image.height_m, nullptr, &hi);
  cv::Mat grey;
  image.height_m.convertTo(grey, CV_8U, hi > 0 ? 200.0 / hi : 0.0, 0.0);
  grey.setTo(55, image.cloth_mask & (grey < 55));  // flat cloth stays visible against the black table
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  auto tint = [&](const cv::Mat& mask, const cv::Scalar& bgr, double alpha) {
    if (mask.empty() || mask.size() != out.size()) return;
    cv::Mat colored(out.size(), CV_8UC3, bgr), blended;
    cv::addWeighted(out, 1 - alpha, colored, alpha, 0, blended);
    blended.copyTo(out, mask);
  };
  tint(a.continuity, {255, 120, 0}, 0.35);
  tint(a.ridge.mask, {0, 230, 255}, 0.55);
  if (!a.discontinuities.dc.empty()) out.setTo(cv::Scalar(255, 255, 255), a.discontinuities.dc);
  const int s = std::max(1, std::min(out.cols, out.rows) / 160);
  for (std::size_t i = 0; i < a.corners.size(); ++i) {
    const bool on = std::find(a.peak_corners.begin(), a.peak_corners.end(), static_cast<int>(i)) != a.peak_corners.end();
    const cv::Point p(static_cast<int>(std::lround(a.corners[i].position_px.x)),
                      static_cast<int>(std::lround(a.corners[i].position_px.y)));
    cv::circle(out, p, 4 * s, on ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255), s, cv::LINE_AA);
  }
  if (a.cloth_area_px > 0) {
    const cv::Point c(static_cast<int>(std::lround(a.cloth_centroid_px.x)), static_cast<int>(std::lround(a.cloth_centroid_px.y)));
    cv::drawMarker(out, c, {255, 0, 255}, cv::MARKER_CROSS, 8 * s, s, cv::LINE_AA);
  }
  if (plan.action) {
    const PullAction& p = *plan.action;
    const cv::Point t(static_cast<int>(std::lround(p.target_px.x)), static_cast<int>(std::lround(p.target_px.y)));
    cv::arrowedLine(out, p.grasp_px, t, p.toward_centroid ? cv::Scalar(0, 140, 255) : cv::Scalar(255, 80, 255), 2 * s,
                    cv::LINE_AA, 0, 0.15);
    cv::circle(out, p.grasp_px, 3 * s, {0, 0, 255}, cv::FILLED, cv::LINE_AA);
  }
  return out;
}

}  // namespace clothsense::unfolding
