// Sensor models on top of the ray-cast renderer (see sensor_models.hpp).

#include "clothsense/simulation/sensor_models.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "clothsense/core/error.hpp"
#include "image_pool.hpp"
#include "simd_paths.hpp"

namespace clothsense::simulation {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Per-channel image noise: out = saturate(v + σ·z), z ~ N(0, 1), rounded to 8 bits. As v is an integer,
// round(v + σz) = v + round(σz) (ties have probability zero), so the noise is the discrete "rounded Gaussian"
//   P(k) = Φ((k + ½) / σ) − Φ((k − ½) / σ),
// sampled exactly (probabilities to 2⁻³²) by inverting its cumulative distribution: a 32-bit uniform u gives
// k_j for the first j with u < C_j, C_j = round(2³² · Σ_{i ≤ j} P(k_i)). Its support is cut at ±K, K ≤ 256, with
// the tail mass P(|k| ≥ K) put on ±K: for K = 256 that is exact after saturation (v ± 256 leaves [0, 255] for
// every v), below it the cut tail is < 1e-15. A table over u's top 12 bits answers at once in every cell that no
// C_j falls into (all but at most 2K of the 4096: ~1 % of draws for σ = 3); a cell with a step takes u's other
// 20 bits from a further draw and finds k among the steps inside the cell.
class RoundedGaussian {
 public:
  explicit RoundedGaussian(double sigma) {
    const int K = std::min(256, static_cast<int>(std::ceil(8.0 * sigma)) + 1);
    offset_ = -K;
    auto Phi = [sigma](double k) { return 0.5 * std::erfc(-k / (sigma * std::sqrt(2.0))); };
    const double scale = 4294967296.0;  // 2³²
    for (int k = -K; k < K; ++k)  // C_j for j < 2K; the last value takes everything above
      cdf_.push_back(static_cast<std::uint64_t>(std::min(scale, std::max(0.0, std::round(Phi(k + 0.5) * scale)))));
    cdf_.push_back(std::uint64_t{1} << 32);
    cell_.resize(kCells);
    first_.resize(kCells);
    for (int c = 0; c < kCells; ++c) {
      const std::uint64_t lo = std::uint64_t(c) << kRestBits, hi = lo + (std::uint64_t{1} << kRestBits) - 1;
      first_[c] = static_cast<std::int16_t>(index_of(lo));
      cell_[c] = index_of(hi) == first_[c] ? static_cast<std::int16_t>(first_[c] + offset_) : kStep;
    }
  }

  static constexpr int kCellBits = 12, kCells = 1 << kCellBits, kRestBits = 32 - kCellBits;
  static constexpr std::int16_t kStep = std::numeric_limits<std::int16_t>::min();  ///< a cell with a step of C

  /// The table as plain pointers, to be held in registers by a sampling loop (its byte stores could otherwise
  /// alias the vectors' members, so that every sample would read them again).
  struct View {
    const std::int16_t* cell;
    const std::int16_t* first;
    const std::uint64_t* cdf;
    int offset;
    /// round(σ·z) from a 12-bit cell; `rest` gives the other 20 bits of u where the cell holds a step of C.
    template <class Rest>
    int sample(std::uint32_t c, const Rest& rest) const {
      const int k = cell[c];
      if (k != kStep) return k;
      const std::uint64_t u = (std::uint64_t{c} << kRestBits) | rest();
      int j = first[c];
      while (u >= cdf[j]) ++j;
      return offset + j;
    }
  };
  View view() const { return {cell_.data(), first_.data(), cdf_.data(), offset_}; }

 private:
  int index_of(std::uint64_t u) const {
    int j = 0;
    while (u >= cdf_[j]) ++j;
    return j;
  }
  int offset_ = 0;
  std::vector<std::uint64_t> cdf_;
  std::vector<std::int16_t> cell_, first_;
};

/// out[i] = saturate(in[i] + k[i]) to [0, 255], |k| ≤ 256: eight values at a time in 16 bits (SSE2), where packing
/// to unsigned bytes saturates exactly as cv::saturate_cast does.
void add_saturated(const std::uint8_t* in, const std::int16_t* k, int n, std::uint8_t* out) {
  const __m128i zero = _mm_setzero_si128();
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m128i v = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(in + i)), zero);
    const __m128i sum = _mm_add_epi16(v, _mm_loadu_si128(reinterpret_cast<const __m128i*>(k + i)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(sum, sum));
  }
  for (; i < n; ++i) out[i] = cv::saturate_cast<std::uint8_t>(in[i] + k[i]);
}

