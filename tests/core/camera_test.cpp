#include "clothsense/core/camera.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace clothsense::core {
namespace {

constexpr double kTol = 1e-9;  // double round-off

TEST(Camera, BackProjectThenProjectIsIdentity) {
  const Camera cam{520.0, 530.0, 300.0, 250.0, 640, 480};
  for (double x : {0.0, 123.4, 639.0})
    for (double y : {0.0, 77.7, 479.0})
      for (double z : {0.5, 1.3, 4.0}) {
        const Eigen::Vector3d p = cam.back_project(x, y, z);
        EXPECT_NEAR(p.z(), z, kTol);
        const Eigen::Vector2d px = cam.project(p);
        EXPECT_NEAR(px.x(), x, 1e-9);
        EXPECT_NEAR(px.y(), y, 1e-9);
      }
}

TEST(Camera, PrincipalPointLiesOnTheOpticalAxis) {
  const Camera cam = Camera::kinect();
  const Eigen::Vector3d p = cam.back_project(cam.cx, cam.cy, 2.0);
  EXPECT_NEAR(p.x(), 0.0, kTol);
  EXPECT_NEAR(p.y(), 0.0, kTol);
}

TEST(Camera, ValidateNamesTheBadField) {
  Camera cam;
  EXPECT_FALSE(cam.validate());
  cam.fx = -1;
  ASSERT_TRUE(cam.validate());
  EXPECT_NE(cam.validate()->find("fx"), std::string::npos);
  cam = Camera{};
  cam.height = 0;
  EXPECT_NE(cam.validate()->find("height"), std::string::npos);
  // fx 1e-300 passed as "positive" and gave a PLY of -inf: focal lengths and the principal point have sane bounds.
  for (double bad : {1e-300, 0.5, 2e6, std::numeric_limits<double>::infinity()}) {
    cam = Camera{};
    cam.fy = bad;
    ASSERT_TRUE(cam.validate()) << bad;
    EXPECT_NE(cam.validate()->find("fy must be in [1, 1e6] px"), std::string::npos) << *cam.validate();
  }
  cam = Camera{};
  cam.cx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(cam.validate().value_or("").find("cx"), std::string::npos);
}

TEST(Camera, HalfResolutionKeepsRaysOfPixelCentres) {
  const Camera cam = Camera::kinect();
  const Camera half = cam.scaled(0.5);
  EXPECT_EQ(half.width, 320);
  EXPECT_EQ(half.height, 240);
  // Full-res pixel (2x+0.5, 2y+0.5) is the centre of half-res pixel (x, y).
  const Eigen::Vector3d a = cam.back_project(2 * 10 + 0.5, 2 * 20 + 0.5, 1.0);
  const Eigen::Vector3d b = half.back_project(10, 20, 1.0);
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-12);
}

TEST(Camera, ContainsUsesPixelExtents) {
  const Camera cam = Camera::kinect();
  EXPECT_TRUE(cam.contains({0, 0}));
  EXPECT_TRUE(cam.contains({639.4, 479.4}));
  EXPECT_FALSE(cam.contains({639.6, 10}));
  EXPECT_FALSE(cam.contains({-0.6, 10}));
}

}  // namespace
}  // namespace clothsense::core
