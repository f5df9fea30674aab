#include "clothsense/stereo/block_matching.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::stereo {

const char* engine_name(StereoEngine engine) {
  switch (engine) {
    case StereoEngine::sad: return "sad";
    case StereoEngine::bm: return "bm";
    case StereoEngine::sgbm: return "sgbm";
  }
  return "?";
}

std::optional<StereoEngine> parse_engine(const std::string& name) {
  for (StereoEngine e : {StereoEngine::sad, StereoEngine::bm, StereoEngine::sgbm})
    if (name == engine_name(e)) return e;
  return std::nullopt;
}

namespace {
/// Why OpenCV's matchers cannot take the options (they need whole groups of 16 disparities, 16x disparities in 16
/// bits, and StereoBM a window of at least 5 px); empty when they can.
std::string opencv_limits(const BlockMatchingOptions& o) {
  std::ostringstream s;
  const char* e = engine_name(o.engine);
  if (o.num_disparities % 16 != 0)
    s << "num_disparities must be a multiple of 16 for the " << e << " engine (OpenCV), got " << o.num_disparities;
  else if (o.min_disparity + o.num_disparities > 2048)
    s << "min_disparity + num_disparities must be <= 2048 for the " << e << " engine (OpenCV), got "
      << o.min_disparity + o.num_disparities;
  else if (o.engine == StereoEngine::bm && o.block_size < 5)
    s << "block_size must be >= 5 for the bm engine (OpenCV StereoBM), got " << o.block_size;
  else if (o.engine == StereoEngine::bm && (o.prefilter_cap < 1 || o.prefilter_cap > 63))
    s << "prefilter_cap must be in [1, 63] for the bm engine (OpenCV StereoBM), got " << o.prefilter_cap;
  else if (o.engine == StereoEngine::bm && (o.prefilter_size < 5 || o.prefilter_size > 255 || o.prefilter_size % 2 == 0))
    s << "prefilter_size must be odd and in [5, 255] for the bm engine (OpenCV StereoBM), got " << o.prefilter_size;
  return s.str();
}
}  // namespace

std::optional<std::string> BlockMatchingOptions::validate() const {
  std::ostringstream s;
  if (block_size < 1 || block_size % 2 == 0) s << "block_size must be odd and positive, got " << block_size;
  else if (block_size > 255) s << "block_size must be <= 255 (16-bit costs), got " << block_size;
  else if (min_disparity < 0) s << "min_disparity must be >= 0, got " << min_disparity;
  else if (num_disparities < 1) s << "num_disparities must be >= 1, got " << num_disparities;
  else if (static_cast<long long>(min_disparity) + num_disparities > kMaxDisparityPx)
    s << "min_disparity + num_disparities must be <= " << kMaxDisparityPx << ", got " << min_disparity << " + "
      << num_disparities;
  else if (left_right_max_diff < 0) s << "left_right_max_diff must be >= 0, got " << left_right_max_diff;
  else if (!(min_texture >= 0)) s << "min_texture must be >= 0, got " << min_texture;
  else if (uniqueness_ratio < 0 || uniqueness_ratio > 100)
    s << "uniqueness_ratio must be in [0, 100] %, got " << uniqueness_ratio;
  else if (speckle_window_px < 0 || speckle_window_px > 1000000)
    s << "speckle_window_px must be in [0, 1000000], got " << speckle_window_px;
  else if (speckle_range_px < 0 || speckle_range_px > 1000)
    s << "speckle_range_px must be in [0, 1000], got " << speckle_range_px;
  else if (bm_texture_threshold < 0) s << "bm_texture_threshold must be >= 0, got " << bm_texture_threshold;
  else if (engine != StereoEngine::sad) s << opencv_limits(*this);
  if (s.tellp() == 0) return std::nullopt;
  return s.str();
}

cv::Mat to_gray(const cv::Mat& image) {
  if (image.type() == CV_8UC1) return image;
  if (image.type() != CV_8UC3) throw Error("stereo", "image must be 8-bit BGR or grey, got type " + std::to_string(image.type()));
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);  // [Diss §3.2.2]: "converting to grayscale"
  return g;
}

double estimate_gain(const cv::Mat& left_gray, const cv::Mat& right_gray) {
  const double ml = cv::mean(left_gray)[0], mr = cv::mean(right_gray)[0];
  // [Diss §3.2.2]: the gain of one image is adjusted to match the other: g = mean(I_L) / mean(I_R).
  return mr > 0 ? ml / mr : 1.0;
}

