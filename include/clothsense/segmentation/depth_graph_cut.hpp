#pragma once
/// \file depth_graph_cut.hpp
/// Foreground / background segmentation of a held garment from depth and colour by a minimum graph cut
/// [Diss §5.4.1, Eqs. 5.38–5.40], with skin pixels (the hands holding it) pushed to the background.
///
/// Each pixel i is a node; source = foreground (garment), sink = background.
///   t-links [Diss Eq. 5.38, 5.39]:
///     w_source = exp(-(d_i - mu_d)^2 / sigma_t^2)    if pixel i is not skin
///     w_source = exp(-(d_inf - mu_d)^2 / sigma_t^2)  if pixel i is skin
///     w_sink   = 1 - w_source
///   n-links to each neighbour i+k [Diss Eq. 5.40]:
///     w_k = exp(-(d_i - d_{i+k})^2 / sigma_n^2 - ||I_i - I_{i+k}||^2 / sigma_c^2)
/// The minimum cut is found by Boykov–Kolmogorov max-flow (max_flow.hpp). [Diss] says it solved this with
/// the alpha-beta swap; for two labels the swap move is exactly one s-t minimum cut.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::segmentation {

struct DepthGraphCutOptions {
  double sigma_t_m = 0.15;   ///< sigma_t: depth spread of the object about mu_d [m] [Diss Eq. 5.38]
  double sigma_n_m = 0.02;   ///< sigma_n: depth difference scale of neighbours [m] [Diss Eq. 5.40]
  double sigma_c = 40.0;     ///< sigma_c: colour difference scale of neighbours [8-bit BGR units] [Diss Eq. 5.40]
  double n_link_weight = 1.0;  ///< factor on every n-link ([Diss]: 1, Eq. 5.40 as written)
  int neighbourhood = 4;     ///< 4 or 8 neighbours (diagonal links scaled by 1/sqrt(2))
  /// mu_d [m]. 0 = the mean of the valid depth in the image, as [Diss] defines it. A tracker that knows
  /// where the object is can pass its depth here.
  double mu_d_m = 0.0;
  /// d_inf [m], "the highest depth value captured by the sensor" [Diss §5.4.1]; also the depth given to pixels
  /// with no reading. Default: a Kinect-class sensor's far limit. 0 = the largest depth in this image.
  double d_inf_m = 8.0;
  /// Graph over every `downsample`-th pixel (block means), upsampled afterwards. 1 = every pixel ([Diss]);
  /// larger values are a speed option.
  int downsample = 1;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

struct DepthGraphCutResult {
  cv::Mat foreground;   ///< CV_8U, 255 = object (skin pixels never are)
  cv::Mat skin;         ///< CV_8U, 255 = skin (copy of the input skin mask, or empty)
  double mu_d_m = 0;    ///< mu_d used
  double d_inf_m = 0;   ///< d_inf used
  double flow = 0;      ///< capacity of the minimum cut
  int foreground_pixels = 0;
};

/// Segments one frame. `color` CV_8UC3 BGR, `depth_m` CV_32F (0 = no reading), `skin_mask` CV_8U
/// (non-zero = skin) or empty. `roi` (optional, a speed option) builds the graph over that rectangle only;
/// pixels outside it are background; mu_d and d_inf are still taken from the whole image.
/// Throws clothsense::Error on bad sizes or types or invalid options.
DepthGraphCutResult depth_graph_cut(const cv::Mat& color, const cv::Mat& depth_m, const cv::Mat& skin_mask,
                                    const DepthGraphCutOptions& options = {}, const cv::Rect& roi = cv::Rect());

}  // namespace clothsense::segmentation