// Noise streams: one draw from the caller's Rng seeds a frame; row y of the frame has its own
// generator NoiseRng(derive_seed(frame_seed, y)), so the noise of a row does not depend on the
// order in which rows are processed. One 64-bit draw gives five 12-bit cells.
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
  constexpr int kPerDraw = 64 / RoundedGaussian::kCellBits;
  constexpr std::uint32_t kCellMask = RoundedGaussian::kCells - 1;
  const int n = src.cols * src.channels();
  std::vector<std::int16_t> k(n);  // a row's noise, drawn first, then added eight channels at a time
  for (int y = 0; y < src.rows; ++y) {
    core::NoiseRng row_rng(core::derive_seed(frame_seed, static_cast<std::uint64_t>(y)));
    auto rest = [&row_rng] { return row_rng.next_u64() >> (64 - RoundedGaussian::kRestBits); };
    std::int16_t* kr = k.data();  // a local: the stores below could alias the vector's pointer
    int i0 = 0;
    // A draw's five cells looked up at once; only a draw with a step among them takes them one by one (the same
    // cells, the same further draws in the same order).
    static_assert(kPerDraw == 5, "five 12-bit cells to a 64-bit draw");
    for (; i0 + kPerDraw <= n; i0 += kPerDraw) {
      const std::uint64_t r = row_rng.next_u64();
      const std::int16_t c0 = noise.cell[r & kCellMask], c1 = noise.cell[(r >> 12) & kCellMask],
                         c2 = noise.cell[(r >> 24) & kCellMask], c3 = noise.cell[(r >> 36) & kCellMask],
                         c4 = noise.cell[(r >> 48) & kCellMask];
      constexpr std::int16_t step = RoundedGaussian::kStep;
      if ((c0 == step) | (c1 == step) | (c2 == step) | (c3 == step) | (c4 == step)) {
        std::uint64_t rr = r;
        for (int i = i0; i < i0 + kPerDraw; ++i, rr >>= RoundedGaussian::kCellBits)
          kr[i] = static_cast<std::int16_t>(noise.sample(static_cast<std::uint32_t>(rr) & kCellMask, rest));
        continue;
      }
      kr[i0] = c0, kr[i0 + 1] = c1, kr[i0 + 2] = c2, kr[i0 + 3] = c3, kr[i0 + 4] = c4;
    }
    if (i0 < n) {
      std::uint64_t r = row_rng.next_u64();
      for (int i = i0; i < n; ++i, r >>= RoundedGaussian::kCellBits)
        kr[i] = static_cast<std::int16_t>(noise.sample(static_cast<std::uint32_t>(r) & kCellMask, rest));
    }
    add_saturated(src.ptr<std::uint8_t>(y), k.data(), n, dst.ptr<std::uint8_t>(y));
  }
}

void add_color_noise(cv::Mat& bgr, double sigma, core::Rng& rng) { add_color_noise(bgr, bgr, sigma, rng); }

/// std::round (halves away from zero) without the library call for the usual non-negative argument.
inline double round_half_away(double v) {
  return v >= 0 && v < 9e15 ? static_cast<double>(static_cast<std::int64_t>(v + 0.5)) : std::round(v);
}

void check_truth_camera(const RenderOutput& truth, const core::Camera& camera, const std::string& where) {
  if (truth.depth_m.empty()) throw Error(where, "the render is empty");
  if (truth.view_cos.empty()) throw Error(where, "the render has no view_cos image (render with kRenderSensor)");
  if (truth.depth_m.cols != camera.width || truth.depth_m.rows != camera.height)
    throw Error(where, "render " + std::to_string(truth.depth_m.cols) + "x" + std::to_string(truth.depth_m.rows) +
                           " does not match the sensor camera " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height));
}

/// readable[x] = 1 where the true depth of pixel x of a row gives a reading, 0 where it is a hole: nothing hit,
/// out of range, a depth discontinuity (the projector's pattern is lost on edges: a 4-neighbour that hit nothing
/// or whose depth differs by more than edge_jump_fraction · z) or a grazing angle (cos θ = |n · r| / |r| below
/// cos θ_max, r the viewing ray: the render's view_cos). `up`, `down`: the neighbouring rows, or the row itself at
/// the image border (a pixel is no edge to itself). Without branches, so that the compiler can vectorise it.
inline __attribute__((always_inline)) void readable_pixels(const float* row, const float* up, const float* down,
                                                          const float* view_cos, int W, const KinectOptions& o,
                                                          std::uint8_t* readable) {
  const double jump = o.edge_jump_fraction, lo = o.min_depth_m, hi = o.max_depth_m;
  const float cos_grazing = static_cast<float>(std::cos(o.grazing_max_deg * kPi / 180.0));
  auto check = [&](int x, double left, double right) {
    const double zt = row[x];
    auto is_edge = [&](double zn) { return (zn <= 0) | (std::abs(zn - zt) > jump * zt); };
    const bool hole = (zt <= 0) | (zt < lo) | (zt > hi) | is_edge(left) | is_edge(right) | is_edge(up[x]) |
                      is_edge(down[x]) | (view_cos[x] < cos_grazing);
    readable[x] = !hole;
  };
  if (W == 1) return check(0, row[0], row[0]);
  check(0, row[0], row[1]);
  for (int x = 1; x + 1 < W; ++x) check(x, row[x - 1], row[x + 1]);
  check(W - 1, row[W - 2], row[W - 1]);
}

