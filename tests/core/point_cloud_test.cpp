#include "clothsense/core/point_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::core {
namespace {

constexpr double kTolM = 1e-5;  // float precision at ~1 m

TEST(PointCloud, FrontoParallelPlaneBackProjectsToConstantZ) {
  const Camera cam{100, 100, 15.5, 11.5, 32, 24};
  cv::Mat depth(24, 32, CV_32F, cv::Scalar(1.5));
  depth(cv::Rect(0, 0, 4, 4)).setTo(0);  // 16 pixels without a reading
  const PointCloud cloud = back_project(depth, cam);
  ASSERT_EQ(cloud.size(), 32u * 24u - 16u);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_NEAR(cloud.points[i].z(), 1.5, kTolM);
    const Eigen::Vector2d px = cam.project(cloud.points[i].cast<double>());
    EXPECT_NEAR(px.x(), cloud.pixels[i].x, 1e-3);
    EXPECT_NEAR(px.y(), cloud.pixels[i].y, 1e-3);
  }
}

TEST(PointCloud, OrganisedHasNanWhereDepthIsMissing) {
  const Camera cam{100, 100, 1.5, 1.5, 4, 4};
  cv::Mat depth(4, 4, CV_32F, cv::Scalar(2.0));
  depth.at<float>(1, 2) = 0;
  const cv::Mat org = back_project_organised(depth, cam);
  ASSERT_EQ(org.type(), CV_32FC3);
  EXPECT_TRUE(std::isnan(org.at<cv::Vec3f>(1, 2)[0]));
  EXPECT_NEAR(org.at<cv::Vec3f>(0, 0)[0], (0 - 1.5) * 2.0 / 100, kTolM);
  EXPECT_NEAR(org.at<cv::Vec3f>(3, 3)[2], 2.0, kTolM);
}

TEST(PointCloud, MaskAndColourSelectPoints) {
  const Camera cam{100, 100, 1.5, 1.5, 4, 4};
  cv::Mat depth(4, 4, CV_32F, cv::Scalar(1.0));
  cv::Mat color(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat mask(4, 4, CV_8U, cv::Scalar(0));
  mask.at<unsigned char>(2, 1) = 255;
  const PointCloud cloud = back_project(depth, cam, color, mask);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.pixels[0], cv::Point(1, 2));
  EXPECT_EQ(cloud.colors[0], cv::Vec3b(1, 2, 3));
}

TEST(PointCloud, WrongSizeAgainstCameraIsAnError) {
  const Camera cam{100, 100, 1.5, 1.5, 4, 4};
  EXPECT_THROW(back_project(cv::Mat(5, 4, CV_32F, cv::Scalar(1.0)), cam), Error);
}

TEST(PointCloud, ProjectMarksPointsBehindTheCamera) {
  const auto px = project({Eigen::Vector3f(0, 0, -1), Eigen::Vector3f(0.1f, 0, 1)}, Camera::kinect());
  EXPECT_TRUE(std::isnan(px[0].x()));
  EXPECT_NEAR(px[1].x(), 319.5 + 52.5, 1e-4);
}

}  // namespace
}  // namespace clothsense::core
