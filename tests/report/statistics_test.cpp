#include "clothsense/report/statistics.hpp"

#include <gtest/gtest.h>

#include "clothsense/classification/lying_evaluation.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::report {
namespace {

TEST(Statistics, MeanCategoryRatePoolsClustersWithinACategoryAndAveragesCategories) {
  // Category 0: 3 of 4 and 1 of 2 -> 4/6; category 1: 1 of 1 -> 1. Mean (2/3 + 1) / 2.
  const std::vector<RateCluster> c = {{0, 3, 4}, {0, 1, 2}, {1, 1, 1}, {2, 0, 0}};
  EXPECT_NEAR(mean_category_rate(c), (4.0 / 6.0 + 1.0) / 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(mean_category_rate({})));
}

TEST(Statistics, ClustersFromConfusionReproduceTheMeanTpr) {
  Eigen::MatrixXd counts(3, 3);
  counts << 4, 1, 0, 2, 2, 1, 0, 0, 3;
  const auto clusters = clusters_from_confusion(counts);
  EXPECT_EQ(clusters.size(), 13u);
  EXPECT_NEAR(mean_category_rate(clusters), classification::mean_tpr(counts), 1e-12);
  counts(0, 1) = 0.5;
  EXPECT_THROW(clusters_from_confusion(counts), Error);
}

TEST(Statistics, BootstrapIntervalIsDegenerateWhenEveryClusterAgrees) {
  const std::vector<RateCluster> c(10, RateCluster{0, 2, 4});
  const Interval i = bootstrap_rate_interval(c, 1);
  EXPECT_DOUBLE_EQ(i.low, 0.5);
  EXPECT_DOUBLE_EQ(i.high, 0.5);
}

TEST(Statistics, BootstrapIntervalIsDeterministicContainsTheRateAndNarrowsWithMoreClusters_Seed3) {
  std::vector<RateCluster> small, large;
  for (int k = 0; k < 10; ++k) small.push_back({k % 2, k % 3 == 0 ? 0 : 1, 1});
  for (int k = 0; k < 160; ++k) large.push_back({k % 2, k % 3 == 0 ? 0 : 1, 1});
  const Interval a = bootstrap_rate_interval(small, 3), b = bootstrap_rate_interval(small, 3);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  const double r = mean_category_rate(small);
  EXPECT_LE(a.low, r);
  EXPECT_GE(a.high, r);
  const Interval w = bootstrap_rate_interval(large, 3);
  EXPECT_LT(w.high - w.low, 0.5 * (a.high - a.low));  // width shrinks like 1/sqrt(n): 16x clusters -> ~1/4
}

TEST(Statistics, BootstrapIntervalCoversTheTrueRateAboutNineteenTimesInTwenty_Seed11) {
  // Oracle: clusters drawn with a known rate 0.7 in two categories of 40 articles each.
  core::Rng rng(11);
  int covered = 0;
  const int experiments = 200;
  for (int e = 0; e < experiments; ++e) {
    std::vector<RateCluster> c;
    for (int k = 0; k < 80; ++k) c.push_back({k % 2, rng.bernoulli(0.7) ? 1 : 0, 1});
    const Interval i = bootstrap_rate_interval(c, 100 + static_cast<std::uint64_t>(e), 500);
    covered += i.low <= 0.7 && 0.7 <= i.high;
  }
  // Nominal 95 %; the percentile bootstrap runs a little under on 40 clusters per category.
  EXPECT_GE(covered, static_cast<int>(0.88 * experiments));
  EXPECT_LE(covered, static_cast<int>(0.99 * experiments));
}

TEST(Statistics, RatioBootstrapIsDegenerateWhenEveryClusterHasTheSameRatio) {
  // Clusters of different sizes, each with squared errors 2.5 px² per vertex: every resample gives 2.5.
  const std::vector<RatioCluster> c = {{25, 10}, {50, 20}, {5, 2}, {0, 0}};
  const Interval i = bootstrap_ratio_interval(c, 1);
  EXPECT_DOUBLE_EQ(i.low, 2.5);
  EXPECT_DOUBLE_EQ(i.high, 2.5);
  const Interval none = bootstrap_ratio_interval({{0, 0}}, 1);
  EXPECT_TRUE(std::isnan(none.low) && std::isnan(none.high));
}

TEST(Statistics, RatioBootstrapCoversTheTrueRatioAboutNineteenTimesInTwenty_Seed13) {
  // Oracle: 30 clusters (articles) of 50-150 vertices each, per-vertex squared error exponential with mean 4.
  core::Rng rng(13);
  int covered = 0;
  const int experiments = 200;
  for (int e = 0; e < experiments; ++e) {
    std::vector<RatioCluster> c;
    for (int k = 0; k < 30; ++k) {
      const int n = rng.uniform_int(50, 150);
      double se = 0;
      for (int v = 0; v < n; ++v) se += -4.0 * std::log(1.0 - rng.uniform(0.0, 1.0));
      c.push_back({se, static_cast<double>(n)});
    }
    const Interval i = bootstrap_ratio_interval(c, 200 + static_cast<std::uint64_t>(e), 500);
    covered += i.low <= 4.0 && 4.0 <= i.high;
  }
  EXPECT_GE(covered, static_cast<int>(0.88 * experiments));
  EXPECT_LE(covered, static_cast<int>(0.99 * experiments));
  EXPECT_THROW(bootstrap_ratio_interval({{-1, 2}}, 1), Error);
  EXPECT_THROW(bootstrap_ratio_interval({{1, 2}}, 1, 10), Error);
}

TEST(Statistics, WilsonIntervalMatchesTheClosedForm) {
  const Interval half = wilson_interval(5, 10);  // (0.2366, 0.7634) by hand
  EXPECT_NEAR(half.low, 0.23659, 1e-4);
  EXPECT_NEAR(half.high, 0.76341, 1e-4);
  const Interval none = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.27753, 1e-4);
  EXPECT_THROW(wilson_interval(3, 0), Error);
  EXPECT_THROW(wilson_interval(4, 3), Error);
}

