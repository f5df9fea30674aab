// Sensor models on top of the ray-cast renderer (see sensor_models.hpp).

#include "clothsense/simulation/sensor_models.hpp"

#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

namespace {

constexpr double kPi = 3.14159265358979323846;

void add_color_noise(cv::Mat& bgr, double sigma, core::Rng& rng) {
  if (sigma <= 0) return;
  for (int y = 0; y < bgr.rows; ++y) {
    auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x)
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<std::uint8_t>(row[x][c] + rng.normal(0.0, sigma));
  }
}

void check_truth_camera(const RenderOutput& truth, const core::Camera& camera, const std::string& where) {
  if (truth.depth_m.empty()) throw Error(where, "the render is empty");
  if (truth.depth_m.cols != camera.width || truth.depth_m.rows != camera.height)
    throw Error(where, "render " + std::to_string(truth.depth_m.cols) + "x" + std::to_string(truth.depth_m.rows) +
                           " does not match the sensor camera " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height));
}

}  // namespace

std::optional<std::string> KinectOptions::validate() const {
  if (auto e = camera.validate()) return "camera: " + *e;
  if (axial_sigma_1m_m < 0) return "axial_sigma_1m_m must be non-negative";
  if (quantisation_m < 0) return "quantisation_m must be non-negative";
  if (!(min_depth_m >= 0) || !(max_depth_m > min_depth_m)) return "need 0 <= min_depth_m < max_depth_m";
  if (!(edge_jump_fraction > 0)) return "edge_jump_fraction must be positive";
  if (!(grazing_max_deg > 0 && grazing_max_deg <= 90)) return "grazing_max_deg must lie in (0, 90]";
  if (color_noise_sigma < 0) return "color_noise_sigma must be non-negative";
  return std::nullopt;
}

core::RgbdFrame kinect_frame(const RenderOutput& truth, const KinectOptions& o, core::Rng& rng) {
  if (auto e = o.validate()) throw Error("KinectOptions", *e);
  check_truth_camera(truth, o.camera, "kinect_frame");
  const core::Camera& cam = o.camera;
  const int W = cam.width, H = cam.height;
  const double cos_grazing = std::cos(o.grazing_max_deg * kPi / 180.0);
  core::RgbdFrame frame;
  frame.camera = cam;
  frame.depth_m = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  const cv::Mat& z = truth.depth_m;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double zt = z.at<float>(y, x);
      if (zt <= 0 || zt < o.min_depth_m || zt > o.max_depth_m) continue;
      // Holes at depth discontinuities: the projector's pattern is lost on edges.
      bool edge = false;
      const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& d : nb) {
        const int xn = x + d[0], yn = y + d[1];
        if (xn < 0 || yn < 0 || xn >= W || yn >= H) continue;
        const double zn = z.at<float>(yn, xn);
        if (zn <= 0 || std::abs(zn - zt) > o.edge_jump_fraction * zt) {
          edge = true;
          break;
        }
      }
      if (edge) continue;
      // Holes at grazing angles: cos θ = |n · r̂| with r̂ the unit viewing ray.
      const cv::Vec3f n = truth.normal_camera.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d r = Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0).normalized();
      const double cos_theta = std::abs(n[0] * r.x() + n[1] * r.y() + n[2] * r.z());
      if (cos_theta < cos_grazing) continue;
      double zm = zt;
      if (o.noise) zm += rng.normal(0.0, kinect_axial_sigma_m(o, zt));  // σ(z) = σ_1m · z²
      if (o.quantisation_m > 0) zm = std::round(zm / o.quantisation_m) * o.quantisation_m;
      if (zm < o.min_depth_m || zm > o.max_depth_m) continue;
      frame.depth_m.at<float>(y, x) = static_cast<float>(zm);
    }
  frame.color = truth.color.clone();
  if (o.noise) add_color_noise(frame.color, o.color_noise_sigma, rng);
  return frame;
}

RgbdCapture capture_rgbd(const Renderer& renderer, const RenderScene& scene, const Eigen::Isometry3d& T_world_camera,
                         const KinectOptions& options, core::Rng& rng) {
  if (auto e = options.validate()) throw Error("KinectOptions", *e);
  RgbdCapture c;
  c.truth = renderer.render(scene, options.camera, T_world_camera);
  c.frame = kinect_frame(c.truth, options, rng);
  c.mask = c.truth.mask;
  return c;
}

std::optional<std::string> StereoOptions::validate() const {
  if (auto e = camera.validate()) return "camera: " + *e;
  if (!(baseline_m > 0)) return "baseline_m must be positive";
  if (!(right_gain > 0)) return "right_gain must be positive";
  if (image_noise_sigma < 0) return "image_noise_sigma must be non-negative";
  return std::nullopt;
}

