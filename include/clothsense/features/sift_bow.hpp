#pragma once
/// \file sift_bow.hpp
/// SIFT descriptors of a segmented article [Diss §3.3.4.1], the words of its SIFT bag of words.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::features {

constexpr int kSiftDimension = 128;

/// OpenCV SIFT's parameters ([Lowe04] defaults, which [Diss] does not change).
struct SiftOptions {
  int max_features = 0;  ///< keep the best n by response; 0 = all
  int octave_layers = 3;
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  double sigma = 1.6;
  /// SIFT runs on the mask's bounding box grown by this margin [px] (same keypoints inside the
  /// article as on the full image, bar ones near the crop whose scale-space support leaves it).
  int crop_margin_px = 32;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// SIFT descriptors (rows x 128, CV_32F) of the segmented image: `bgr` with the background
/// (mask == 0) set to black, keypoints detected where `mask` is non-zero. Zero rows for an empty
/// mask. Throws clothsense::Error on a type or size mismatch or invalid options.
cv::Mat sift_descriptors(const cv::Mat& bgr, const cv::Mat& mask, const SiftOptions& options = {});

}  // namespace clothsense::features
