#include "clothsense/core/depth_registration.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"

namespace clothsense::core {
namespace {

TEST(DepthRegistration, EachColourPixelTakesTheNearestMappedDepthPixel) {
  // Depth 64x48 whose value encodes its pixel: 1 + x + 100 y [m].
  cv::Mat depth(48, 64, CV_32F);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) depth.at<float>(y, x) = static_cast<float>(1 + x + 100 * y);
  const DepthRegistration r{0.5, 0.5, -3, -2};
  const cv::Mat out = depth_in_color(depth, cv::Size(128, 100), r);
  ASSERT_EQ(out.size(), cv::Size(128, 100));
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const long xd = std::lround(0.5 * x - 3), yd = std::lround(0.5 * y - 2);
      const bool in = xd >= 0 && xd < 64 && yd >= 0 && yd < 48;
      ASSERT_EQ(out.at<float>(y, x), in ? static_cast<float>(1 + xd + 100 * yd) : 0.0f) << x << "," << y;
    }
}

TEST(DepthRegistration, ParsesTheNamedMapAndFourNumbersAndRefusesTheRest) {
  const auto k = DepthRegistration::parse("kinect-sxga");
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->scale_x, DepthRegistration::kinect_sxga().scale_x);
  const auto n = DepthRegistration::parse("0.5,0.25,-3,4.5");
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(n->scale_y, 0.25);
  EXPECT_EQ(n->offset_y, 4.5);
  std::string why;
  EXPECT_FALSE(DepthRegistration::parse("1,2,3", &why).has_value());
  EXPECT_NE(why.find("four numbers"), std::string::npos) << why;
  EXPECT_FALSE(DepthRegistration::parse("1,x,3,4", &why).has_value());
  EXPECT_FALSE(DepthRegistration::parse("0,1,3,4", &why).has_value());
  EXPECT_THROW(depth_in_color(cv::Mat(), cv::Size(4, 4), DepthRegistration{}), Error);
  EXPECT_THROW(depth_in_color(cv::Mat(4, 4, CV_16U), cv::Size(4, 4), DepthRegistration{}), Error);
}

}  // namespace
}  // namespace clothsense::core
