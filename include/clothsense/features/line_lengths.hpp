#pragma once
/// \file line_lengths.hpp
/// Histogram of line lengths (HLL) [Diss §3.3.3.2, Eq. 3.21]: Canny edges inside the article,
/// each edge's length by Kimura's formula, binned.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace clothsense::features {

constexpr int kLineLengthBins = 20;  ///< 20 bins of 50 px, 0..1000 px [Diss §3.3.3.2]

struct LineLengthOptions {
  double canny_low = 50.0;    ///< Canny hysteresis thresholds (gray levels of the Sobel gradient)
  double canny_high = 150.0;  ///< (not given in [Diss]; OpenCV's customary 1:3 pair)
  /// The article mask is eroded by a square of this side [px] before edges are kept, removing the
  /// object boundary's edges [Diss §3.3.3.2: "eroded with a 3 x 3 structuring element of ones"].
  int erosion_size_px = 3;
  double bin_width_px = 50.0;  ///< [Diss §3.3.3.2]
  int bins = kLineLengthBins;  ///< lengths beyond bins * bin_width go to the last bin

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// [Diss Eq. 3.21] L = [N_d^2 + (N_d + N_o/2)^2]^(1/2) + N_o/2, with N_d diagonal and N_o
/// isothetic (horizontal/vertical) moves along the pixel chain.
double kimura_length(double n_diagonal, double n_isothetic);

/// One edge: an 8-connected component of the edge image with its move counts and length.
struct EdgeLength {
  int pixels = 0;
  int n_diagonal = 0;   ///< diagonal links not bridged by a shared 4-neighbour edge pixel
  int n_isothetic = 0;  ///< 4-neighbour links
  double length_px = 0.0;  ///< kimura_length(n_diagonal, n_isothetic)
};

/// Edges of a binary edge image (CV_8U, non-zero = edge): one entry per 8-connected component,
/// in the order of each component's first pixel (row-major). A straight horizontal run of n
/// pixels has N_o = n - 1, N_d = 0, so L = n - 1.
std::vector<EdgeLength> edge_lengths(const cv::Mat& edges);

/// Histogram (counts of edges per 50-px bin, bin = floor(L / 50), capped at the last) of a list.
std::vector<double> line_length_histogram(const std::vector<EdgeLength>& edges,
                                          const LineLengthOptions& options = {});

/// The edge image used by the HLL: Canny of the segmented gray image (background black), kept
/// where the eroded mask is non-zero. CV_8U, 255 = edge.
cv::Mat article_edges(const cv::Mat& bgr, const cv::Mat& mask, const LineLengthOptions& options = {});

/// HLL of an article [Diss §3.3.3.2]: `bins` counts (number of edges per length bin).
/// Throws clothsense::Error on a type or size mismatch or invalid options.
std::vector<double> histogram_of_line_lengths(const cv::Mat& bgr, const cv::Mat& mask,
                                              const LineLengthOptions& options = {});

}  // namespace clothsense::features
