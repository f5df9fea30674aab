#include "clothsense/features/hausdorff_distance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::features {
namespace {

// The precise distance transform computes exact squared distances and one float square root.
constexpr double kFloatTol = 1e-4;  // [px] float32 rounding of sqrt(integer) at distances below ~1000 px

EdgePoints ring_points(cv::Point centre, int radius) {
  cv::Mat m = cv::Mat::zeros(200, 300, CV_8UC1);
  cv::circle(m, centre, radius, cv::Scalar(255), 1);
  return edge_points(m);
}

TEST(HausdorffDistance, IdenticalSetsAreZero) {
  const EdgePoints a = ring_points({150, 100}, 40);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(hausdorff_distance(a, a), 0.0);
  EXPECT_EQ(hausdorff_distance_brute_force(a, a), 0.0);
}

TEST(HausdorffDistance, ShiftedSetIsShiftAway) {
  const EdgePoints a = ring_points({120, 100}, 40);
  for (int k : {1, 3, 7, 25}) {
    EdgePoints b = a;
    for (cv::Point& p : b) p.x += k;
    EXPECT_NEAR(hausdorff_distance(a, b), k, kFloatTol) << "shift " << k;
    EdgePoints c = a;
    for (cv::Point& p : c) p.y -= k;  // any direction, coordinates may go outside the image
    EXPECT_NEAR(hausdorff_distance(a, c), k, kFloatTol) << "shift " << k;
  }
}

TEST(HausdorffDistance, KnownAsymmetricCase) {
  // A = {(0,0)}, B = {(0,0), (30,40)}: h(A,B) = 0, h(B,A) = 50, H = 50.
  const EdgePoints a = {{0, 0}};
  const EdgePoints b = {{0, 0}, {30, 40}};
  EXPECT_NEAR(hausdorff_distance(a, b), 50.0, kFloatTol);
  const cv::Rect w = bounding_box(b);
  EXPECT_NEAR(directed_hausdorff(a, distance_map(b, w), w.tl()), 0.0, kFloatTol);
  EXPECT_NEAR(directed_hausdorff(b, distance_map(a, w), w.tl()), 50.0, kFloatTol);
}

TEST(HausdorffDistance, EmptySets) {
  const EdgePoints a = {{3, 4}};
  EXPECT_EQ(hausdorff_distance({}, {}), 0.0);
  EXPECT_EQ(hausdorff_distance(a, {}), kInfiniteDistance);
  EXPECT_EQ(hausdorff_distance({}, a), kInfiniteDistance);
  EXPECT_THROW(distance_map({}, cv::Rect(0, 0, 5, 5)), Error);
  EXPECT_THROW(directed_hausdorff({{9, 9}}, distance_map(a, cv::Rect(0, 0, 5, 5))), Error);
}

TEST(HausdorffDistance, DistanceTransformEqualsBruteForceOnRandomSetsSeed11) {
  core::Rng rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const int na = rng.uniform_int(1, 60), nb = rng.uniform_int(1, 60);
    const int w = rng.uniform_int(5, 400), h = rng.uniform_int(5, 300);
    EdgePoints a, b;
    for (int i = 0; i < na; ++i) a.emplace_back(rng.uniform_int(0, w), rng.uniform_int(0, h));
    for (int i = 0; i < nb; ++i) b.emplace_back(rng.uniform_int(-50, w), rng.uniform_int(0, h + 50));
    EXPECT_NEAR(hausdorff_distance(a, b), hausdorff_distance_brute_force(a, b), kFloatTol) << "trial " << trial;
  }
}

TEST(HausdorffDistance, DistanceMapEqualsBruteForceEverywhereSeed5) {
  core::Rng rng(5);
  EdgePoints pts;
  for (int i = 0; i < 25; ++i) pts.emplace_back(rng.uniform_int(10, 70), rng.uniform_int(10, 50));
  const cv::Rect window(5, 5, 80, 60);
  const cv::Mat d = distance_map(pts, window);
  for (int y = 0; y < window.height; ++y)
    for (int x = 0; x < window.width; ++x) {
      double best = 1e9;  // min over the points of the distance to pixel (x, y) of the window
      for (const cv::Point& q : pts) best = std::min(best, std::hypot(q.x - (x + window.x), q.y - (y + window.y)));
      ASSERT_NEAR(d.at<float>(y, x), best, kFloatTol) << x << "," << y;
    }
}

}  // namespace
}  // namespace clothsense::features
