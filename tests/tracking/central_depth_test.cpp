#include <gtest/gtest.h>

#include "clothsense/tracking/mesh_tracker.hpp"

namespace clothsense::tracking {
namespace {

TEST(CentralDepth, IsTheMedianOfTheCentralNinthAndIgnoresTheRest) {
  core::RgbdFrame f;
  f.depth_m = cv::Mat(90, 120, CV_32F, cv::Scalar(3.0f));          // wall everywhere
  f.depth_m(cv::Rect(40, 30, 40, 30)).setTo(1.2f);                  // the central ninth: the garment
  f.depth_m.at<float>(45, 50) = 0.0f;                                // a hole: no reading
  f.color = cv::Mat(90, 120, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FLOAT_EQ(static_cast<float>(central_depth_m(f)), 1.2f);
  f.depth_m.setTo(0.0f);
  EXPECT_EQ(central_depth_m(f), 0.0);
}

}  // namespace
}  // namespace clothsense::tracking