/// The reading of one pixel (scalar): z_m = z_t + σ(z_t)·n, rounded to the quantisation step, 0 outside
/// [min_depth_m, max_depth_m] or where the pixel is not readable.
float depth_reading(double zt, bool readable, double n, const KinectOptions& o, double per_step) {
  if (!readable) return 0.0f;
  double zm = zt;
  if (o.noise) zm += kinect_axial_sigma_m(o, zt) * n;  // σ(z) = σ_1m · z²
  if (o.quantisation_m > 0) zm = round_half_away(zm * per_step) * o.quantisation_m;
  if (zm < o.min_depth_m || zm > o.max_depth_m) return 0.0f;
  return static_cast<float>(zm);
}

/// One row of depth_reading, two pixels at a time (SSE2) with its double operations in its order. `noise[x]`: the
/// normal draw of pixel x (the row's draws spread over its readable pixels). Where a step count z_m / q lies outside
/// [0, 2³¹ − 2) the pair takes the scalar path (round_half_away, as round(·) in 32 bits cannot hold it).
void depth_reading_row(const float* zr, const std::uint8_t* readable, const double* noise, int W, const KinectOptions& o,
                       double per_step, float* out) {
  const __m128d sigma = _mm_set1_pd(o.axial_sigma_1m_m), steps = _mm_set1_pd(per_step),
                q = _mm_set1_pd(o.quantisation_m), half = _mm_set1_pd(0.5), zero = _mm_setzero_pd(),
                lo = _mm_set1_pd(o.min_depth_m), hi = _mm_set1_pd(o.max_depth_m), fits = _mm_set1_pd(2147483646.0);
  const bool quantise = o.quantisation_m > 0;
  int x = 0;
  for (; x + 2 <= W; x += 2) {
    const __m128d zt = _mm_setr_pd(zr[x], zr[x + 1]);
    __m128d zm = zt;
    if (o.noise) zm = _mm_add_pd(zt, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(sigma, zt), zt), _mm_loadu_pd(noise + x)));
    if (quantise) {
      const __m128d v = _mm_mul_pd(zm, steps);
      if (_mm_movemask_pd(_mm_and_pd(_mm_cmpge_pd(v, zero), _mm_cmplt_pd(v, fits))) != 3) {
        out[x] = depth_reading(zr[x], readable[x], noise[x], o, per_step);
        out[x + 1] = depth_reading(zr[x + 1], readable[x + 1], noise[x + 1], o, per_step);
        continue;
      }
      zm = _mm_mul_pd(_mm_cvtepi32_pd(_mm_cvttpd_epi32(_mm_add_pd(v, half))), q);  // (v + ½) truncated: v ≥ 0
    }
    const __m128d read = _mm_castsi128_pd(_mm_set_epi64x(-std::int64_t{readable[x + 1]}, -std::int64_t{readable[x]}));
    const __m128d keep = _mm_and_pd(read, _mm_and_pd(_mm_cmpnlt_pd(zm, lo), _mm_cmpngt_pd(zm, hi)));
    _mm_storel_pi(reinterpret_cast<__m64*>(out + x), _mm_cvtpd_ps(_mm_and_pd(keep, zm)));
  }
  for (; x < W; ++x) out[x] = depth_reading(zr[x], readable[x], noise[x], o, per_step);
}


