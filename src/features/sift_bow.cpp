#include "clothsense/features/sift_bow.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::features {

std::optional<std::string> SiftOptions::validate() const {
  if (max_features < 0) return "max_features must be >= 0";
  if (octave_layers < 1) return "octave_layers must be >= 1";
  if (!(contrast_threshold >= 0.0)) return "contrast_threshold must be >= 0";
  if (!(edge_threshold > 0.0)) return "edge_threshold must be positive";
  if (!(sigma > 0.0)) return "sigma must be positive";
  if (crop_margin_px < 0) return "crop_margin_px must be >= 0";
  return std::nullopt;
}

cv::Mat sift_descriptors(const cv::Mat& bgr, const cv::Mat& mask, const SiftOptions& options) {
  if (auto err = options.validate()) throw Error("SiftOptions", *err);
  if (bgr.type() != CV_8UC3) throw Error("sift_descriptors", "image must be CV_8UC3 (BGR)");
  if (mask.type() != CV_8U || mask.size() != bgr.size()) throw Error("sift_descriptors", "mask must be CV_8U of the image's size");
  cv::Mat descriptors(0, kSiftDimension, CV_32F);
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty()) return descriptors;
  // Work on the mask's bounding box plus a margin: the article is what SIFT looks at, and the
  // crop saves the scale space of the empty background.
  const cv::Rect grown = (box + cv::Size(2 * options.crop_margin_px, 2 * options.crop_margin_px)) -
                         cv::Point(options.crop_margin_px, options.crop_margin_px);
  const cv::Rect crop = grown & cv::Rect(0, 0, bgr.cols, bgr.rows);
  // [Diss §3.3.4.1] SIFT on the article after foreground/background segmentation: background black.
  cv::Mat segmented(crop.size(), CV_8UC3, cv::Scalar::all(0));
  bgr(crop).copyTo(segmented, mask(crop));
  cv::Mat gray;
  cv::cvtColor(segmented, gray, cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, options.octave_layers, options.contrast_threshold,
                                            options.edge_threshold, options.sigma);  // [Lowe04]
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat out;
  sift->detectAndCompute(gray, mask(crop), keypoints, out);
  if (out.empty()) return descriptors;
  out.convertTo(descriptors, CV_32F);
  return descriptors;
}

}  // namespace clothsense::features