// Paired: a method against itself differs by exactly 0 in every resample; one right on every article where the other
// is right on half gives an interval above 0 that holds the true difference, 0.5; misaligned lists are errors.
TEST(Statistics, DifferenceIntervalIsZeroForAMethodAgainstItselfAndExcludesZeroForADominatingOne) {
  std::vector<RateCluster> a, b;
  for (int i = 0; i < 40; ++i) {
    a.push_back({i % 2, 1, 1});
    b.push_back({i % 2, (i / 2) % 2, 1});
  }
  const Interval same = bootstrap_difference_interval(b, b, 1);
  EXPECT_EQ(same.low, 0.0);
  EXPECT_EQ(same.high, 0.0);
  const Interval d = bootstrap_difference_interval(a, b, 2);
  EXPECT_GT(d.low, 0.0);
  EXPECT_LE(d.low, 0.5);
  EXPECT_GE(d.high, 0.5);
  const Interval r = bootstrap_difference_interval(b, a, 2);
  EXPECT_LT(r.high, 0.0);
  EXPECT_THROW(bootstrap_difference_interval(a, {b.begin(), b.end() - 1}, 1), Error);
  std::vector<RateCluster> other = b;
  other[3].category = 5;
  EXPECT_THROW(bootstrap_difference_interval(a, other, 1), Error);
}

TEST(Statistics, BadArgumentsAreErrors) {
  EXPECT_THROW(bootstrap_rate_interval({{0, 3, 2}}, 1), Error);
  EXPECT_THROW(bootstrap_rate_interval({{0, 1, 2}}, 1, 10), Error);
  EXPECT_THROW(bootstrap_rate_interval({{0, 1, 2}}, 1, 1000, 1.5), Error);
  EXPECT_EQ(percent_with_interval(0.5, {0.25, 0.75}), "50.0% [25.0–75.0]");
}

}  // namespace
}  // namespace clothsense::report
