#include "clothsense/isolation/grasp_point.hpp"

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {

std::optional<InnermostPoint> innermost_point(const cv::Mat& mask, BoundaryDistance metric) {
  if (mask.empty()) throw Error("grasp point", "empty mask");
  if (mask.type() != CV_8UC1) throw Error("grasp point", "mask must be CV_8U, got type " + std::to_string(mask.type()));
  if (cv::countNonZero(mask) == 0) return std::nullopt;
  // A one-pixel frame of background, so the image border counts as region boundary.
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat dist;
  // [Diss §3.2.3]: the grasp point is "the location whose distance to the region boundary is maximum",
  // computed by chamfering: D(p) = min_{q not in R} |p - q|, grasp = argmax_p D(p).
  cv::distanceTransform(padded, dist, cv::DIST_L2,
                        metric == BoundaryDistance::kChamfer ? cv::DIST_MASK_5 : cv::DIST_MASK_PRECISE, CV_32F);
  double max_value = 0;
  cv::Point max_loc;
  cv::minMaxLoc(dist, nullptr, &max_value, nullptr, &max_loc);
  return InnermostPoint{max_loc - cv::Point(1, 1), max_value};
}

}  // namespace clothsense::isolation