StereoPair capture_stereo(const Renderer& renderer, const RenderScene& scene, const Eigen::Isometry3d& T_world_left,
                          const StereoOptions& o, core::Rng& rng) {
  if (auto e = o.validate()) throw Error("StereoOptions", *e);
  StereoPair p;
  p.camera = o.camera;
  p.baseline_m = o.baseline_m;
  p.T_world_left = T_world_left;
  // Rectified rig: the right camera has the left's orientation, shifted by B along the left's x.
  const Eigen::Isometry3d T_world_right = T_world_left * Eigen::Translation3d(o.baseline_m, 0.0, 0.0);
  p.truth_left = renderer.render(scene, o.camera, T_world_left);
  const RenderOutput right = renderer.render(scene, o.camera, T_world_right);
  p.left = p.truth_left.color.clone();
  p.right = right.color.clone();
  // The right camera's photometric response differs: I_r' = gain · I_r + offset [Diss §3.2.2].
  p.right.convertTo(p.right, CV_8UC3, o.right_gain, o.right_offset);
  if (o.noise) {
    add_color_noise(p.left, o.image_noise_sigma, rng);
    add_color_noise(p.right, o.image_noise_sigma, rng);
  }
  p.depth_m = p.truth_left.depth_m.clone();
  p.mask = p.truth_left.mask.clone();
  p.disparity_px = cv::Mat(p.depth_m.size(), CV_32F, cv::Scalar(0));
  const double fB = o.camera.fx * o.baseline_m;
  for (int y = 0; y < p.depth_m.rows; ++y)
    for (int x = 0; x < p.depth_m.cols; ++x) {
      const float z = p.depth_m.at<float>(y, x);
      if (z > 0) p.disparity_px.at<float>(y, x) = static_cast<float>(fB / z);  // d = f·B / z
    }
  return p;
}

std::optional<std::string> SideCameraOptions::validate() const {
  if (auto e = camera.validate()) return "camera: " + *e;
  if (!(distance_m > 0)) return "distance_m must be positive";
  if (!(backdrop_behind_m > 0)) return "backdrop_behind_m must be positive";
  if (!(backdrop_size_m > 0)) return "backdrop_size_m must be positive";
  if (color_noise_sigma < 0) return "color_noise_sigma must be non-negative";
  return std::nullopt;
}

Eigen::Isometry3d side_camera_pose(const Eigen::Vector3d& target_world, double distance_m, double azimuth_rad) {
  const Eigen::Vector3d dir(std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0);
  return look_at(target_world - distance_m * dir, target_world, Eigen::Vector3d::UnitZ());
}

SideView capture_side_view(const Renderer& renderer, const RenderScene& scene, const Eigen::Vector3d& target_world,
                           double azimuth_rad, const SideCameraOptions& o, core::Rng& rng) {
  if (auto e = o.validate()) throw Error("SideCameraOptions", *e);
  SideView v;
  v.camera = o.camera;
  v.T_world_camera = side_camera_pose(target_world, o.distance_m, azimuth_rad);
  const Eigen::Vector3d dir(std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0);
  RenderScene s;
  s.light = scene.light;
  s.sky_color = o.backdrop_color;
  for (const RenderObject& obj : scene.objects)
    if (obj.kind != SurfaceKind::kTable) s.objects.push_back(obj);
  s.capsules = scene.capsules;
  RenderScene bg;
  bg.light = scene.light;
  bg.sky_color = o.backdrop_color;
  // The plain backdrop faces the camera; lit head-on so it keeps its colour.
  RenderObject backdrop = make_backdrop(target_world + o.backdrop_behind_m * dir, -dir, o.backdrop_size_m, o.backdrop_color);
  s.objects.push_back(backdrop);
  bg.objects.push_back(backdrop);
  const RenderOutput out = renderer.render(s, o.camera, v.T_world_camera);
  const RenderOutput back = renderer.render(bg, o.camera, v.T_world_camera);
  v.color = out.color.clone();
  v.background = back.color.clone();
  if (o.noise) {
    add_color_noise(v.color, o.color_noise_sigma, rng);
    add_color_noise(v.background, o.color_noise_sigma, rng);
  }
  v.mask = out.mask.clone();
  v.depth_m = out.depth_m.clone();
  v.silhouette = cv::Mat(v.mask.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < v.mask.rows; ++y)
    for (int x = 0; x < v.mask.cols; ++x) {
      const std::uint8_t id = v.mask.at<std::uint8_t>(y, x);
      if (id >= kMaskFirstGarment && id <= kMaskLastGarment) v.silhouette.at<std::uint8_t>(y, x) = 255;
    }
  return v;
}

}  // namespace clothsense::simulation
