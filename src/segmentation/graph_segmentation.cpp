#include "clothsense/segmentation/graph_segmentation.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::segmentation {

std::optional<std::string> GraphSegmentationOptions::validate() const {
  std::ostringstream s;
  if (!(std::isfinite(k_reference) && k_reference > 0)) s << "k_reference must be positive, got " << k_reference;
  else if (reference_width <= 0 || reference_height <= 0)
    s << "reference size must be positive, got " << reference_width << "x" << reference_height;
  else if (!(std::isfinite(sigma) && sigma >= 0)) s << "sigma must be >= 0, got " << sigma;
  else if (min_size_reference < 0) s << "min_size_reference must be >= 0, got " << min_size_reference;
  else if (max_processing_width < 0) s << "max_processing_width must be >= 0, got " << max_processing_width;
  else return std::nullopt;
  return s.str();
}

namespace {
/// (W*H) / (W_ref*H_ref): how many times more pixels than the reference image.
double area_ratio(const GraphSegmentationOptions& o, cv::Size size) {
  return static_cast<double>(size.width) * size.height / (static_cast<double>(o.reference_width) * o.reference_height);
}
}  // namespace

double scaled_k(const GraphSegmentationOptions& options, cv::Size size) {
  // tau(C) = k / |C| [Felzenszwalb04, Eq. 5]: |C| grows with the pixel count, so k must too.
  return options.k_reference * area_ratio(options, size);
}

Segmentation segment_graph(const cv::Mat& image, const GraphSegmentationOptions& options) {
  if (auto bad = options.validate()) throw Error("graph segmentation options", *bad);
  if (image.empty()) throw Error("graph segmentation", "empty image");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1)
    throw Error("graph segmentation", "image must be 8-bit BGR or grey, got type " + std::to_string(image.type()));

  cv::Mat work = image;
  const int max_w = options.max_processing_width;
  if (max_w > 0 && image.cols > max_w) {
    const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(image.rows) * max_w / image.cols)));
    cv::resize(image, work, cv::Size(max_w, h), 0, 0, cv::INTER_AREA);
  }
  const double ratio = area_ratio(options, work.size());
  Segmentation out;
  out.k_used = scaled_k(options, work.size());
  out.processed = work.size();
  const double sigma = options.sigma * std::sqrt(ratio);
  const int min_size = static_cast<int>(std::lround(options.min_size_reference * ratio));

  // [Diss §3.2.1] / [Felzenszwalb04]: Kruskal-style merging of pixels in order of colour similarity; two
  // components merge when the edge between them is <= min(Int(C1) + k/|C1|, Int(C2) + k/|C2|).
  auto gs = cv::ximgproc::segmentation::createGraphSegmentation(sigma, static_cast<float>(out.k_used), min_size);
  cv::Mat labels;
  gs->processImage(work, labels);
  if (work.size() != image.size())
    cv::resize(labels, labels, image.size(), 0, 0, cv::INTER_NEAREST);
  out.labels = labels;
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  out.count = static_cast<int>(max_label) + 1;
  return out;
}

}  // namespace clothsense::segmentation
