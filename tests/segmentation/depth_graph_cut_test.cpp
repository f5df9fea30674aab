#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/segmentation/depth_graph_cut.hpp"
#include "clothsense/segmentation/max_flow.hpp"

namespace clothsense::segmentation {
namespace {

TEST(MaxFlow, TwoNodeChainCutsTheWeakestLink) {
  // source -3-> a -1-> b -5-> sink: the cut is the a->b link (capacity 1).
  MaxFlowGraph g(2, 1);
  g.add_nodes(2);
  g.add_terminal_weights(0, 3, 0);
  g.add_terminal_weights(1, 0, 5);
  g.add_edge(0, 1, 1, 0);
  EXPECT_DOUBLE_EQ(g.solve(), 1.0);
  EXPECT_TRUE(g.in_source_segment(0));
  EXPECT_FALSE(g.in_source_segment(1));
}

TEST(MaxFlow, RandomGraphFlowEqualsBruteForceMinCutSeed5) {
  // Brute-force oracle: enumerate all 2^n labelings of n = 8 nodes, cut capacity of each.
  core::Rng rng(5);
  const int n = 8;
  std::vector<double> src(n), snk(n);
  std::vector<std::vector<double>> cap(n, std::vector<double>(n, 0.0));
  MaxFlowGraph g(n, n * n);
  g.add_nodes(n);
  for (int i = 0; i < n; ++i) {
    src[i] = rng.uniform(0, 2);
    snk[i] = rng.uniform(0, 2);
    g.add_terminal_weights(i, src[i], snk[i]);
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (rng.bernoulli(0.4)) {
        cap[i][j] = rng.uniform(0, 1);
        cap[j][i] = rng.uniform(0, 1);
        g.add_edge(i, j, cap[i][j], cap[j][i]);
      }
  double best = 1e300;
  for (int mask = 0; mask < (1 << n); ++mask) {  // bit set = source side
    double c = 0;
    for (int i = 0; i < n; ++i) {
      const bool si = mask >> i & 1;
      c += si ? snk[i] : src[i];
      for (int j = 0; j < n; ++j)
        if (si && !(mask >> j & 1)) c += cap[i][j];
    }
    best = std::min(best, c);
  }
  constexpr double kTol = 1e-9;  // floating-point sums only
  EXPECT_NEAR(g.solve(), best, kTol);
}

// A near square (0.8 m) in front of a far wall (2.0 m); a skin-coloured patch on the square.
struct Scene {
  cv::Mat color, depth, skin;
  cv::Rect object{60, 40, 100, 80}, hand{60, 70, 25, 20};
};
Scene make_scene() {
  Scene s;
  s.color = cv::Mat(160, 220, CV_8UC3, cv::Scalar(90, 90, 90));
  s.depth = cv::Mat(160, 220, CV_32F, cv::Scalar(2.0f));
  s.color(s.object).setTo(cv::Scalar(200, 60, 40));
  s.depth(s.object).setTo(0.8f);
  s.skin = cv::Mat::zeros(160, 220, CV_8U);
  s.color(s.hand).setTo(cv::Scalar(120, 150, 220));
  s.skin(s.hand).setTo(255);
  return s;
}

TEST(DepthGraphCut, SeparatesADepthStepExactly) {
  Scene s = make_scene();
  DepthGraphCutOptions o;
  o.mu_d_m = 0.8;  // the object's depth
  const auto r = depth_graph_cut(s.color, s.depth, cv::Mat(), o);
  cv::Mat expected = cv::Mat::zeros(s.depth.size(), CV_8U);
  expected(s.object).setTo(255);
  EXPECT_EQ(cv::countNonZero(r.foreground != expected), 0);
}

TEST(DepthGraphCut, DropsSkinAndKeepsTheRest) {
  Scene s = make_scene();
  DepthGraphCutOptions o;
  o.mu_d_m = 0.8;
  const auto r = depth_graph_cut(s.color, s.depth, s.skin, o);
  cv::Mat expected = cv::Mat::zeros(s.depth.size(), CV_8U);
  expected(s.object).setTo(255);
  expected(s.hand).setTo(0);
  EXPECT_EQ(cv::countNonZero(r.foreground != expected), 0);
  EXPECT_EQ(r.foreground_pixels, s.object.area() - s.hand.area());
}

TEST(DepthGraphCut, ImageMeanMuWorksWhenTheBackgroundHasNoDepth) {
  // [Diss]'s mu_d = mean image depth: with no background readings it is the object's depth.
  Scene s = make_scene();
  s.depth.setTo(0.0f);
  s.depth(s.object).setTo(0.8f);
  DepthGraphCutOptions o;  // d_inf: the sensor's far limit (default)
  const auto r = depth_graph_cut(s.color, s.depth, cv::Mat(), o);
  EXPECT_NEAR(r.mu_d_m, 0.8, 1e-6);
  EXPECT_EQ(r.foreground_pixels, s.object.area());
}

TEST(DepthGraphCut, DownsampledGraphStaysCloseToFullResolution) {
  Scene s = make_scene();
  DepthGraphCutOptions o;
  o.mu_d_m = 0.8;
  o.downsample = 2;
  const auto r = depth_graph_cut(s.color, s.depth, cv::Mat(), o);
  cv::Mat expected = cv::Mat::zeros(s.depth.size(), CV_8U);
  expected(s.object).setTo(255);
  // Block boundaries are 2 px: at most a one-pixel band along the object's perimeter may differ.
  EXPECT_LE(cv::countNonZero(r.foreground != expected), 2 * (s.object.width + s.object.height));
}

TEST(DepthGraphCut, ARoiAroundTheObjectGivesTheFullImageCut) {
  Scene s = make_scene();
  DepthGraphCutOptions o;
  o.mu_d_m = 0.8;
  const auto full = depth_graph_cut(s.color, s.depth, s.skin, o);
  const auto roi = depth_graph_cut(s.color, s.depth, s.skin, o, cv::Rect(40, 20, 150, 130));
  EXPECT_EQ(cv::countNonZero(full.foreground != roi.foreground), 0);
  // A roi that misses the object finds nothing.
  EXPECT_EQ(depth_graph_cut(s.color, s.depth, s.skin, o, cv::Rect(170, 130, 40, 20)).foreground_pixels, 0);
}

TEST(DepthGraphCut, RejectsBadInput) {
  Scene s = make_scene();
  EXPECT_THROW(depth_graph_cut(s.color, cv::Mat(10, 10, CV_32F), cv::Mat()), Error);
  DepthGraphCutOptions o;
  o.neighbourhood = 6;
  EXPECT_THROW(depth_graph_cut(s.color, s.depth, cv::Mat(), o), Error);
}

}  // namespace
}  // namespace clothsense::segmentation
