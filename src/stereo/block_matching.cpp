#include "clothsense/stereo/block_matching.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::stereo {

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
  else return std::nullopt;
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
  const int dmin = o.min_disparity, dmax = o.min_disparity + o.num_disparities - 1;
  out.disparity_px = cv::Mat(H, W, CV_32F, cv::Scalar(kInvalidDisparity));
  out.valid = cv::Mat::zeros(H, W, CV_8U);
  // Left pixels whose window and whole disparity range fit: x - dmax - half >= 0, x + half < W.
  const int x_begin = dmax + half, x_end = W - half, y_begin = half, y_end = H - half;
  if (x_begin >= x_end || y_begin >= y_end) return out;  // image too small for the range: nothing searched
  out.searched_px = (x_end - x_begin) * (y_end - y_begin);

  constexpr std::uint16_t kNone = std::numeric_limits<std::uint16_t>::max();
  cv::Mat best_l(H, W, CV_16U, cv::Scalar(kNone)), best_r(H, W, CV_16U, cv::Scalar(kNone));
  cv::Mat disp_l(H, W, CV_16S, cv::Scalar(-1)), disp_r(H, W, CV_16S, cv::Scalar(-1));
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
    for (int y = y_begin; y < y_end; ++y) {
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

  cv::Mat texture;  // mean |I_L(x+1) - I_L(x)| over the window (beyond [Diss], only with min_texture > 0)
  if (o.min_texture > 0) {
    cv::Mat dx(H, W, CV_8U, cv::Scalar(0));
    cv::absdiff(L.colRange(1, W), L.colRange(0, W - 1), dx.colRange(0, W - 1));
    cv::boxFilter(dx, texture, CV_32F, cv::Size(o.block_size, o.block_size), cv::Point(-1, -1), true,
                  cv::BORDER_REPLICATE);
  }
  for (int y = y_begin; y < y_end; ++y) {
    const std::int16_t* dl = disp_l.ptr<std::int16_t>(y);
    const float* tex = texture.empty() ? nullptr : texture.ptr<float>(y);
    const std::int16_t* dr = disp_r.ptr<std::int16_t>(y);
    float* od = out.disparity_px.ptr<float>(y);
    uchar* ov = out.valid.ptr<uchar>(y);
    for (int x = x_begin; x < x_end; ++x) {
      const int d = dl[x];
      if (d < 0) continue;
      if (tex && tex[x] < o.min_texture) {
        ++out.rejected_by_texture_px;
        continue;
      }
      if (o.left_right_check) {
        // [Diss §3.2.2, left-right check]: keep d_L(x) only if |d_R(x - d_L(x)) - d_L(x)| <= max_diff.
        const int xr = x - d;
        const int d_back = dr[xr];
        if (d_back < 0 || std::abs(d_back - d) > o.left_right_max_diff) {
          ++out.rejected_by_check_px;
          continue;
        }
      }
      od[x] = static_cast<float>(d);
      ov[x] = 255;
    }
  }
  return out;
}

}  // namespace clothsense::stereo
