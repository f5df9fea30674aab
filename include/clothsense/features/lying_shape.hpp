#pragma once
/// \file lying_shape.hpp
/// The outline of a garment lying on a table, seen from above (ours, not in [Diss]), for the lying
/// shape classifier (classification/lying_shape_classifier.hpp). [Diss]'s low-level features
/// (low_level.hpp) see colour, lines, surface and a boundary profile, not what the outline is; a
/// shirt's sleeves, a pair of pants' legs and a dress's widening skirt are.
///
/// The article's mask is turned about its centroid so that its major axis (of the second moments) is
/// vertical, then mirrored so that its third moments along and across the axis are >= 0 (a garment
/// lies at any angle and either side up; the mirror images of a garment are the same category).
/// Of the turned mask and image:
///   1. shape: features::silhouette_shape_descriptor (HOG, width and height profiles,
///      aspect/extent/solidity, Fourier magnitudes);
///   2. gray_hog: features::silhouette_gray_hog (the garment's inner edges: zips, pockets, prints);
///   3. size, from the median depth in the mask (pixel side z / f_x): log area [m²], log major and
///      log minor axis length [m] (sqrt(12 λ) of the second moments: the sides of the rectangle
///      with those moments);
///   4. border_fraction: the share of the outline on the image's outer pixels (a garment larger than
///      the view: its size is then a lower bound);
///   5. color: features::color_histogram of the article's pixels (for the characteristic detectors:
///      dark, white, multi-coloured; the outline classifier gives it no weight by default);
///   6. texture, inside the mask eroded by 3 px: the spread of L*, a*, b*, the mean grey gradient at three
///      scales, the gradient orientations' histogram turned to its largest bin, uniform local binary patterns at
///      radius 1 and 2 (for the characteristic detectors: stripes, plaid, patterns, prints).

#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/features/silhouette_shape.hpp"

namespace clothsense::features {

/// Values of LyingShape::texture.
constexpr int kLyingTextureSize = 3 + 3 + 8 + 10 + 10;

struct LyingShape {
  std::vector<double> shape;     ///< SilhouetteShapeOptions::size() values
  std::vector<double> gray_hog;  ///< SilhouetteShapeOptions::hog_size() values
  double log_area_m2 = 0, log_major_m = 0, log_minor_m = 0;
  double border_fraction = 0;  ///< 0..1
  std::vector<double> color;   ///< kColorHistogramSize values
  std::vector<double> texture;  ///< kLyingTextureSize values
  bool empty() const { return shape.empty(); }
};

/// Number of values of lying_shape_vector with `options`.
int lying_shape_size(const SilhouetteShapeOptions& options = {});

/// The descriptor of the article where `mask` (CV_8U, frame-sized, non-zero = article) is set. An
/// empty mask gives an empty LyingShape. Throws clothsense::Error on an invalid frame, a mask of another
/// size or type, a mask without any depth reading, or invalid options.
LyingShape lying_shape(const core::RgbdFrame& frame, const cv::Mat& mask, const SilhouetteShapeOptions& options = {});

/// [shape, gray_hog, log_area_m2, log_major_m, log_minor_m, border_fraction, color, texture]; empty for an empty shape.
std::vector<double> lying_shape_vector(const LyingShape& shape);

}  // namespace clothsense::features