namespace {

/// The searched area: left pixels whose window and whole disparity range fit in both images,
/// x - dmax - half >= 0 and x + half < W.
struct SearchArea {
  int x_begin, x_end, y_begin, y_end;
  bool empty() const { return x_begin >= x_end || y_begin >= y_end; }
  int pixels() const { return (x_end - x_begin) * (y_end - y_begin); }
};

/// Mean |I_L(x+1) - I_L(x)| over the window (beyond [Diss]; only with min_texture > 0, else empty).
cv::Mat window_texture(const cv::Mat& L, const BlockMatchingOptions& o) {
  cv::Mat texture;
  if (o.min_texture <= 0) return texture;
  cv::Mat dx(L.rows, L.cols, CV_8U, cv::Scalar(0));
  cv::absdiff(L.colRange(1, L.cols), L.colRange(0, L.cols - 1), dx.colRange(0, L.cols - 1));
  cv::boxFilter(dx, texture, CV_32F, cv::Size(o.block_size, o.block_size), cv::Point(-1, -1), true,
                cv::BORDER_REPLICATE);
  return texture;
}

/// [Diss §3.2.2]'s SAD: the best left disparities d_L and, for the check, the right image's own best d_R, from one
/// cost volume (CV_16S each, -1 where none).
void sad_disparities(const cv::Mat& L, const cv::Mat& R, const BlockMatchingOptions& o, const SearchArea& a,
                     cv::Mat& disp_l, cv::Mat& disp_r) {
  const int W = L.cols, H = L.rows, half = o.block_size / 2;
  const int dmin = o.min_disparity, dmax = o.min_disparity + o.num_disparities - 1;
  constexpr std::uint16_t kNone = std::numeric_limits<std::uint16_t>::max();
  cv::Mat best_l(H, W, CV_16U, cv::Scalar(kNone)), best_r(H, W, CV_16U, cv::Scalar(kNone));
  disp_l = cv::Mat(H, W, CV_16S, cv::Scalar(-1));
  disp_r = cv::Mat(H, W, CV_16S, cv::Scalar(-1));
  cv::Mat diff, cost;
  for (int d = dmin; d <= dmax && d < W; ++d) {
    const int n = W - d;  // overlap: left columns d .. W-1 against right columns 0 .. W-d-1
    // |I_L(x, y) - g I_R(x - d, y)|, column j = x - d.
    cv::absdiff(L.colRange(d, W), R.colRange(0, n), diff);
    // C(x, d) = sum over the 11x11 window [Diss §3.2.2] (running-sum box filter); 121 * 255 fits 16 bits.
    cv::boxFilter(diff, cost, CV_16U, cv::Size(o.block_size, o.block_size), cv::Point(-1, -1), false,
                  cv::BORDER_REPLICATE);
    const int j_begin = half, j_end = n - half;  // windows that lie inside the overlap
    const auto dd = static_cast<std::int16_t>(d);
    for (int y = a.y_begin; y < a.y_end; ++y) {
      const std::uint16_t* c = cost.ptr<std::uint16_t>(y);
      std::uint16_t* bl = best_l.ptr<std::uint16_t>(y) + d;  // left pixel x = j + d
      std::int16_t* dl = disp_l.ptr<std::int16_t>(y) + d;
      std::uint16_t* br = best_r.ptr<std::uint16_t>(y);      // right pixel x_r = j
      std::int16_t* dr = disp_r.ptr<std::int16_t>(y);
      for (int j = j_begin; j < j_end; ++j) {
        const std::uint16_t cj = c[j];
        if (cj < bl[j]) {
          bl[j] = cj;
          dl[j] = dd;
        }
        if (cj < br[j]) {
          br[j] = cj;
          dr[j] = dd;
        }
      }
    }
  }
}

/// Writes the disparities of the searched area into `out`: candidate(x, y, d) gives pixel (x, y)'s disparity d and
/// returns false where the matcher has none; a candidate then passes the texture threshold (min_texture) and
/// check(x, y, d), whose rejections are counted.
template <class Candidate, class Check>
void keep_disparities(const BlockMatchingOptions& o, const SearchArea& a, const cv::Mat& texture,
                      const Candidate& candidate, const Check& check, DisparityMap& out) {
  for (int y = a.y_begin; y < a.y_end; ++y) {
    const float* tex = texture.empty() ? nullptr : texture.ptr<float>(y);
    float* od = out.disparity_px.ptr<float>(y);
    uchar* ov = out.valid.ptr<uchar>(y);
    for (int x = a.x_begin; x < a.x_end; ++x) {
      float d = 0.f;
      if (!candidate(x, y, d)) continue;
      if (tex && tex[x] < o.min_texture) {
        ++out.rejected_by_texture_px;
        continue;
      }
      if (!check(x, y, d)) {
        ++out.rejected_by_check_px;
        continue;
      }
      od[x] = d;
      ov[x] = 255;
    }
  }
}

/// Keeps [Diss §3.2.2]'s SAD disparities that pass the texture threshold and the left-right check.
void keep_sad(const cv::Mat& L, const cv::Mat& R, const BlockMatchingOptions& o, const SearchArea& a,
              const cv::Mat& texture, DisparityMap& out) {
  cv::Mat disp_l, disp_r;
  sad_disparities(L, R, o, a, disp_l, disp_r);
  const auto candidate = [&](int x, int y, float& d) {
    const int dl = disp_l.ptr<std::int16_t>(y)[x];
    d = static_cast<float>(dl);
    return dl >= 0;
  };
  const auto check = [&](int x, int y, float d) {
    if (!o.left_right_check) return true;
    // [Diss §3.2.2, left-right check]: keep d_L(x) only if |d_R(x - d_L(x)) - d_L(x)| <= max_diff.
    const int dl = static_cast<int>(d), d_back = disp_r.ptr<std::int16_t>(y)[x - dl];
    return d_back >= 0 && std::abs(d_back - dl) <= o.left_right_max_diff;
  };
  keep_disparities(o, a, texture, candidate, check, out);
}

/// OpenCV's StereoBM or StereoSGBM on the same grey pair: CV_16S, 16 x disparity, below 16 min_disparity where none.
/// StereoBM is [Diss §3.2.2]'s 11x11 SAD with running sums, C(x, d) = sum_W |P_L(u) - P_R(u - d)|, where
/// departing from [Diss] P = clip(Sobel_x * I, +-prefilter_cap) (or I minus its local mean), not the grey level I; its
/// left-right check (disp12MaxDiff) keeps d_L(x) unless another left pixel that lands on the same right pixel
/// x - d_L(x) has a lower cost and a disparity more than max_diff away (OpenCV's validateDisparity).
cv::Mat opencv_disparities_x16(const cv::Mat& L, const cv::Mat& R, const BlockMatchingOptions& o) {
  const int max_diff = o.left_right_check ? o.left_right_max_diff : -1;
  cv::Mat d16;
  if (o.engine == StereoEngine::bm) {
    const cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(o.num_disparities, o.block_size);
    bm->setMinDisparity(o.min_disparity);
    bm->setDisp12MaxDiff(max_diff);
    bm->setPreFilterType(o.prefilter == BmPrefilter::xsobel ? cv::StereoBM::PREFILTER_XSOBEL
                                                             : cv::StereoBM::PREFILTER_NORMALIZED_RESPONSE);
    bm->setPreFilterSize(o.prefilter_size);
    bm->setPreFilterCap(o.prefilter_cap);
    bm->setTextureThreshold(o.bm_texture_threshold);
    bm->setUniquenessRatio(o.uniqueness_ratio);
    bm->setSpeckleWindowSize(o.speckle_window_px);
    bm->setSpeckleRange(16 * o.speckle_range_px);  // StereoBM filters its 16x disparities with the range as given
    bm->compute(L, R, d16);
  } else {
    // P1 = 8 b^2, P2 = 32 b^2: OpenCV's documented choice for grey images (smoothness of 1 px and larger steps).
    const int b2 = o.block_size * o.block_size;
    const cv::Ptr<cv::StereoSGBM> sgbm =
        cv::StereoSGBM::create(o.min_disparity, o.num_disparities, o.block_size, 8 * b2, 32 * b2, max_diff, 0,
                               o.uniqueness_ratio, o.speckle_window_px, o.speckle_range_px, cv::StereoSGBM::MODE_SGBM);
    sgbm->compute(L, R, d16);
  }
  return d16;
}

/// Keeps OpenCV's disparities of the searched area that pass the texture threshold (its own check ran inside).
void keep_opencv(const cv::Mat& L, const cv::Mat& R, const BlockMatchingOptions& o, const SearchArea& a,
                 const cv::Mat& texture, DisparityMap& out) {
  const cv::Mat d16 = opencv_disparities_x16(L, R, o);
  const int none_below = 16 * o.min_disparity;
  const auto candidate = [&](int x, int y, float& d) {
    const int v = d16.ptr<std::int16_t>(y)[x];
    d = static_cast<float>(v) / 16.f;
    return v >= none_below;
  };
  keep_disparities(o, a, texture, candidate, [](int, int, float) { return true; }, out);
}

}  // namespace

