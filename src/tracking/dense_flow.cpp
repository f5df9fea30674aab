#include "clothsense/tracking/dense_flow.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "clothsense/core/error.hpp"
#include "grey_image.hpp"

namespace clothsense::tracking {

std::optional<std::string> DenseFlowOptions::validate() const {
  if (preset < 0 || preset > 2) return "preset must be 0 (ultrafast), 1 (fast) or 2 (medium)";
  if (finest_scale < -1 || finest_scale > 4) return "finest_scale must be in [-1, 4]";
  if (refinement_iterations < -1 || refinement_iterations > 100) return "refinement_iterations must be in [-1, 100]";
  if (margin_px < 0) return "margin_px must be >= 0";
  if (!(sigma_fb_px > 0)) return "sigma_fb_px must be positive";
  if (!(max_forward_backward_px > 0)) return "max_forward_backward_px must be positive";
  if (!(occlusion_m > 0)) return "occlusion_m must be positive";
  return std::nullopt;
}

DenseFlow::DenseFlow(const DenseFlowOptions& options) : options_(options) {
  if (auto e = options_.validate()) throw Error("DenseFlowOptions", *e);
}

namespace {

// Bilinear read of a CV_32FC2 field at (x, y) (clamped to the field).
cv::Vec2f bilinear(const cv::Mat& field, double x, double y) {
  x = std::clamp(x, 0.0, field.cols - 1.0);
  y = std::clamp(y, 0.0, field.rows - 1.0);
  const int x0 = std::min(static_cast<int>(x), field.cols - 2 < 0 ? 0 : field.cols - 2);
  const int y0 = std::min(static_cast<int>(y), field.rows - 2 < 0 ? 0 : field.rows - 2);
  const int x1 = std::min(x0 + 1, field.cols - 1), y1 = std::min(y0 + 1, field.rows - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  return (1 - fx) * (1 - fy) * field.at<cv::Vec2f>(y0, x0) + fx * (1 - fy) * field.at<cv::Vec2f>(y0, x1) +
         (1 - fx) * fy * field.at<cv::Vec2f>(y1, x0) + fx * fy * field.at<cv::Vec2f>(y1, x1);
}

// The depth at (x, y) on `mask`: the rounded pixel, else the nearest valid one of its 3x3; 0 = none.
float depth_at(const cv::Mat& depth_m, const cv::Mat& mask, double x, double y) {
  const int xr = static_cast<int>(std::lround(x)), yr = static_cast<int>(std::lround(y));
  float best_z = 0;
  double best = 1e9;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xi = xr + dx, yi = yr + dy;
      if (xi < 0 || yi < 0 || xi >= depth_m.cols || yi >= depth_m.rows) continue;
      if (!mask.empty() && !mask.at<uchar>(yi, xi)) continue;
      const float z = depth_m.at<float>(yi, xi);
      if (!(z > 0)) continue;
      const double d2 = (xi - x) * (xi - x) + (yi - y) * (yi - y);
      if (d2 < best) best = d2, best_z = z;
    }
  return best_z;
}

cv::Ptr<cv::DISOpticalFlow> make_dis(const DenseFlowOptions& o) {
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(o.preset);
  if (o.finest_scale >= 0) dis->setFinestScale(o.finest_scale);
  if (o.refinement_iterations >= 0) dis->setVariationalRefinementIterations(o.refinement_iterations);
  dis->setUseSpatialPropagation(o.spatial_propagation);
  return dis;
}
}  // namespace

std::vector<VertexTarget> DenseFlow::targets(const cv::Mat& previous_image, const cv::Mat& previous_depth_m,
                                             const cv::Mat& previous_mask, const cv::Mat& current_image,
                                             const cv::Mat& current_depth_m, const cv::Mat& current_mask,
                                             const Eigen::Matrix3Xd& V_prev, const core::Camera& camera,
                                             DenseFlowStats* stats) const {
  const cv::Mat g0 = detail::grey_of(previous_image, "DenseFlow", "previous image"),
                g1 = detail::grey_of(current_image, "DenseFlow", "current image");
  const cv::Size size(camera.width, camera.height);
  for (const cv::Mat* m : {&g0, &g1, &previous_depth_m, &current_depth_m})
    if (m->size() != size) throw Error("DenseFlow", "images and depths must be of the camera's size");
  for (const cv::Mat* m : {&previous_mask, &current_mask})
    if (m->type() != CV_8U || m->size() != size) throw Error("DenseFlow", "masks must be CV_8U of the camera's size");
  DenseFlowStats local;
  DenseFlowStats& st = stats ? *stats : local;
  st = DenseFlowStats{};

  // The flow's box: both masks, grown by the margin (DIS needs some room for its patches).
  cv::Rect box = cv::boundingRect(previous_mask) | cv::boundingRect(current_mask);
  if (box.area() <= 0) return {};
  box.x -= options_.margin_px, box.y -= options_.margin_px;
  box.width += 2 * options_.margin_px, box.height += 2 * options_.margin_px;
  box &= cv::Rect(0, 0, size.width, size.height);
  if (box.width < 16 || box.height < 16) return {};
  cv::Mat F, B;  // forward (previous -> current) and backward flow over the box
  const cv::Ptr<cv::DISOpticalFlow> dis = make_dis(options_);
  const cv::Mat c0 = g0(box).clone(), c1 = g1(box).clone();  // DIS needs continuous images
  dis->calc(c0, c1, F);
  dis->calc(c1, c0, B);

  std::vector<VertexTarget> out;
  out.reserve(static_cast<std::size_t>(V_prev.cols()));
  const double fb_max2 = options_.max_forward_backward_px * options_.max_forward_backward_px;
  const double two_sigma2 = 2 * options_.sigma_fb_px * options_.sigma_fb_px;
  for (int i = 0; i < V_prev.cols(); ++i) {
    const Eigen::Vector3d v = V_prev.col(i);
    if (!(v.z() > 0)) continue;
    const Eigen::Vector2d u = camera.project(v);
    if (!(u.x() >= box.x && u.y() >= box.y && u.x() <= box.x + box.width - 1 && u.y() <= box.y + box.height - 1))
      continue;
    // Seen in the previous frame: on its mask, and not behind the surface seen there.
    const float z_seen = depth_at(previous_depth_m, previous_mask, u.x(), u.y());
    if (!(z_seen > 0) || v.z() > z_seen + options_.occlusion_m) continue;
    ++st.visible;
    const cv::Vec2f f = bilinear(F, u.x() - box.x, u.y() - box.y);
    const Eigen::Vector2d u1(u.x() + f[0], u.y() + f[1]);
    const cv::Vec2f b = bilinear(B, u1.x() - box.x, u1.y() - box.y);
    const double fb2 = (u1.x() + b[0] - u.x()) * (u1.x() + b[0] - u.x()) + (u1.y() + b[1] - u.y()) * (u1.y() + b[1] - u.y());
    if (fb2 > fb_max2) continue;
    ++st.consistent;
    const float z1 = depth_at(current_depth_m, current_mask, u1.x(), u1.y());
    if (!(z1 > 0)) continue;
    VertexTarget t;
    t.vertex = i;
    t.target_m = camera.back_project(u1.x(), u1.y(), z1);
    t.weight = std::exp(-fb2 / two_sigma2);
    t.from_px = u;
    t.to_px = u1;
    out.push_back(t);
  }
  st.kept = static_cast<int>(out.size());
  return out;
}

}  // namespace clothsense::tracking
