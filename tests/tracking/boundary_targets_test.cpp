#include <gtest/gtest.h>

#include "clothsense/tracking/boundary_targets.hpp"

namespace clothsense::tracking {
namespace {

struct Square {
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8U);
  cv::Mat depth = cv::Mat(200, 200, CV_32F, cv::Scalar(1.0f));
  core::Camera cam = core::Camera::kinect().scaled(200.0 / 640.0);
  Square() { mask(cv::Rect(50, 50, 100, 100)).setTo(255); }
};

TEST(BoundaryTargets, ContourPointsLieOnTheMaskEdgeWithItsDepth) {
  Square s;
  const BoundaryContour G = extract_boundary(s.mask, s.depth, s.cam, 1);
  EXPECT_EQ(G.size(), 396u);  // the 4 * 99 pixels around a 100 x 100 square
  for (std::size_t i = 0; i < G.size(); ++i) {
    const Eigen::Vector2d p = G.px[i];
    const bool on_edge = p.x() == 50 || p.x() == 149 || p.y() == 50 || p.y() == 149;
    EXPECT_TRUE(on_edge) << p.transpose();
    EXPECT_NEAR(G.points_m[i].z(), 1.0, 1e-6);
  }
}

TEST(BoundaryTargets, ContourCentroidsAreEvenlySpacedGroupMeans) {
  // [Diss Fig. 5.5]: 36 groups of 11 consecutive contour pixels.
  Square s;
  const BoundaryContour G = extract_boundary(s.mask, s.depth, s.cam, 1);
  const BoundaryContour C = contour_centroids(G, 36);
  ASSERT_EQ(C.size(), 36u);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : C.px) mean += p / 36.0;
  constexpr double kTolPx = 1e-9;
  EXPECT_NEAR(mean.x(), 99.5, kTolPx);  // symmetric square: the centroids average to its centre
  EXPECT_NEAR(mean.y(), 99.5, kTolPx);
  for (const auto& p : C.px) EXPECT_LE(std::max(std::abs(p.x() - 99.5), std::abs(p.y() - 99.5)), 49.5 + kTolPx);
}

TEST(BoundaryTargets, PairsHoldBothSumsOfTheBoundaryTerm) {
  Square s;
  const BoundaryContour G = extract_boundary(s.mask, s.depth, s.cam, 10);
  // Four boundary vertices near the square's corners, slightly outside.
  Eigen::Matrix3Xd V(3, 4);
  const std::array<Eigen::Vector2d, 4> px = {{{45, 45}, {155, 45}, {155, 155}, {45, 155}}};
  for (int i = 0; i < 4; ++i) V.col(i) = s.cam.back_project(px[static_cast<std::size_t>(i)].x(), px[static_cast<std::size_t>(i)].y(), 1.0);
  const auto pairs = boundary_pairs(V, {0, 1, 2, 3}, G, s.cam);
  ASSERT_EQ(pairs.size(), 4 + G.size());  // |B| + |G| [Diss Eq. 5.15]
  // First sum: vertex 0's nearest boundary point is the square's top-left corner pixel (50, 50).
  const Eigen::Vector2d g0 = s.cam.project(pairs[0].target_m);
  EXPECT_NEAR(g0.x(), 50, 1e-6);
  EXPECT_NEAR(g0.y(), 50, 1e-6);
}

}  // namespace
}  // namespace clothsense::tracking
