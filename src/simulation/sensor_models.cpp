// Sensor models on top of the ray-cast renderer (see sensor_models.hpp).

#include "clothsense/simulation/sensor_models.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Per-channel image noise: out = saturate(v + σ·z), z ~ N(0, 1), rounded to 8 bits. As v is an integer,
// round(v + σz) = v + round(σz) (ties have probability zero), so the noise is the discrete "rounded Gaussian"
//   P(k) = Φ((k + ½) / σ) − Φ((k − ½) / σ),
// which Walker's alias method [Walker77] samples exactly (probabilities to 2⁻³²) from 32 random bits.
// Its support is cut at ±K, K ≤ 256, with the tail mass P(|k| ≥ K) put on ±K: for K = 256 that is
// exact after saturation (v ± 256 leaves [0, 255] for every v), below it the cut tail is < 1e-15.
class RoundedGaussian {
 public:
  explicit RoundedGaussian(double sigma) {
    const int K = std::min(256, static_cast<int>(std::ceil(8.0 * sigma)) + 1);
    offset_ = -K;
    const int support = 2 * K + 1;
    bits_ = 0;
    while ((1 << bits_) < support) ++bits_;
    const int n = 1 << bits_;  // power-of-two bin count: the bin is exact in bits_ bits
    auto Phi = [sigma](double k) { return 0.5 * std::erfc(-k / (sigma * std::sqrt(2.0))); };
    std::vector<double> p(n, 0.0);
    for (int k = -K; k <= K; ++k) {
      const double lo = k == -K ? 0.0 : Phi(k - 0.5), hi = k == K ? 1.0 : Phi(k + 0.5);
      p[k + K] = std::max(0.0, hi - lo);
    }
    // Vose's construction of the alias table: bin i keeps value i with probability q_i, else alias_i.
    std::vector<double> q(n);
    std::vector<int> small, large;
    for (int i = 0; i < n; ++i) {
      q[i] = p[i] * n;
      (q[i] < 1.0 ? small : large).push_back(i);
    }
    keep_.assign(n, 0);
    alias_.assign(n, 0);
    while (!small.empty() && !large.empty()) {
      const int s = small.back(), l = large.back();
      small.pop_back();
      keep_[s] = threshold(q[s]);
      alias_[s] = static_cast<std::int16_t>(l);
      q[l] -= 1.0 - q[s];
      if (q[l] < 1.0) {
        large.pop_back();
        small.push_back(l);
      }
    }
    for (int i : large) keep_[i] = threshold(1.0), alias_[i] = static_cast<std::int16_t>(i);
    for (int i : small) keep_[i] = threshold(1.0), alias_[i] = static_cast<std::int16_t>(i);  // rounding leftovers
  }

  /// The table as plain values and pointers, to be held in registers by a sampling loop (its byte stores could
  /// otherwise alias the vectors' members, so that every sample would read them again).
  struct View {
    const std::uint32_t* keep;
    const std::int16_t* alias;
    int shift, offset;
    std::uint32_t rest_mask;
    /// round(σ·z) from 32 uniform bits: the top bits pick the bin, the others decide keep or alias.
    int sample(std::uint32_t r) const {
      const std::uint32_t bin = r >> shift;
      return offset + ((r & rest_mask) < keep[bin] ? static_cast<int>(bin) : alias[bin]);
    }
  };
  View view() const {
    return {keep_.data(), alias_.data(), 32 - bits_, offset_, (std::uint32_t{1} << (32 - bits_)) - 1};
  }

 private:
  std::uint32_t threshold(double q) const {
    const double scale = static_cast<double>(std::uint64_t{1} << (32 - bits_));
    return static_cast<std::uint32_t>(std::min(scale, std::max(0.0, std::round(q * scale))));
  }
  int bits_ = 0, offset_ = 0;
  std::vector<std::uint32_t> keep_;
  std::vector<std::int16_t> alias_;
};

