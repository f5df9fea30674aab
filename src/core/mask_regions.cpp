#include "clothsense/core/mask_regions.hpp"

#include <opencv2/imgproc.hpp>

namespace clothsense::core {

cv::Mat largest_component(const cv::Mat& mask) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) best = i, best_area = area;
  }
  return best > 0 ? cv::Mat(labels == best) : cv::Mat::zeros(mask.size(), CV_8U);
}

}  // namespace clothsense::core
