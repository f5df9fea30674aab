#include "clothsense/features/line_lengths.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

std::optional<std::string> LineLengthOptions::validate() const {
  if (!(canny_low >= 0.0) || !(canny_high >= canny_low)) return "need 0 <= canny_low <= canny_high";
  if (erosion_size_px < 1) return "erosion_size_px must be >= 1, got " + std::to_string(erosion_size_px);
  if (!(bin_width_px > 0.0)) return "bin_width_px must be positive";
  if (bins < 1) return "bins must be >= 1, got " + std::to_string(bins);
  return std::nullopt;
}

double kimura_length(double n_diagonal, double n_isothetic) {
  // [Diss Eq. 3.21] L = [N_d^2 + (N_d + N_o/2)^2]^(1/2) + N_o/2  [Kimura99]
  const double a = n_diagonal + n_isothetic / 2.0;
  return std::sqrt(n_diagonal * n_diagonal + a * a) + n_isothetic / 2.0;
}

std::vector<EdgeLength> edge_lengths(const cv::Mat& edges) {
  if (edges.type() != CV_8U) throw Error("edge_lengths", "edge image must be CV_8U");
  const int W = edges.cols, H = edges.rows;
  auto on = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && edges.at<std::uint8_t>(y, x) != 0; };
  cv::Mat label(H, W, CV_32S, cv::Scalar(-1));
  std::vector<EdgeLength> out;
  std::vector<cv::Point> stack;
  for (int y0 = 0; y0 < H; ++y0) {
    for (int x0 = 0; x0 < W; ++x0) {
      if (!on(x0, y0) || label.at<int>(y0, x0) >= 0) continue;
      // Flood fill one 8-connected component, counting its links as it goes.
      const int id = static_cast<int>(out.size());
      EdgeLength e;
      stack.assign(1, {x0, y0});
      label.at<int>(y0, x0) = id;
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        ++e.pixels;
        const int x = p.x, y = p.y;
        // Each link counted once, from its upper/left pixel: isothetic to the right and down;
        // diagonal down-right and down-left only when no edge pixel bridges the step through a
        // shared 4-neighbour (a staircase L-corner is two isothetic moves, not a diagonal too).
        if (on(x + 1, y)) ++e.n_isothetic;
        if (on(x, y + 1)) ++e.n_isothetic;
        if (on(x + 1, y + 1) && !on(x + 1, y) && !on(x, y + 1)) ++e.n_diagonal;
        if (on(x - 1, y + 1) && !on(x - 1, y) && !on(x, y + 1)) ++e.n_diagonal;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx || dy) && on(x + dx, y + dy) && label.at<int>(y + dy, x + dx) < 0) {
              label.at<int>(y + dy, x + dx) = id;
              stack.push_back({x + dx, y + dy});
            }
          }
        }
      }
      e.length_px = kimura_length(e.n_diagonal, e.n_isothetic);
      out.push_back(e);
    }
  }
  return out;
}

std::vector<double> line_length_histogram(const std::vector<EdgeLength>& edges, const LineLengthOptions& options) {
  if (auto err = options.validate()) throw Error("LineLengthOptions", *err);
  std::vector<double> hist(static_cast<std::size_t>(options.bins), 0.0);
  for (const EdgeLength& e : edges) {
    // [Diss §3.3.3.2] 20 bins of 50 px from 0 to 1000 px; longer lengths go to the last bin.
    const int b = std::min(static_cast<int>(std::floor(e.length_px / options.bin_width_px)), options.bins - 1);
    hist[static_cast<std::size_t>(std::max(b, 0))] += 1.0;
  }
  return hist;
}

cv::Mat article_edges(const cv::Mat& bgr, const cv::Mat& mask, const LineLengthOptions& options) {
  if (auto err = options.validate()) throw Error("LineLengthOptions", *err);
  if (bgr.type() != CV_8UC3) throw Error("article_edges", "image must be CV_8UC3 (BGR)");
  if (mask.type() != CV_8U || mask.size() != bgr.size()) throw Error("article_edges", "mask must be CV_8U of the image's size");
  // The segmented image: background (mask == 0) black [Diss §3.3.2.3].
  cv::Mat segmented(bgr.size(), CV_8UC3, cv::Scalar::all(0));
  bgr.copyTo(segmented, mask);
  cv::Mat gray, edges;
  cv::cvtColor(segmented, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, edges, options.canny_low, options.canny_high);  // [Canny86]
  // [Diss §3.3.3.2] "eroded with a 3 x 3 structuring element of ones to remove effects of the object
  // boundary". Eroding the one-pixel-wide edge image itself would delete every edge, so the mask is
  // eroded and only the edges inside it are kept (our reading of the sentence).
  cv::Mat inner;
  cv::erode(mask != 0, inner, cv::getStructuringElement(cv::MORPH_RECT, {options.erosion_size_px, options.erosion_size_px}),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat kept(edges.size(), CV_8U, cv::Scalar(0));
  edges.copyTo(kept, inner);
  return kept;
}

std::vector<double> histogram_of_line_lengths(const cv::Mat& bgr, const cv::Mat& mask, const LineLengthOptions& options) {
  return line_length_histogram(edge_lengths(article_edges(bgr, mask, options)), options);
}

}  // namespace clothsense::features
