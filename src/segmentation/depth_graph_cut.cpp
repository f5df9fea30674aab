#include "clothsense/segmentation/depth_graph_cut.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/segmentation/max_flow.hpp"

namespace clothsense::segmentation {

std::optional<std::string> DepthGraphCutOptions::validate() const {
  if (!(sigma_t_m > 0)) return "sigma_t_m must be positive";
  if (!(sigma_n_m > 0)) return "sigma_n_m must be positive";
  if (!(sigma_c > 0)) return "sigma_c must be positive";
  if (!(n_link_weight >= 0)) return "n_link_weight must be >= 0";
  if (neighbourhood != 4 && neighbourhood != 8) return "neighbourhood must be 4 or 8";
  if (!(mu_d_m >= 0)) return "mu_d_m must be >= 0 (0 = image mean)";
  if (!(d_inf_m >= 0)) return "d_inf_m must be >= 0 (0 = image maximum)";
  if (downsample < 1 || downsample > 16) return "downsample must be in [1, 16]";
  return std::nullopt;
}

DepthGraphCutResult depth_graph_cut(const cv::Mat& color, const cv::Mat& depth_m, const cv::Mat& skin_mask,
                                    const DepthGraphCutOptions& options, const cv::Rect& roi_in) {
  if (auto err = options.validate()) throw Error("DepthGraphCutOptions", *err);
  if (color.empty() || color.type() != CV_8UC3) throw Error("depth_graph_cut", "colour must be CV_8UC3");
  if (depth_m.type() != CV_32F || depth_m.size() != color.size())
    throw Error("depth_graph_cut", "depth must be CV_32F of the colour's size");
  if (!skin_mask.empty() && (skin_mask.type() != CV_8U || skin_mask.size() != color.size()))
    throw Error("depth_graph_cut", "skin mask must be CV_8U of the colour's size");

  DepthGraphCutResult result;
  const cv::Mat valid = depth_m > 0;
  double d_max = 0;
  cv::minMaxLoc(depth_m, nullptr, &d_max);
  result.d_inf_m = options.d_inf_m > 0 ? options.d_inf_m : d_max;
  result.mu_d_m = options.mu_d_m > 0 ? options.mu_d_m : (cv::countNonZero(valid) ? cv::mean(depth_m, valid)[0] : 0.0);
  if (!skin_mask.empty()) result.skin = skin_mask != 0;

  const cv::Rect full(0, 0, color.cols, color.rows);
  const cv::Rect roi = roi_in.area() > 0 ? (roi_in & full) : full;
  result.foreground = cv::Mat::zeros(color.size(), CV_8U);
  if (roi.area() == 0) return result;
  // Working images at graph resolution: depth with no reading -> d_inf; skin as a fraction.
  cv::Mat d = depth_m(roi).clone();
  d.setTo(static_cast<float>(result.d_inf_m), ~valid(roi));
  cv::Mat col, skin;
  color(roi).convertTo(col, CV_32FC3);
  if (!skin_mask.empty()) cv::Mat(skin_mask(roi) != 0).convertTo(skin, CV_32F, 1.0 / 255.0);
  const int s = options.downsample;
  if (s > 1) {
    const cv::Size small((roi.width + s - 1) / s, (roi.height + s - 1) / s);
    cv::resize(d, d, small, 0, 0, cv::INTER_AREA);
    cv::resize(col, col, small, 0, 0, cv::INTER_AREA);
    if (!skin.empty()) cv::resize(skin, skin, small, 0, 0, cv::INTER_AREA);
  }
  const int w = d.cols, h = d.rows;
  const double inv_t = 1.0 / (options.sigma_t_m * options.sigma_t_m);
  const double inv_n = 1.0 / (options.sigma_n_m * options.sigma_n_m);
  const double inv_c = 1.0 / (options.sigma_c * options.sigma_c);
  // [Diss Eq. 5.38] the source weight a skin pixel gets: exp(-(d_inf - mu_d)^2 / sigma_t^2)
  const double w_source_skin = std::exp(-(result.d_inf_m - result.mu_d_m) * (result.d_inf_m - result.mu_d_m) * inv_t);

  const int links_per_node = options.neighbourhood == 4 ? 2 : 4;
  MaxFlowGraph graph(w * h, w * h * links_per_node);
  graph.add_nodes(w * h);
  struct Offset { int dx, dy; double factor; };
  const Offset kOffsets[4] = {{1, 0, 1.0}, {0, 1, 1.0}, {1, 1, M_SQRT1_2}, {-1, 1, M_SQRT1_2}};
  for (int y = 0; y < h; ++y) {
    const float* drow = d.ptr<float>(y);
    const float* srow = skin.empty() ? nullptr : skin.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      const double di = drow[x];
      // [Diss Eq. 5.38] w_source = exp(-(d_i - mu_d)^2 / sigma_t^2) (non-skin); skin part with d_inf.
      const double w_source_depth = std::exp(-(di - result.mu_d_m) * (di - result.mu_d_m) * inv_t);
      const double skin_frac = srow ? srow[x] : 0.0;  // 0 or 1 at full resolution
      const double w_source = (1.0 - skin_frac) * w_source_depth + skin_frac * w_source_skin;
      // [Diss Eq. 5.39] w_sink = 1 - w_source
      graph.add_terminal_weights(i, w_source, 1.0 - w_source);
      const cv::Vec3f ci = col.at<cv::Vec3f>(y, x);
      for (int k = 0; k < links_per_node; ++k) {
        const int xn = x + kOffsets[k].dx, yn = y + kOffsets[k].dy;
        if (xn < 0 || xn >= w || yn >= h) continue;
        const double dd = di - d.at<float>(yn, xn);
        const cv::Vec3f dc = ci - col.at<cv::Vec3f>(yn, xn);
        // [Diss Eq. 5.40] w_k = exp(-(d_i - d_{i+k})^2 / sigma_n^2 - ||I_i - I_{i+k}||^2 / sigma_c^2)
        const double wk = options.n_link_weight * kOffsets[k].factor *
                          std::exp(-dd * dd * inv_n - static_cast<double>(dc.dot(dc)) * inv_c);
        graph.add_edge(i, yn * w + xn, wk, wk);
      }
    }
  }
  result.flow = graph.solve();

  cv::Mat fg(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) fg.at<uchar>(y, x) = graph.in_source_segment(y * w + x) ? 255 : 0;
  if (s > 1) cv::resize(fg, fg, roi.size(), 0, 0, cv::INTER_NEAREST);
  fg.copyTo(result.foreground(roi));
  // Skin is never garment.
  if (!result.skin.empty()) result.foreground.setTo(0, result.skin);
  result.foreground_pixels = cv::countNonZero(result.foreground);
  return result;
}

}  // namespace clothsense::segmentation
