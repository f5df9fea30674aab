#include "clothsense/tracking/flow_correspondence.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_correspondence.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"
#include "grey_image.hpp"

namespace clothsense::tracking {

CorrespondenceSource correspondence_source_from_string(const std::string& name) {
  if (name == "features") return CorrespondenceSource::kFeatures;
  if (name == "flow") return CorrespondenceSource::kFlow;
  throw Error("correspondence source", "unknown '" + name + "' (expected features or flow)");
}

std::string to_string(CorrespondenceSource source) {
  return source == CorrespondenceSource::kFeatures ? "features" : "flow";
}

std::optional<std::string> FlowOptions::validate() const {
  if (!(spacing_px >= 0)) return "spacing_px must be >= 0 (0 = one mesh edge length)";
  if (window_px < 5 || window_px % 2 == 0) return "window_px must be odd and >= 5";
  if (pyramid_levels < 0 || pyramid_levels > 8) return "pyramid_levels must be in [0, 8]";
  if (!(max_forward_backward_px > 0)) return "max_forward_backward_px must be positive";
  if (!(min_eigenvalue >= 0)) return "min_eigenvalue must be >= 0";
  if (!(max_motion_px > 0)) return "max_motion_px must be positive";
  if (!(global_guess_px >= 0)) return "global_guess_px must be >= 0 (0 = never)";
  return std::nullopt;
}

namespace {

// The shift of the garment between the frames: the centroid of `mask` minus that of `previous_mask` (or of the
// seeded points when there is no previous mask); (0, 0) without a current mask or under `min_px`.
cv::Point2f global_shift(const cv::Mat& previous_mask, const cv::Mat& mask, const std::vector<cv::Point2f>& p0,
                         double min_px) {
  if (min_px <= 0 || mask.empty() || p0.empty()) return {0, 0};
  const cv::Moments m1 = cv::moments(mask, true);
  if (m1.m00 <= 0) return {0, 0};
  cv::Point2d c0(0, 0);
  if (!previous_mask.empty()) {
    const cv::Moments m0 = cv::moments(previous_mask, true);
    if (m0.m00 <= 0) return {0, 0};
    c0 = {m0.m10 / m0.m00, m0.m01 / m0.m00};
  } else {
    for (const cv::Point2f& p : p0) c0 += cv::Point2d(p);
    c0 *= 1.0 / static_cast<double>(p0.size());
  }
  const cv::Point2d shift = cv::Point2d(m1.m10 / m1.m00, m1.m01 / m1.m00) - c0;
  if (shift.dot(shift) <= min_px * min_px) return {0, 0};
  return cv::Point2f(shift);
}

// The flow is tried again from the garment's shift when fewer than this fraction of the seeded points survived.
constexpr double kRetryFraction = 0.25;

struct FlowPass {
  int tracked = 0;                  // found by LK forward and backward
  std::vector<cv::Point2f> a, b;    // the consistent points and where they flowed
};

// Pyramidal LK forward and backward [Bouguet00] from `guess` (both ways; (0, 0) = none): the points that come back
// within max_forward_backward_px and moved at most max_motion_px beyond the guess. Fixed iteration criteria, so the
// result is deterministic.
FlowPass lk_pass(const cv::Mat& g0, const cv::Mat& g1, const std::vector<cv::Point2f>& p0, const cv::Point2f& guess,
                 const FlowOptions& options) {
  const cv::Size win(options.window_px, options.window_px);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  const bool guessed = guess != cv::Point2f(0, 0);
  const int flags = guessed ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
  std::vector<cv::Point2f> p1, p0_back;
  std::vector<uchar> ok1, ok0;
  std::vector<float> err1, err0;
  if (guessed)
    for (const cv::Point2f& p : p0) p1.push_back(p + guess);
  cv::calcOpticalFlowPyrLK(g0, g1, p0, p1, ok1, err1, win, options.pyramid_levels, crit, flags, options.min_eigenvalue);
  if (guessed)
    for (const cv::Point2f& p : p1) p0_back.push_back(p - guess);
  cv::calcOpticalFlowPyrLK(g1, g0, p1, p0_back, ok0, err0, win, options.pyramid_levels, crit, flags,
                           options.min_eigenvalue);
  FlowPass out;
  const double fb2 = options.max_forward_backward_px * options.max_forward_backward_px;
  const double mm2 = options.max_motion_px * options.max_motion_px;
  for (std::size_t k = 0; k < p0.size(); ++k) {
    if (!ok1[k] || !ok0[k]) continue;
    ++out.tracked;
    const cv::Point2f back = p0_back[k] - p0[k], motion = p1[k] - p0[k] - guess;
    if (static_cast<double>(back.dot(back)) > fb2 || static_cast<double>(motion.dot(motion)) > mm2) continue;
    out.a.push_back(p0[k]);
    out.b.push_back(p1[k]);
  }
  return out;
}
}  // namespace

std::vector<Correspondence> flow_correspondences(const cv::Mat& previous_image, const cv::Mat& current_image,
                                                 const cv::Mat& previous_mask, const Eigen::Matrix3Xd& V_prev,
                                                 const std::vector<std::array<int, 3>>& faces, double edge_px,
                                                 const core::Camera& camera, const cv::Mat& depth_m,
                                                 const cv::Mat& mask, const FlowOptions& options,
                                                 FlowStats* stats) {
  if (auto e = options.validate()) throw Error("FlowOptions", *e);
  const cv::Mat g0 = detail::grey_of(previous_image, "flow_correspondences", "previous image"),
                g1 = detail::grey_of(current_image, "flow_correspondences", "current image");
  const cv::Size size(camera.width, camera.height);
  if (g0.size() != size || g1.size() != size || depth_m.size() != size)
    throw Error("flow_correspondences", "images and depth must be of the camera's size " + std::to_string(size.width) +
                                            "x" + std::to_string(size.height));
  if (!previous_mask.empty() && (previous_mask.type() != CV_8U || previous_mask.size() != size))
    throw Error("flow_correspondences", "previous mask must be CV_8U of the camera's size");
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != size))
    throw Error("flow_correspondences", "mask must be CV_8U of the camera's size");
  FlowStats local;
  FlowStats& st = stats ? *stats : local;
  st = FlowStats{};

  // A regular grid over the previous mesh's projection (and the previous garment mask).
  const cv::Mat ids = triangle_id_image(V_prev, faces, camera);
  const double step = options.spacing_px > 0 ? options.spacing_px : std::max(1.0, edge_px);
  std::vector<cv::Point2f> p0;
  for (double y = step / 2; y < size.height; y += step)
    for (double x = step / 2; x < size.width; x += step) {
      const int xi = static_cast<int>(x), yi = static_cast<int>(y);
      if (ids.at<int>(yi, xi) < 0) continue;
      if (!previous_mask.empty() && !previous_mask.at<uchar>(yi, xi)) continue;
      p0.emplace_back(static_cast<float>(x), static_cast<float>(y));
    }
  st.seeded = static_cast<int>(p0.size());
  if (p0.empty()) return {};

  // Pyramidal LK forward and backward; when few points survive it and the garment moved far, again from the move.
  FlowPass pass = lk_pass(g0, g1, p0, {0, 0}, options);
  const cv::Point2f shift = global_shift(previous_mask, mask, p0, options.global_guess_px);
  if (shift != cv::Point2f(0, 0) && pass.a.size() < kRetryFraction * p0.size()) {
    FlowPass guessed = lk_pass(g0, g1, p0, shift, options);
    if (guessed.a.size() > pass.a.size()) pass = std::move(guessed), st.guess_px = shift;
  }
  st.tracked = pass.tracked;
  st.consistent = static_cast<int>(pass.a.size());
  const std::vector<cv::Point2f>&a = pass.a, &b = pass.b;
  auto out = correspondences_from_points(a, b, ids, V_prev, faces, camera, depth_m, mask);
  st.kept = static_cast<int>(out.size());
  return out;
}

}  // namespace clothsense::tracking
