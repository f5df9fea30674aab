#include "clothsense/segmentation/foreground_regions.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::segmentation {
namespace {

TEST(ForegroundRegions, RegionTouchingTheBorderIsNeverForeground) {
  cv::Mat labels(40, 50, CV_32S, cv::Scalar(0));                    // 0: background, touches everything
  labels(cv::Rect(10, 10, 10, 10)).setTo(1);                         // 1: inside
  labels(cv::Rect(40, 5, 10, 10)).setTo(2);                          // 2: touches the right border
  labels(cv::Rect(5, 39, 10, 1)).setTo(3);                           // 3: a one-pixel strip in the last row
  labels(cv::Rect(1, 1, 1, 1)).setTo(4);                             // 4: one pixel next to the corner, inside
  const auto fg = foreground_regions(labels, 5);
  ASSERT_EQ(fg.size(), 2u);
  EXPECT_EQ(fg[0].label, 1);
  EXPECT_EQ(fg[1].label, 4);
  EXPECT_EQ(fg[0].area_px, 100);
  EXPECT_EQ(fg[0].bbox, cv::Rect(10, 10, 10, 10));
  EXPECT_DOUBLE_EQ(fg[0].centroid_px.x, 14.5);
  EXPECT_DOUBLE_EQ(fg[0].centroid_px.y, 14.5);
}

TEST(ForegroundRegions, StatisticsMatchBruteForceSeed11) {
  core::Rng rng(11);
  cv::Mat labels(30, 37, CV_32S);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) labels.at<int>(y, x) = rng.uniform_int(0, 6);
  const auto stats = region_statistics(labels, 8);  // label 7 has no pixel
  ASSERT_EQ(stats.size(), 8u);
  EXPECT_EQ(stats[7].area_px, 0);
  for (int l = 0; l < 7; ++l) {
    const cv::Mat m = region_mask(labels, l);
    EXPECT_EQ(stats[static_cast<std::size_t>(l)].area_px, cv::countNonZero(m));
    EXPECT_EQ(stats[static_cast<std::size_t>(l)].bbox, cv::boundingRect(m));
  }
}

TEST(ForegroundRegions, LabelOutOfRangeThrows) {
  cv::Mat labels(4, 4, CV_32S, cv::Scalar(0));
  labels.at<int>(2, 2) = 9;
  EXPECT_THROW(region_statistics(labels, 3), Error);
  EXPECT_THROW(region_statistics(cv::Mat(4, 4, CV_8U), 3), Error);
}

TEST(ForegroundRegions, ColorizeIsDeterministicAndBoundariesDrawn) {
  cv::Mat labels(20, 20, CV_32S, cv::Scalar(0));
  labels(cv::Rect(5, 5, 10, 10)).setTo(1);
  const cv::Mat a = colorize_labels(labels, 4), b = colorize_labels(labels, 4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  cv::Mat img(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  draw_region_boundaries(img, labels, cv::Scalar(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(4, 10), cv::Vec3b(255, 255, 255));  // the row above the square
  EXPECT_EQ(img.at<cv::Vec3b>(10, 10), cv::Vec3b(0, 0, 0));       // inside
}

}  // namespace
}  // namespace clothsense::segmentation
