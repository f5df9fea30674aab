#include "clothsense/isolation/grasp_point.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {
namespace {

TEST(GraspPoint, RectangleGivesItsCentre) {
  cv::Mat mask(120, 160, CV_8U, cv::Scalar(0));
  const cv::Rect r(30, 20, 81, 41);  // odd sides: the centre is one pixel, (70, 40)
  mask(r).setTo(255);
  for (BoundaryDistance m : {BoundaryDistance::kChamfer, BoundaryDistance::kEuclidean}) {
    const auto p = innermost_point(mask, m);
    ASSERT_TRUE(p.has_value());
    // Along x the distance is flat over the middle 41 columns (the short side decides): any of them is innermost,
    // and y must be the middle row.
    EXPECT_EQ(p->pixel.y, 40);
    EXPECT_GE(p->pixel.x, 30 + 20);
    EXPECT_LE(p->pixel.x, 30 + 60);
    EXPECT_NEAR(p->clearance_px, 21.0, 0.5);  // 20 px to the edge pixel + 1 to the first pixel outside
  }
  // A square has a unique innermost pixel: its centre.
  cv::Mat sq(100, 100, CV_8U, cv::Scalar(0));
  sq(cv::Rect(10, 30, 41, 41)).setTo(255);
  const auto c = innermost_point(sq);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->pixel, cv::Point(30, 50));
}

TEST(GraspPoint, LShapeGraspLiesInTheThickPartNotAtTheCentroid) {
  // A thick 60x60 block with a long thin arm (10 px wide, 140 px long) to the right: the centroid falls on the arm's
  // side of the block, the innermost point is the block's centre.
  cv::Mat mask(120, 240, CV_8U, cv::Scalar(0));
  const cv::Rect block(10, 30, 61, 61), arm(71, 80, 140, 11);
  mask(block).setTo(255);
  mask(arm).setTo(255);
  const cv::Moments mo = cv::moments(mask, true);
  const cv::Point2d centroid(mo.m10 / mo.m00, mo.m01 / mo.m00);
  const auto p = innermost_point(mask);
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(block.contains(p->pixel));
  constexpr double kTolPx = 1.5;  // chamfer distances are not exactly Euclidean; the maximum may move a pixel
  EXPECT_NEAR(p->pixel.x, 40, kTolPx);
  EXPECT_NEAR(p->pixel.y, 60, kTolPx);
  EXPECT_GT(cv::norm(cv::Point2d(p->pixel) - centroid), 25.0) << "centroid " << centroid;
  EXPECT_FALSE(cv::Rect(block.x + 20, block.y + 20, 21, 21).contains(cv::Point(centroid)))
      << "the construction should put the centroid away from the block's centre";
}

TEST(GraspPoint, ImageBorderCountsAsBoundaryAndEmptyGivesNothing) {
  cv::Mat mask(50, 50, CV_8U, cv::Scalar(255));  // the whole image
  const auto p = innermost_point(mask);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->pixel.x, 24.5, 0.5);
  EXPECT_NEAR(p->pixel.y, 24.5, 0.5);
  EXPECT_FALSE(innermost_point(cv::Mat(10, 10, CV_8U, cv::Scalar(0))).has_value());
  EXPECT_THROW(innermost_point(cv::Mat()), Error);
  EXPECT_THROW(innermost_point(cv::Mat(4, 4, CV_32F)), Error);
}

}  // namespace
}  // namespace clothsense::isolation
