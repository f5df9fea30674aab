#pragma once
/// \file silhouette_shape.hpp
/// A shape descriptor of a binary silhouette, invariant to translation and scale (ours, not in
/// [Diss]): what the outline looks like, for the hanging classifier's learned method. Parts, in order:
///   1. HOG [Dalal05] of the silhouette cropped to its bounding box and resized (aspect kept) into a
///      canvas_width_px × canvas_height_px canvas: per cell of cell_px², a histogram of unsigned
///      gradient orientation (orientation_bins over [0, π), bilinear in angle, weighted by magnitude);
///      the whole HOG block is L2-normalised.
///   2. Width profile: profile_bins bands down the bounding box, mean row width of the band / box height.
///   3. Height profile: column_bins bands across the box, mean column height of the band / box height.
///   4. Aspect w/h, extent a/(w h), solidity a / area of the convex hull.
///   5. Fourier descriptors [Zahn72] of the largest outer contour, resampled to 64 points by arc
///      length: |Z_k| for k = ±1 … ±fourier_terms/2 over sqrt(Σ_{k≠0} |Z_k|²).

#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clothsense::features {

struct SilhouetteShapeOptions {
  int canvas_width_px = 32;   ///< HOG canvas [px]
  int canvas_height_px = 64;  ///< HOG canvas [px]
  int cell_px = 8;            ///< HOG cell side [px]; must divide both canvas sides
  int orientation_bins = 9;   ///< HOG bins over [0, π)
  int profile_bins = 16;      ///< width profile bands (rows)
  int column_bins = 8;        ///< height profile bands (columns)
  int fourier_terms = 16;     ///< Fourier magnitudes (even)
  std::optional<std::string> validate() const;  // nullopt = valid
  int hog_size() const { return (canvas_width_px / cell_px) * (canvas_height_px / cell_px) * orientation_bins; }
  /// Length of the descriptor: HOG + width profile + height profile + 3 + Fourier.
  int size() const { return hog_size() + profile_bins + column_bins + 3 + fourier_terms; }
};

/// The descriptor of `silhouette` (CV_8U, non-zero = cloth), size() values. An empty silhouette
/// gives an empty vector. Throws clothsense::Error on an empty or non-CV_8U image or invalid options.
std::vector<double> silhouette_shape_descriptor(const cv::Mat& silhouette, const SilhouetteShapeOptions& options = {});

/// Part 6, apart (it needs the image): the same HOG (hog_size() values) of the grayscale image (CV_8U)
/// inside the silhouette, cropped and resized as in part 1, the outside set to the mean grey inside
/// (so the outline adds no gradient): the garment's inner edges (folds, seams, hems, stripes). Empty
/// for an empty silhouette; throws clothsense::Error on a type or size mismatch.
std::vector<double> silhouette_gray_hog(const cv::Mat& gray, const cv::Mat& silhouette,
                                        const SilhouetteShapeOptions& options = {});

}  // namespace clothsense::features
