#pragma once
/// \file graph_segmentation.hpp
/// Graph-based image segmentation [Felzenszwalb04] of an overhead colour image, as [Diss §3.2.1] uses it
/// to lay out the items of a laundry pile.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::segmentation {

/// Settings of the graph-based segmentation. [Diss §3.2.1] segments 320x240 images with k = 500.
///
/// The threshold of [Felzenszwalb04] is tau(C) = k / |C| with |C| a component's size in pixels, so the same
/// scene at another resolution needs k scaled by the pixel count to give the same segments:
///   k(W, H) = k_reference * (W * H) / (W_ref * H_ref),
/// and likewise the minimum component size; the smoothing sigma scales with the linear size sqrt(W*H / (W_ref*H_ref)).
/// `max_processing_width` > 0 first shrinks wider images to that width (the segmentation then runs at that size and
/// the labels are scaled back with nearest-neighbour sampling); 0 segments at the input resolution.
struct GraphSegmentationOptions {
  double k_reference = 500.0;    ///< scale parameter k at the reference size [Diss §3.2.1]
  int reference_width = 320;     ///< [px], the image size [Diss §3.2.1] uses k = 500 at
  int reference_height = 240;    ///< [px]
  double sigma = 0.5;            ///< Gaussian pre-smoothing [px] at the reference size ([Felzenszwalb04] code default)
  int min_size_reference = 20;   ///< smallest component [px] at the reference size ([Felzenszwalb04] code example)
  /// Images wider than this [px] are shrunk to it before segmenting; 0 = always segment at the input size. 320 by
  /// default: the
  /// resolution of [Diss §3.2.1], which also keeps the 640x480 pile analysis inside its 50 ms budget
  /// (OpenCV's segmentation takes ~150 ms at 640x480, ~30 ms at 320x240 here).
  int max_processing_width = 320;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// One segmentation: a label per pixel of the input image.
struct Segmentation {
  cv::Mat labels;       ///< CV_32S, input size, 0 .. count-1
  int count = 0;        ///< number of segments
  double k_used = 0;    ///< k after scaling to the processing resolution
  cv::Size processed;   ///< size the segmentation ran at [px]
};

/// k for an image of `size` from the reference k [Diss §3.2.1]: k = k_ref * (W*H) / (W_ref*H_ref).
double scaled_k(const GraphSegmentationOptions& options, cv::Size size);

/// Segments a BGR (CV_8UC3) or grey (CV_8UC1) image. Throws clothsense::Error on an empty or wrongly typed
/// image or invalid options.
Segmentation segment_graph(const cv::Mat& image, const GraphSegmentationOptions& options = {});

}  // namespace clothsense::segmentation
