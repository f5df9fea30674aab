#include "clothsense/segmentation/graph_segmentation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/segmentation/foreground_regions.hpp"

namespace clothsense::segmentation {
namespace {

/// A grey-ish background with three coloured rectangles inside and one touching the right border, plus seeded
/// noise of `noise_sigma` grey levels. Rectangles are given at 320x240 and scaled with the image.
struct Synthetic {
  cv::Mat image;
  std::vector<cv::Rect> inside;  ///< rectangles that do not touch the border
  cv::Rect at_border;            ///< rectangle touching the right border
};

Synthetic make_image(int width, std::uint64_t seed, double noise_sigma) {
  const double s = width / 320.0;
  auto R = [s](int x, int y, int w, int h) {
    return cv::Rect(static_cast<int>(x * s), static_cast<int>(y * s), static_cast<int>(w * s), static_cast<int>(h * s));
  };
  Synthetic out;
  out.image = cv::Mat(static_cast<int>(240 * s), width, CV_8UC3, cv::Scalar(120, 120, 120));
  out.inside = {R(30, 40, 80, 60), R(150, 30, 60, 90), R(60, 150, 120, 50)};
  out.at_border = R(250, 100, 70, 60);
  const cv::Scalar colors[] = {{200, 40, 40}, {40, 200, 40}, {40, 40, 200}};
  for (int i = 0; i < 3; ++i) cv::rectangle(out.image, out.inside[static_cast<std::size_t>(i)], colors[i], cv::FILLED);
  cv::rectangle(out.image, out.at_border, cv::Scalar(0, 220, 220), cv::FILLED);
  core::Rng rng(seed);
  for (int y = 0; y < out.image.rows; ++y)
    for (int x = 0; x < out.image.cols; ++x)
      for (int k = 0; k < 3; ++k) {
        uchar& v = out.image.at<cv::Vec3b>(y, x)[k];
        v = cv::saturate_cast<uchar>(v + rng.normal(0, noise_sigma));
      }
  return out;
}

/// Fraction of the rectangle's pixels that carry its majority label. The outer `margin_px` rows and columns are left
/// out: the pre-smoothing blends colours across an edge and the segmentation puts those pixels in thin strips of
/// their own (the over-segmentation [Diss Fig. 3.2] shows).
double purity(const cv::Mat& labels, cv::Rect r, int* majority, int margin_px = 2) {
  r = cv::Rect(r.x + margin_px, r.y + margin_px, r.width - 2 * margin_px, r.height - 2 * margin_px);
  std::map<int, int> count;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) ++count[labels.at<int>(y, x)];
  auto best = std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; });
  *majority = best->first;
  return static_cast<double>(best->second) / r.area();
}

TEST(GraphSegmentation, ScaledKFollowsPixelCount) {
  GraphSegmentationOptions o;
  EXPECT_DOUBLE_EQ(scaled_k(o, {320, 240}), 500.0);   // [Diss §3.2.1]
  EXPECT_DOUBLE_EQ(scaled_k(o, {640, 480}), 2000.0);  // 4x the pixels
  EXPECT_DOUBLE_EQ(scaled_k(o, {160, 120}), 125.0);
}

TEST(GraphSegmentation, ColouredRectanglesAreSegmentsNoiseSeed3Sigma4) {
  const Synthetic s = make_image(320, 3, 4.0);
  const Segmentation seg = segment_graph(s.image);
  EXPECT_EQ(seg.labels.size(), s.image.size());
  EXPECT_EQ(seg.processed, cv::Size(320, 240));
  EXPECT_DOUBLE_EQ(seg.k_used, 500.0);
  std::set<int> seen;
  for (const cv::Rect& r : s.inside) {
    int label = -1;
    EXPECT_GT(purity(seg.labels, r, &label), 0.99);
    EXPECT_TRUE(seen.insert(label).second) << "two rectangles share a segment";
  }
}

TEST(GraphSegmentation, ProcessingResolutionGivesTheSameLayoutAt640NoiseSeed5Sigma4) {
  const Synthetic s = make_image(640, 5, 4.0);
  GraphSegmentationOptions native;
  native.max_processing_width = 0;  // segment at 640x480, k scaled to 2000
  const Segmentation a = segment_graph(s.image, native);
  const Segmentation b = segment_graph(s.image);  // default: at 320x240, labels scaled back
  EXPECT_DOUBLE_EQ(a.k_used, 2000.0);
  EXPECT_DOUBLE_EQ(b.k_used, 500.0);
  EXPECT_EQ(b.labels.size(), s.image.size());
  for (const Segmentation* seg : {&a, &b}) {
    const auto fg = foreground_regions(seg->labels, seg->count);
    int big = 0;
    for (const Region& r : fg) big += r.area_px > 0.005 * s.image.total();
    EXPECT_EQ(big, 3) << "the three inside rectangles, not the border one nor the background";
  }
}

TEST(GraphSegmentation, GreyImagesAreAccepted) {
  cv::Mat grey(60, 80, CV_8U, cv::Scalar(50));
  cv::rectangle(grey, cv::Rect(20, 20, 30, 20), cv::Scalar(200), cv::FILLED);
  const Segmentation seg = segment_graph(grey);
  int label = -1;
  EXPECT_GT(purity(seg.labels, cv::Rect(20, 20, 30, 20), &label), 0.95);
  EXPECT_NE(label, seg.labels.at<int>(0, 0));
}

TEST(GraphSegmentation, BadInputThrows) {
  EXPECT_THROW(segment_graph(cv::Mat()), Error);
  EXPECT_THROW(segment_graph(cv::Mat(10, 10, CV_32F, cv::Scalar(0))), Error);
  GraphSegmentationOptions o;
  o.k_reference = -1;
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(segment_graph(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)), o), Error);
}

}  // namespace
}  // namespace clothsense::segmentation