// Noise streams: one draw from the caller's Rng seeds a frame; row y of the frame has its own
// generator NoiseRng(derive_seed(frame_seed, y)), so the noise of a row does not depend on the
// order in which rows are processed.
/// dst = src + per-channel noise of σ levels (saturated); dst may be src.
void add_color_noise(const cv::Mat& src, cv::Mat& dst, double sigma, core::Rng& rng) {
  if (sigma <= 0) {
    if (dst.data != src.data) src.copyTo(dst);
    return;
  }
  dst.create(src.size(), src.type());
  const std::uint64_t frame_seed = rng.next_u64();
  const RoundedGaussian table(sigma);
  const RoundedGaussian::View noise = table.view();
  const int n = src.cols * src.channels();
  for (int y = 0; y < src.rows; ++y) {
    core::NoiseRng row_rng(core::derive_seed(frame_seed, static_cast<std::uint64_t>(y)));
    const std::uint8_t* in = src.ptr<std::uint8_t>(y);
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    int i = 0;
    for (; i + 1 < n; i += 2) {
      const std::uint64_t r = row_rng.next_u64();
      out[i] = cv::saturate_cast<std::uint8_t>(in[i] + noise.sample(static_cast<std::uint32_t>(r >> 32)));
      out[i + 1] = cv::saturate_cast<std::uint8_t>(in[i + 1] + noise.sample(static_cast<std::uint32_t>(r)));
    }
    if (i < n)
      out[i] = cv::saturate_cast<std::uint8_t>(in[i] + noise.sample(static_cast<std::uint32_t>(row_rng.next_u64() >> 32)));
  }
}

void add_color_noise(cv::Mat& bgr, double sigma, core::Rng& rng) { add_color_noise(bgr, bgr, sigma, rng); }

/// std::round (halves away from zero) without the library call for the usual non-negative argument.
inline double round_half_away(double v) {
  return v >= 0 && v < 9e15 ? static_cast<double>(static_cast<std::int64_t>(v + 0.5)) : std::round(v);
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
  const double cos2_grazing = cos_grazing * cos_grazing;
  core::RgbdFrame frame;
  frame.camera = cam;
  frame.depth_m = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  const cv::Mat& z = truth.depth_m;
  const std::uint64_t depth_seed = o.noise ? rng.next_u64() : 0;
  const double jump = o.edge_jump_fraction;
  std::vector<double> ray_x(W);  // (x − cx) / fx of every column, divided once per frame
  for (int x = 0; x < W; ++x) ray_x[x] = (x - cam.cx) / cam.fx;
  for (int y = 0; y < H; ++y) {
    const float* zr = z.ptr<float>(y);
    const float* zu = y > 0 ? z.ptr<float>(y - 1) : nullptr;
    const float* zd = y + 1 < H ? z.ptr<float>(y + 1) : nullptr;
    const cv::Vec3f* nr = truth.normal_camera.ptr<cv::Vec3f>(y);
    float* out = frame.depth_m.ptr<float>(y);
    core::NoiseRng row_rng(core::derive_seed(depth_seed, static_cast<std::uint64_t>(y)));
    const double ry = (y - cam.cy) / cam.fy;
    for (int x = 0; x < W; ++x) {
      const double zt = zr[x];
      if (zt <= 0 || zt < o.min_depth_m || zt > o.max_depth_m) continue;
      // Holes at depth discontinuities: the projector's pattern is lost on edges (a 4-neighbour
      // that hit nothing or whose depth differs by more than edge_jump_fraction · z).
      auto is_edge = [&](double zn) { return zn <= 0 || std::abs(zn - zt) > jump * zt; };
      if ((x + 1 < W && is_edge(zr[x + 1])) || (x > 0 && is_edge(zr[x - 1])) || (zd && is_edge(zd[x])) ||
          (zu && is_edge(zu[x])))
        continue;
      // Holes at grazing angles: cos θ = |n · r| / |r| < cos θ_max, r the viewing ray, compared squared.
      const double rx = ray_x[x];
      const cv::Vec3f& n = nr[x];
      const double n_dot_r = n[0] * rx + n[1] * ry + n[2];
      if (n_dot_r * n_dot_r < cos2_grazing * (rx * rx + ry * ry + 1.0)) continue;
      double zm = zt;
      if (o.noise) zm += kinect_axial_sigma_m(o, zt) * row_rng.normal();  // σ(z) = σ_1m · z²
      if (o.quantisation_m > 0) zm = round_half_away(zm / o.quantisation_m) * o.quantisation_m;
      if (zm < o.min_depth_m || zm > o.max_depth_m) continue;
      out[x] = static_cast<float>(zm);
    }
  }
  if (o.noise) {
    add_color_noise(truth.color, frame.color, o.color_noise_sigma, rng);
  } else {
    frame.color = truth.color.clone();
  }
  return frame;
}