DisparityMap match_blocks(const cv::Mat& left, const cv::Mat& right, const BlockMatchingOptions& o) {
  if (auto bad = o.validate()) throw Error("block matching options", *bad);
  if (left.empty() || right.empty()) throw Error("block matching", "empty image");
  if (left.size() != right.size() || left.type() != right.type()) {
    std::ostringstream s;
    s << "right image " << right.cols << "x" << right.rows << " (type " << right.type() << ") does not match left "
      << left.cols << "x" << left.rows << " (type " << left.type() << ")";
    throw Error("block matching", s.str());
  }
  const cv::Mat L = to_gray(left);
  cv::Mat R = to_gray(right);  // may share the caller's pixels: never written to
  DisparityMap out;
  if (o.match_gain) {
    out.gain = estimate_gain(L, R);
    if (out.gain != 1.0) {
      cv::Mat scaled;
      R.convertTo(scaled, CV_8U, out.gain);  // g * I_R, saturating
      R = scaled;
    }
  }
  const int W = L.cols, H = L.rows, half = o.block_size / 2;
  out.disparity_px = cv::Mat(H, W, CV_32F, cv::Scalar(kInvalidDisparity));
  out.valid = cv::Mat::zeros(H, W, CV_8U);
  const SearchArea area{o.min_disparity + o.num_disparities - 1 + half, W - half, half, H - half};
  if (area.empty()) return out;  // image too small for the range: nothing searched
  out.searched_px = area.pixels();
  const cv::Mat texture = window_texture(L, o);
  if (o.engine == StereoEngine::sad) keep_sad(L, R, o, area, texture, out);
  else keep_opencv(L, R, o, area, texture, out);
  return out;
}

}  // namespace clothsense::stereo
