#pragma once
/// \file silhouette.hpp
/// Binary silhouettes of a hanging garment by background subtraction, and the per-image features
/// of [Diss §3.3.1]: area a, eccentricity e (from second moments), the Canny edges of the binary
/// silhouette (BE) and of the grayscale image (CE).

#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "clothsense/features/hausdorff_distance.hpp"

namespace clothsense::features {

/// Background subtraction [Diss §3.3.1]: "These two views are subtracted from a background image to
/// obtain two binary silhouettes of the clothing." [Diss] gives no threshold; these are ours.
struct SilhouetteOptions {
  double difference_threshold = 20.0;  ///< max over B, G, R of |I - background| above which a pixel is cloth [8-bit units];
                                       ///< 10 σ of the side camera's noise (40 lost pale garments on the grey backdrop)
  int open_radius_px = 1;              ///< radius of the morphological opening that removes speckle [px]; 0 = none
  int close_radius_px = 2;             ///< radius of the closing that fills pinholes [px]; 0 = none
  bool keep_largest_component = true;  ///< keep only the largest 8-connected region (one item hangs at a time)
  int border_px = 4;                   ///< border width sampled by estimate_plain_background [px]
  std::optional<std::string> validate() const;  // nullopt = valid
};

/// Silhouette (CV_8U, 255 = cloth, 0 = background) of `color` against `background` (both CV_8UC3
/// of one size). Throws clothsense::Error on empty images, a size or type mismatch, invalid options.
cv::Mat subtract_background(const cv::Mat& color, const cv::Mat& background, const SilhouetteOptions& options = {});

/// A plain background image for `color`: every pixel set to the per-channel median of the image's
/// border (the side camera looks at a plain backdrop and the garment hangs inside the frame).
/// Used when no background image was captured.
cv::Mat estimate_plain_background(const cv::Mat& color, const SilhouetteOptions& options = {});

/// a: number of non-zero pixels of the silhouette [px].
double silhouette_area(const cv::Mat& silhouette);

/// e in [0, 1]: eccentricity of the ellipse with the silhouette's second moments,
///   e = sqrt(1 - λ2/λ1), λ1 >= λ2 the eigenvalues of [[μ20, μ11], [μ11, μ02]] / μ00
/// (0 for a circle, → 1 for a line). 0 for an empty silhouette.
double silhouette_eccentricity(const cv::Mat& silhouette);

/// Canny thresholds [Canny86]. [Diss] names the detector but not its thresholds: ours.
struct CannyOptions {
  double low_threshold = 50.0;    ///< hysteresis low threshold [gradient units]
  double high_threshold = 150.0;  ///< hysteresis high threshold [gradient units]
  int aperture = 3;               ///< Sobel aperture (3, 5 or 7)
  std::optional<std::string> validate() const;
};

struct SilhouetteFeatureOptions {
  CannyOptions silhouette_canny;  ///< BE: edges of the binary silhouette
  CannyOptions gray_canny;        ///< CE: edges of the grayscale image
  /// Keep only grayscale edges within `gray_edge_margin_px` of the silhouette.
  // Departure from Diss §3.3.1: [Diss] takes the Canny edges of the whole grayscale image of the
  // isolated article; we drop edges outside the (dilated) silhouette so that background clutter
  // and sensor noise (the gripper, the backdrop's texture) do not enter f4. false = [Diss].
  bool gray_edges_inside_silhouette = true;
  int gray_edge_margin_px = 3;    ///< dilation of the silhouette for that mask [px]
  std::optional<std::string> validate() const;
};

/// The features of one view [Diss §3.3.1, Appendix A Fig. A.1 step 1].
struct SilhouetteFeatures {
  cv::Size image_size;          ///< size of the image the features came from
  double area_px = 0;           ///< a [px]
  double eccentricity = 0;      ///< e in [0, 1]
  EdgePoints silhouette_edges;  ///< BE: Canny edges of the binary silhouette
  EdgePoints gray_edges;        ///< CE: Canny edges of the grayscale image
  /// Ours: silhouette_shape_descriptor of the silhouette (default options); empty for an empty view
  std::vector<double> shape;
  /// Ours: silhouette_gray_hog of the grayscale image inside the silhouette; empty for an empty view
  std::vector<double> gray_hog;
  bool empty() const { return area_px <= 0; }  ///< no cloth found in the view
};

/// Features of a view from its colour image (CV_8UC3) and silhouette (CV_8U, non-zero = cloth, same
/// size). Throws clothsense::Error on empty images or a size/type mismatch. An all-background
/// silhouette gives features with empty() true.
SilhouetteFeatures silhouette_features(const cv::Mat& color, const cv::Mat& silhouette,
                                       const SilhouetteFeatureOptions& options = {});

}  // namespace clothsense::features