RgbdCapture capture_rgbd(const Renderer& renderer, const RenderScene& scene, const Eigen::Isometry3d& T_world_camera,
                         const KinectOptions& options, core::Rng& rng, RenderOutputSet truth_outputs) {
  if (auto e = options.validate()) throw Error("KinectOptions", *e);
  RgbdCapture c;
  c.truth = renderer.render(scene, options.camera, T_world_camera, (truth_outputs & kRenderAll) | kRenderSensor);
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
                          const StereoOptions& o, core::Rng& rng, RenderOutputSet truth_outputs) {
  if (auto e = o.validate()) throw Error("StereoOptions", *e);
  StereoPair p;
  p.camera = o.camera;
  p.baseline_m = o.baseline_m;
  p.T_world_left = T_world_left;
  // Rectified rig: the right camera has the left's orientation, shifted by B along the left's x.
  const Eigen::Isometry3d T_world_right = T_world_left * Eigen::Translation3d(o.baseline_m, 0.0, 0.0);
  p.truth_left = renderer.render(scene, o.camera, T_world_left,
                                 (truth_outputs & kRenderAll) | kRenderColor | kRenderDepth | kRenderMask);
  const RenderOutput right = renderer.render(scene, o.camera, T_world_right, kRenderColor);
  // The right camera's photometric response differs: I_r' = gain · I_r + offset [Diss §3.2.2].
  right.color.convertTo(p.right, CV_8UC3, o.right_gain, o.right_offset);
  if (o.noise) {
    add_color_noise(p.truth_left.color, p.left, o.image_noise_sigma, rng);
    add_color_noise(p.right, o.image_noise_sigma, rng);
  } else {
    p.left = p.truth_left.color.clone();
  }
  // Depth and mask share the truth's images (as RgbdCapture::mask does): no copy of 1.5 MB per capture.
  p.depth_m = p.truth_left.depth_m;
  p.mask = p.truth_left.mask;
  p.disparity_px.create(p.depth_m.size(), CV_32F);
  const double fB = o.camera.fx * o.baseline_m;
  for (int y = 0; y < p.depth_m.rows; ++y) {
    const float* zr = p.depth_m.ptr<float>(y);
    float* dr = p.disparity_px.ptr<float>(y);
    for (int x = 0; x < p.depth_m.cols; ++x) {
      const float z = zr[x];
      dr[x] = z > 0 ? static_cast<float>(fB / z) : 0.0f;  // d = f·B / z
    }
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
  const RenderOutput out = renderer.render(s, o.camera, v.T_world_camera, kRenderColor | kRenderDepth | kRenderMask);
  const RenderOutput back = renderer.render(bg, o.camera, v.T_world_camera, kRenderColor);
  if (o.noise) {
    add_color_noise(out.color, v.color, o.color_noise_sigma, rng);
    add_color_noise(back.color, v.background, o.color_noise_sigma, rng);
  } else {
    v.color = out.color;
    v.background = back.color;
  }
  v.mask = out.mask;  // the render is this function's own: its images are handed over, not copied
  v.depth_m = out.depth_m;
  v.silhouette.create(v.mask.size(), CV_8U);
  for (int y = 0; y < v.mask.rows; ++y) {
    const std::uint8_t* mr = v.mask.ptr<std::uint8_t>(y);
    std::uint8_t* sr = v.silhouette.ptr<std::uint8_t>(y);
    for (int x = 0; x < v.mask.cols; ++x)
      sr[x] = mr[x] >= kMaskFirstGarment && mr[x] <= kMaskLastGarment ? 255 : 0;
  }
  return v;
}

}  // namespace clothsense::simulation
