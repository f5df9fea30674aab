#include "clothsense/classification/hanging_protocols.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {

namespace {

int category_index(const std::vector<std::string>& categories, const std::string& c) {
  const auto it = std::find(categories.begin(), categories.end(), c);
  if (it == categories.end()) throw Error("hanging protocol", "category \"" + c + "\" is not in the category list");
  return static_cast<int>(it - categories.begin());
}

HangingRates rates_of(const std::vector<std::pair<int, int>>& true_predicted, const std::vector<std::string>& categories) {
  HangingRates r;
  r.categories = categories;
  const std::size_t k = categories.size();
  r.confusion.assign(k, std::vector<int>(k, 0));
  r.queries.assign(k, 0);
  std::vector<int> correct(k, 0);
  for (const auto& [t, p] : true_predicted) {
    ++r.queries[static_cast<std::size_t>(t)];
    if (p >= 0) ++r.confusion[static_cast<std::size_t>(t)][static_cast<std::size_t>(p)];
    if (p == t) ++correct[static_cast<std::size_t>(t)];
  }
  double sum = 0;
  int counted = 0;
  for (std::size_t c = 0; c < k; ++c) {
    if (r.queries[c] == 0) {
      r.rate.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    r.rate.push_back(static_cast<double>(correct[c]) / r.queries[c]);
    sum += r.rate.back();
    ++counted;
  }
  r.mean = counted > 0 ? sum / counted : std::numeric_limits<double>::quiet_NaN();
  return r;
}

}  // namespace

HangingRates hanging_rates(const std::vector<std::pair<int, int>>& true_predicted,
                           const std::vector<std::string>& categories) {
  return rates_of(true_predicted, categories);
}

namespace {

void check_scores(const std::vector<double>& scores, std::size_t n) {
  if (scores.size() != n * n)
    throw Error("hanging protocol", "score matrix has " + std::to_string(scores.size()) + " entries, expected " +
                                        std::to_string(n) + "²");
}

}  // namespace

HangingProtocolResult image_nearest_neighbour(const std::vector<double>& scores, const std::vector<HangingViewLabel>& labels,
                                              const std::vector<int>& queries, const std::vector<int>& candidates,
                                              bool exclude_same_article, const std::vector<std::string>& categories) {
  const std::size_t n = labels.size();
  check_scores(scores, n);
  HangingProtocolResult out;
  std::vector<std::pair<int, int>> tp;
  for (int q : queries) {
    HangingDecision d;
    d.query = q;
    d.score = std::numeric_limits<double>::infinity();
    const HangingViewLabel& lq = labels.at(static_cast<std::size_t>(q));
    for (int c : candidates) {
      if (c == q) continue;  // never the query itself
      const HangingViewLabel& lc = labels.at(static_cast<std::size_t>(c));
      if (exclude_same_article && lc.article == lq.article) continue;
      const double s = scores[static_cast<std::size_t>(q) * n + static_cast<std::size_t>(c)];
      if (d.match < 0 || s < d.score || (s == d.score && c < d.match)) d.match = c, d.score = s;  // 1-NN
    }
    const int truth = category_index(categories, lq.category);
    const int predicted = d.match < 0 ? -1 : category_index(categories, labels[static_cast<std::size_t>(d.match)].category);
    d.correct = predicted == truth;
    tp.emplace_back(truth, predicted);
    out.decisions.push_back(d);
  }
  out.rates = rates_of(tp, categories);
  return out;
}

double article_distance(const std::vector<double>& scores, int n, const std::vector<int>& query_views,
                        const std::vector<int>& dataset_views) {
  // [Diss §3.5.1]  D(A_Q, A_D) = Σ_{q ∈ A_Q} min_{d ∈ A_D} Φ(q, d)
  double sum = 0;
  for (int q : query_views) {
    double best = std::numeric_limits<double>::infinity();
    for (int d : dataset_views)
      best = std::min(best, scores[static_cast<std::size_t>(q) * static_cast<std::size_t>(n) + static_cast<std::size_t>(d)]);
    sum += best;
  }
  return sum;
}

HangingProtocolResult article_nearest_neighbour(const std::vector<double>& scores, const std::vector<HangingViewLabel>& labels,
                                                const std::vector<std::vector<int>>& query_articles,
                                                const std::vector<int>& candidate_views,
                                                const std::vector<std::string>& categories) {
  const std::size_t n = labels.size();
  check_scores(scores, n);
  std::map<int, std::vector<int>> candidates;  // article id → its candidate views
  for (int v : candidate_views) candidates[labels.at(static_cast<std::size_t>(v)).article].push_back(v);
  HangingProtocolResult out;
  std::vector<std::pair<int, int>> tp;
  for (const std::vector<int>& views : query_articles) {
    if (views.empty()) throw Error("article_nearest_neighbour", "a query article has no views");
    const HangingViewLabel& lq = labels.at(static_cast<std::size_t>(views.front()));
    HangingDecision d;
    d.query = lq.article;
    d.score = std::numeric_limits<double>::infinity();
    std::string match_category;
    for (const auto& [article, cviews] : candidates) {
      if (article == lq.article) continue;  // never the query article itself
      const double dist = article_distance(scores, static_cast<int>(n), views, cviews);
      if (d.match < 0 || dist < d.score) {
        d.match = article, d.score = dist;
        match_category = labels[static_cast<std::size_t>(cviews.front())].category;
      }
    }
    const int truth = category_index(categories, lq.category);
    const int predicted = d.match < 0 ? -1 : category_index(categories, match_category);
    d.correct = predicted == truth;
    tp.emplace_back(truth, predicted);
    out.decisions.push_back(d);
  }
  out.rates = rates_of(tp, categories);
  return out;
}

std::vector<std::vector<int>> views_by_article(const std::vector<HangingViewLabel>& labels) {
  std::map<int, std::vector<int>> by;
  for (std::size_t i = 0; i < labels.size(); ++i) by[labels[i].article].push_back(static_cast<int>(i));
  std::vector<std::vector<int>> out;
  for (auto& [a, v] : by) out.push_back(std::move(v));
  return out;
}

std::vector<int> choose_training_articles(const std::vector<HangingViewLabel>& labels, int train_per_category,
                                          std::uint64_t seed) {
  std::map<std::string, std::set<int>> articles;
  for (const HangingViewLabel& l : labels) articles[l.category].insert(l.article);
  core::Rng rng(seed);
  std::vector<int> train;
  for (auto& [category, ids] : articles) {  // std::map: categories in a fixed (name) order
    if (static_cast<int>(ids.size()) <= train_per_category)
      throw Error("choose_training_articles", "category " + category + " has " + std::to_string(ids.size()) +
                                                  " articles; need more than " + std::to_string(train_per_category));
    std::vector<int> v(ids.begin(), ids.end());
    rng.shuffle(v);
    train.insert(train.end(), v.begin(), v.begin() + train_per_category);
  }
  std::sort(train.begin(), train.end());
  return train;
}

std::vector<std::string> hanging_categories(const std::vector<HangingViewLabel>& labels) {
  std::set<std::string> present;
  for (const HangingViewLabel& l : labels) present.insert(l.category);
  std::vector<std::string> out;
  for (core::Category c : core::all_categories())
    if (present.erase(core::category_name(c))) out.push_back(core::category_name(c));
  for (const std::string& s : present) out.push_back(s);  // names outside the vocabulary, if any, last
  return out;
}

}  // namespace clothsense::classification
