#pragma once
/// \file statistics.hpp
/// Uncertainty of the rates the experiments report. [Diss] gives point estimates only; on our small
/// simulated test sets a rate of 60 % from 12 articles says little without its interval.
///
/// The unit of resampling is the cluster of correlated outcomes — an article (all its views, all its
/// instances) or a pile or an episode — never a single view: views of one article are not independent,
/// and treating them as such gives intervals that are too narrow.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace clothsense::report {

/// The outcomes of one cluster (e.g. one article): `correct` of its `total` decisions were right.
struct RateCluster {
  int category = 0;  ///< stratum; the rate is the mean over categories of each category's rate
  int correct = 0;
  int total = 0;
};

struct Interval {
  double low = 0;
  double high = 0;
};

/// The rate [Diss] reports, "average TPR": the mean over categories (with any decision) of
/// Σ correct / Σ total within the category. NaN without any decision.
double mean_category_rate(const std::vector<RateCluster>& clusters);

/// Percentile interval of mean_category_rate by a stratified cluster bootstrap: each resample draws,
/// within every category, as many clusters as it has, with replacement. Deterministic for a seed.
/// `level` in (0, 1), `resamples` >= 100; throws clothsense::Error otherwise.
Interval bootstrap_rate_interval(const std::vector<RateCluster>& clusters, std::uint64_t seed, int resamples = 2000,
                                 double level = 0.95);

/// Two methods scored on the same clusters (`a[i]` and `b[i]` the same article: same category and total): the
/// percentile interval of mean_category_rate(a) - mean_category_rate(b) by the stratified cluster bootstrap,
/// drawing the clusters of both together (paired), so the spread of the articles' difficulty cancels. An interval
/// that excludes 0 says one method is better on such clusters. Throws clothsense::Error when the two lists are
/// not aligned, and as bootstrap_rate_interval.
Interval bootstrap_difference_interval(const std::vector<RateCluster>& a, const std::vector<RateCluster>& b,
                                       std::uint64_t seed, int resamples = 2000, double level = 0.95);

/// The sums one cluster (e.g. one article's frames) adds to a ratio estimate such as a mean squared error
/// Σ numerator / Σ denominator (squared errors over vertex counts).
struct RatioCluster {
  double numerator = 0;
  double denominator = 0;  ///< >= 0; clusters with 0 take part in the resampling but add nothing
};

/// Percentile interval of Σ numerator / Σ denominator by a cluster bootstrap (each resample draws as many
/// clusters as there are, with replacement; a resample whose denominators sum to 0 is drawn again, up to a
/// bound). NaN bounds without any cluster of positive denominator. Deterministic for a seed; `level` in (0, 1),
/// `resamples` >= 100; throws clothsense::Error otherwise or on a negative or non-finite sum.
Interval bootstrap_ratio_interval(const std::vector<RatioCluster>& clusters, std::uint64_t seed, int resamples = 2000,
                                  double level = 0.95);

/// One cluster per counted item of a confusion matrix (row = true category, counts of items; each item
/// its own cluster): what the interval needs when items were tested once each.
std::vector<RateCluster> clusters_from_confusion(const Eigen::MatrixXd& counts);

/// Wilson score interval of a proportion `successes` / `n` (n > 0) at 95 % — for outcomes that are
/// independent by construction (one per pile, one per episode).
Interval wilson_interval(int successes, int n, double z = 1.959964);

/// "62.8% [55.1–70.2]": a rate with its interval, in percent with `decimals` digits.
std::string percent_with_interval(double rate, const Interval& interval, int decimals = 1);

}  // namespace clothsense::report