/// depth_reading_row four pixels at a time in AVX doubles, for CPUs with AVX2 (compiled without FMA): per pixel the
/// same double operations in the same order, so the same bits; the last W mod 4 pixels by depth_reading_row.
__attribute__((target("avx2"))) void depth_reading_row_avx2(const float* zr, const std::uint8_t* readable,
                                                            const double* noise, int W, const KinectOptions& o,
                                                            double per_step, float* out) {
  const __m256d sigma = _mm256_set1_pd(o.axial_sigma_1m_m), steps = _mm256_set1_pd(per_step),
                q = _mm256_set1_pd(o.quantisation_m), half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd(),
                lo = _mm256_set1_pd(o.min_depth_m), hi = _mm256_set1_pd(o.max_depth_m),
                fits = _mm256_set1_pd(2147483646.0);
  const bool quantise = o.quantisation_m > 0;
  int x = 0;
  for (; x + 4 <= W; x += 4) {
    const __m256d zt = _mm256_cvtps_pd(_mm_loadu_ps(zr + x));
    __m256d zm = zt;
    if (o.noise) zm = _mm256_add_pd(zt, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(sigma, zt), zt), _mm256_loadu_pd(noise + x)));
    if (quantise) {
      const __m256d v = _mm256_mul_pd(zm, steps);
      if (_mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(v, zero, _CMP_GE_OQ), _mm256_cmp_pd(v, fits, _CMP_LT_OQ))) != 15) {
        for (int k = 0; k < 4; ++k) out[x + k] = depth_reading(zr[x + k], readable[x + k], noise[x + k], o, per_step);
        continue;
      }
      zm = _mm256_mul_pd(_mm256_cvtepi32_pd(_mm256_cvttpd_epi32(_mm256_add_pd(v, half))), q);  // v ≥ 0
    }
    std::int32_t r4;
    std::memcpy(&r4, readable + x, 4);
    const __m256d read = _mm256_castsi256_pd(
        _mm256_cmpgt_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(r4)), _mm256_setzero_si256()));
    const __m256d keep =
        _mm256_and_pd(read, _mm256_and_pd(_mm256_cmp_pd(zm, lo, _CMP_NLT_UQ), _mm256_cmp_pd(zm, hi, _CMP_NGT_UQ)));
    _mm_storeu_ps(out + x, _mm256_cvtpd_ps(_mm256_and_pd(keep, zm)));
  }
  if (x < W) depth_reading_row(zr + x, readable + x, noise + x, W - x, o, per_step, out + x);
}

/// readable_pixels compiled for AVX2 (its loop vectorised eight floats wide; compares only, so the same bytes).
__attribute__((target("avx2"))) void readable_pixels_avx2(const float* row, const float* up, const float* down,
                                                          const float* view_cos, int W, const KinectOptions& o,
                                                          std::uint8_t* readable) {
  readable_pixels(row, up, down, view_cos, W, o, readable);
}
void readable_pixels_sse2(const float* row, const float* up, const float* down, const float* view_cos, int W,
                          const KinectOptions& o, std::uint8_t* readable) {
  readable_pixels(row, up, down, view_cos, W, o, readable);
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
  const double per_step = o.quantisation_m > 0 ? 1.0 / o.quantisation_m : 0.0;  // steps per metre
  // The frame's images from the pool of released ones (every pixel is written), sparing a fresh 2 MB a frame.
  static detail::ImagePool pool(8);  // the frames of a few captures in flight
  core::RgbdFrame frame;
  frame.camera = cam;
  frame.depth_m = pool.take(H, W, CV_32F);
  if (o.noise && o.color_noise_sigma > 0 && !truth.color.empty()) frame.color = pool.take(truth.color.rows, truth.color.cols, CV_8UC3);
  const cv::Mat& z = truth.depth_m;
  const std::uint64_t depth_seed = o.noise ? rng.next_u64() : 0;
  std::vector<std::uint8_t> readable(W);
  std::vector<double> normals(W + 1, 0.0), noise(W, 0.0);  // a row's draws, then spread over its readable pixels
  const bool avx2 = detail::use_avx2();
  for (int y = 0; y < H; ++y) {
    const float* zr = z.ptr<float>(y);
    (avx2 ? readable_pixels_avx2 : readable_pixels_sse2)(zr, y > 0 ? z.ptr<float>(y - 1) : zr, y + 1 < H ? z.ptr<float>(y + 1) : zr,
                    truth.view_cos.ptr<float>(y), W, o, readable.data());
    if (o.noise) {
      core::NoiseRng row_rng(core::derive_seed(depth_seed, static_cast<std::uint64_t>(y)));
      row_rng.normals(normals.data(), static_cast<std::size_t>(std::count(readable.begin(), readable.end(), 1)));
      for (int x = 0, k = 0; x < W; k += readable[x], ++x) noise[x] = normals[k];  // readable pixel j: draw j
    }
    (avx2 ? depth_reading_row_avx2 : depth_reading_row)(zr, readable.data(), noise.data(), W, o, per_step,
                                                        frame.depth_m.ptr<float>(y));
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
