#include "clothsense/core/rgbd_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "clothsense/core/error.hpp"

namespace clothsense::core {
namespace {

RgbdFrame make_frame(int w, int h, float z) {
  RgbdFrame f;
  f.camera = Camera{500, 500, (w - 1) / 2.0, (h - 1) / 2.0, w, h};
  f.color = cv::Mat(h, w, CV_8UC3, cv::Scalar(10, 20, 30));
  f.depth_m = cv::Mat(h, w, CV_32F, cv::Scalar(z));
  return f;
}

TEST(RgbdFrame, ValidFramePasses) { EXPECT_NO_THROW(make_frame(32, 24, 1.0f).validate()); }

TEST(RgbdFrame, SizeMismatchIsReportedWithBothSizes) {
  RgbdFrame f = make_frame(32, 24, 1.0f);
  f.color = cv::Mat(12, 16, CV_8UC3);
  try {
    f.validate("frame 17");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "frame 17: depth 32x24 does not match color 16x12");
  }
}

TEST(RgbdFrame, NanAndInfDepthAreRejectedWithThePixel) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.5f}) {
    RgbdFrame f = make_frame(8, 6, 1.0f);
    f.depth_m.at<float>(2, 5) = bad;
    try {
      f.validate();
      FAIL() << "no error for " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("pixel (5, 2)"), std::string::npos) << e.what();
    }
  }
}

TEST(RgbdFrame, EmptyDepthIsRejected) {
  RgbdFrame f = make_frame(8, 6, 1.0f);
  f.depth_m = cv::Mat();
  EXPECT_THROW(f.validate(), Error);
}

TEST(DepthConversion, MillimetresAndTumScaleRoundTrip) {
  cv::Mat raw(2, 3, CV_16U);
  raw.at<std::uint16_t>(0, 0) = 0;
  raw.at<std::uint16_t>(0, 1) = 1000;
  raw.at<std::uint16_t>(0, 2) = 65535;
  raw.at<std::uint16_t>(1, 0) = 5000;
  raw.at<std::uint16_t>(1, 1) = 1;
  raw.at<std::uint16_t>(1, 2) = 12345;
  for (double scale : {1000.0, 5000.0}) {
    const cv::Mat m = depth_to_metres(raw, scale);
    EXPECT_FLOAT_EQ(m.at<float>(0, 0), 0.0f);
    EXPECT_FLOAT_EQ(m.at<float>(0, 1), static_cast<float>(1000 / scale));
    EXPECT_EQ(cv::norm(depth_to_u16(m, scale), raw, cv::NORM_INF), 0.0);
  }
}

TEST(DepthConversion, BeyondRangeBecomesNoReading) {
  cv::Mat m(1, 2, CV_32F);
  m.at<float>(0, 0) = 70.0f;  // 70000 mm does not fit 16 bits
  m.at<float>(0, 1) = 1.0f;
  const cv::Mat u = depth_to_u16(m, 1000.0);
  EXPECT_EQ(u.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(u.at<std::uint16_t>(0, 1), 1000);
}

TEST(DepthConversion, EightBitInputIsRejected) {
  EXPECT_THROW(depth_to_metres(cv::Mat(2, 2, CV_8U, cv::Scalar(1)), 1000.0), Error);
  EXPECT_THROW(depth_to_metres(cv::Mat(2, 2, CV_16U, cv::Scalar(1)), 0.0), Error);
}

TEST(DepthConversion, ValidFraction) {
  cv::Mat m(10, 10, CV_32F, cv::Scalar(0));
  m(cv::Rect(0, 0, 5, 10)).setTo(1.0);
  EXPECT_DOUBLE_EQ(valid_depth_fraction(m), 0.5);
}

}  // namespace
}  // namespace clothsense::core
