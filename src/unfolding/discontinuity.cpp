#include "clothsense/unfolding/discontinuity.hpp"

#include <cmath>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::unfolding {

Discontinuities find_discontinuities(const cv::Mat& height_m, const cv::Mat& cloth_mask, double th_m) {
  if (height_m.empty() || height_m.type() != CV_32FC1) throw Error("find_discontinuities", "height must be non-empty CV_32F");
  if (cloth_mask.type() != CV_8UC1 || cloth_mask.size() != height_m.size())
    throw Error("find_discontinuities", "cloth mask must be CV_8U of the height's size");
  if (!(th_m > 0)) throw Error("find_discontinuities", "th must be positive");
  const int W = height_m.cols, H = height_m.rows;
  // E with the table (0) off the cloth, and a 2-pixel border beyond the image that repeats the
  // edge (what lies beyond the image is unknown: no discontinuity is made up there).
  cv::Mat inner = cv::Mat::zeros(H, W, CV_32F), E;
  height_m.copyTo(inner, cloth_mask);
  cv::copyMakeBorder(inner, E, 2, 2, 2, 2, cv::BORDER_REPLICATE);
  Discontinuities d;
  d.b3 = cv::Mat::zeros(H, W, CV_8U);
  d.b5 = cv::Mat::zeros(H, W, CV_8U);
  d.dc = cv::Mat::zeros(H, W, CV_8U);
  const float th = static_cast<float>(th_m);
  const int stride = E.cols;
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* m = cloth_mask.ptr<std::uint8_t>(y);
    const float* e = E.ptr<float>(y + 2) + 2;  // e[x] = E(x, y)
    std::uint8_t* b3 = d.b3.ptr<std::uint8_t>(y);
    std::uint8_t* b5 = d.b5.ptr<std::uint8_t>(y);
    std::uint8_t* dc = d.dc.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      if (!m[x]) continue;
      const float* p = e + x;
      // [Diss Eq. 4.2] B_3x3 = 1 iff max(|E(x+1,y) - E(x-1,y)|, |E(x,y+1) - E(x,y-1)|) > th.
      const bool jump = std::max(std::abs(p[1] - p[-1]), std::abs(p[stride] - p[-stride])) > th;
      // B_5x5 = 1 iff along x or y the slopes s- = E(p) - E(p-2), s+ = E(p+2) - E(p) have different
      // directions or differ by more than th.
      const float sxm = p[0] - p[-2], sxp = p[2] - p[0];
      const float sym = p[0] - p[-2 * stride], syp = p[2 * stride] - p[0];
      const bool slope = sxm * sxp < 0 || std::abs(sxp - sxm) > th || sym * syp < 0 || std::abs(syp - sym) > th;
      b3[x] = jump ? 255 : 0;
      b5[x] = slope ? 255 : 0;
      dc[x] = (jump && slope) ? 255 : 0;  // D_C = B_3x3 ∩ B_5x5
    }
  }
  return d;
}

cv::Mat continuity_region(const cv::Mat& peak_ridge_mask, const cv::Mat& dc, const cv::Mat& cloth_mask) {
  if (peak_ridge_mask.type() != CV_8UC1 || dc.type() != CV_8UC1 || cloth_mask.type() != CV_8UC1 ||
      peak_ridge_mask.size() != dc.size() || dc.size() != cloth_mask.size())
    throw Error("continuity_region", "peak ridge, D_C and cloth mask must be CV_8U of one size");
  const int W = dc.cols, H = dc.rows;
  cv::Mat cp = cv::Mat::zeros(H, W, CV_8U);
  std::vector<int> queue;
  queue.reserve(static_cast<std::size_t>(W) * H / 4);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (peak_ridge_mask.at<std::uint8_t>(y, x)) {
        cp.at<std::uint8_t>(y, x) = 255;
        queue.push_back(y * W + x);
      }
  // [Diss §4.3.4] flood fill from P_R, "successively incorporating adjacent pixels whose value in the
  // discontinuity function is 0"; 4-neighbours, so that a two-pixel-wide diagonal line of D_C holds.
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const int x = queue[i] % W, y = queue[i] / W;
    const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
      std::uint8_t& c = cp.at<std::uint8_t>(ny[k], nx[k]);
      if (c || dc.at<std::uint8_t>(ny[k], nx[k]) || !cloth_mask.at<std::uint8_t>(ny[k], nx[k])) continue;
      c = 255;
      queue.push_back(ny[k] * W + nx[k]);
    }
  }
  return cp;
}

}  // namespace clothsense::unfolding
