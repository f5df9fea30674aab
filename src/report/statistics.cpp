#include "clothsense/report/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/report/report.hpp"

namespace clothsense::report {

namespace {
// Clusters grouped by category, in category order.
std::vector<std::vector<RateCluster>> by_category(const std::vector<RateCluster>& clusters) {
  std::map<int, std::vector<RateCluster>> groups;
  for (const RateCluster& c : clusters) {
    if (c.total < 0 || c.correct < 0 || c.correct > c.total)
      throw Error("bootstrap_rate_interval", "a cluster has correct = " + std::to_string(c.correct) +
                                                 " of total = " + std::to_string(c.total));
    if (c.total > 0) groups[c.category].push_back(c);
  }
  std::vector<std::vector<RateCluster>> out;
  for (auto& [category, group] : groups) out.push_back(std::move(group));
  return out;
}

void check_bootstrap(const char* where, int resamples, double level) {
  if (!(level > 0 && level < 1)) throw Error(where, "level must be in (0, 1), got " + std::to_string(level));
  if (resamples < 100) throw Error(where, "resamples must be >= 100, got " + std::to_string(resamples));
}

// Percentile interval of resampled estimates: the (1-level)/2 and (1+level)/2 quantiles, nearest-rank rule.
Interval percentile_interval(std::vector<double> values, double level) {
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  auto quantile = [&](double q) {
    return values[static_cast<std::size_t>(std::clamp(std::ceil(q * n) - 1.0, 0.0, n - 1.0))];
  };
  return {quantile((1 - level) / 2), quantile((1 + level) / 2)};
}
}  // namespace

double mean_category_rate(const std::vector<RateCluster>& clusters) {
  const auto groups = by_category(clusters);
  if (groups.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (const auto& g : groups) {
    double correct = 0, total = 0;
    for (const RateCluster& c : g) correct += c.correct, total += c.total;
    sum += correct / total;
  }
  return sum / static_cast<double>(groups.size());
}

Interval bootstrap_rate_interval(const std::vector<RateCluster>& clusters, std::uint64_t seed, int resamples,
                                 double level) {
  check_bootstrap("bootstrap_rate_interval", resamples, level);
  const auto groups = by_category(clusters);
  if (groups.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  core::Rng rng(seed);
  std::vector<double> rates(static_cast<std::size_t>(resamples));
  for (double& rate : rates) {
    double sum = 0;
    for (const auto& g : groups) {
      double correct = 0, total = 0;
      const int n = static_cast<int>(g.size());
      for (int i = 0; i < n; ++i) {
        const RateCluster& c = g[static_cast<std::size_t>(rng.uniform_int(0, n - 1))];
        correct += c.correct, total += c.total;
      }
      sum += correct / total;
    }
    rate = sum / static_cast<double>(groups.size());
  }
  return percentile_interval(std::move(rates), level);
}

Interval bootstrap_difference_interval(const std::vector<RateCluster>& a, const std::vector<RateCluster>& b,
                                       std::uint64_t seed, int resamples, double level) {
  const char* where = "bootstrap_difference_interval";
  check_bootstrap(where, resamples, level);
  if (a.size() != b.size()) throw Error(where, "the two methods have different numbers of clusters");
  std::map<int, std::vector<std::size_t>> groups;  // category -> clusters with decisions
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].category != b[i].category || a[i].total != b[i].total)
      throw Error(where, "cluster " + std::to_string(i) + " differs in category or total between the methods");
    for (const RateCluster* c : {&a[i], &b[i]})
      if (c->total < 0 || c->correct < 0 || c->correct > c->total)
        throw Error(where, "cluster " + std::to_string(i) + " has correct = " + std::to_string(c->correct) +
                               " of total = " + std::to_string(c->total));
    if (a[i].total > 0) groups[a[i].category].push_back(i);
  }
  if (groups.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  core::Rng rng(seed);
  std::vector<double> differences(static_cast<std::size_t>(resamples));
  for (double& difference : differences) {
    double sum = 0;
    for (const auto& [category, g] : groups) {
      double ca = 0, cb = 0, total = 0;
      const int n = static_cast<int>(g.size());
      for (int k = 0; k < n; ++k) {
        const std::size_t i = g[static_cast<std::size_t>(rng.uniform_int(0, n - 1))];
        ca += a[i].correct, cb += b[i].correct, total += a[i].total;
      }
      sum += (ca - cb) / total;
    }
    difference = sum / static_cast<double>(groups.size());
  }
  return percentile_interval(std::move(differences), level);
}

Interval bootstrap_ratio_interval(const std::vector<RatioCluster>& clusters, std::uint64_t seed, int resamples,
                                  double level) {
  check_bootstrap("bootstrap_ratio_interval", resamples, level);
  bool any = false;
  for (const RatioCluster& c : clusters) {
    if (!std::isfinite(c.numerator) || !std::isfinite(c.denominator) || c.numerator < 0 || c.denominator < 0)
      throw Error("bootstrap_ratio_interval", "a cluster has numerator " + std::to_string(c.numerator) +
                                                  ", denominator " + std::to_string(c.denominator));
    any = any || c.denominator > 0;
  }
  if (!any) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  core::Rng rng(seed);
  const int n = static_cast<int>(clusters.size());
  std::vector<double> ratios(static_cast<std::size_t>(resamples));
  for (double& ratio : ratios) {
    double num = 0, den = 0;
    for (int draw = 0; draw < 1000 && den <= 0; ++draw) {  // all-zero resamples are drawn again
      num = den = 0;
      for (int i = 0; i < n; ++i) {
        const RatioCluster& c = clusters[static_cast<std::size_t>(rng.uniform_int(0, n - 1))];
        num += c.numerator, den += c.denominator;
      }
    }
    ratio = den > 0 ? num / den : 0.0;
  }
  return percentile_interval(std::move(ratios), level);
}

std::vector<RateCluster> clusters_from_confusion(const Eigen::MatrixXd& counts) {
  std::vector<RateCluster> out;
  for (Eigen::Index r = 0; r < counts.rows(); ++r)
    for (Eigen::Index c = 0; c < counts.cols(); ++c) {
      const double v = counts(r, c);
      if (v < 0 || std::abs(v - std::round(v)) > 1e-9)
        throw Error("clusters_from_confusion", "counts must be whole numbers >= 0, got " + std::to_string(v));
      for (long k = 0; k < std::lround(v); ++k) out.push_back({static_cast<int>(r), r == c ? 1 : 0, 1});
    }
  return out;
}

Interval wilson_interval(int successes, int n, double z) {
  if (n <= 0 || successes < 0 || successes > n)
    throw Error("wilson_interval", std::to_string(successes) + " successes of " + std::to_string(n) + " trials");
  // Wilson (1927): (p + z²/2n ± z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n).
  const double p = static_cast<double>(successes) / n, z2 = z * z, nn = n;
  const double centre = p + z2 / (2 * nn), half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, (centre - half) / (1 + z2 / nn)), std::min(1.0, (centre + half) / (1 + z2 / nn))};
}

std::string percent_with_interval(double rate, const Interval& interval, int decimals) {
  if (std::isnan(rate)) return "—";
  return percent(rate, decimals) + " [" + fixed(100 * interval.low, decimals) + "–" + fixed(100 * interval.high, decimals) + "]";
}

}  // namespace clothsense::report
