// clothsense experiment hanging: [Diss §3.5, §3.5.1, Figs. 3.21–3.24] with an article-disjoint
// version of the leave-one-out protocol and the accuracy-against-views curve.

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/classification/hanging_match.hpp"
#include "clothsense/classification/hanging_protocols.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/experiments/hanging.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/statistics.hpp"
#include "clothsense/simulation/datasets.hpp"

namespace clothsense::experiments {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace cls = clothsense::classification;
using nlohmann::json;

namespace {

// [Diss §3.5.1]: "For Combo A, the average classification rate using a single image is 62.83 %,
// while the average classification rate using all 20 images is 100 %."
constexpr double kDissComboASingleView = 0.6283;
constexpr double kDissComboAMultiView = 1.0;
// Beyond [Diss]: the training set's base seed is core::derive_seed(seed, this), so none of its articles is one of
// the protocol's.
constexpr std::uint64_t kTrainingSetSeedTag = 0x7472'61696e;  // "train"

std::string pretty_category(const std::string& name) {
  // Short enough for the charts' x ticks.
  if (name == "short_sleeve_shirt") return "S/S shirt";
  if (name == "long_sleeve_shirt") return "L/S shirt";
  std::string s = name;
  std::replace(s.begin(), s.end(), '_', ' ');
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

json rates_json(const cls::HangingRates& r) {
  json j = json::object();
  for (std::size_t c = 0; c < r.categories.size(); ++c) j[r.categories[c]] = r.rate[c];
  j["mean"] = r.mean;
  return j;
}

struct ProtocolTable {
  std::string key, title;
  std::map<std::string, cls::HangingRates> by_test;  // test key → rates
};

std::string protocol_markdown(const ProtocolTable& p, const std::vector<std::string>& categories) {
  std::vector<std::string> header = {"Test"};
  for (const auto& c : categories) header.push_back(pretty_category(c));
  header.push_back("Mean");
  std::vector<std::vector<std::string>> rows;
  for (const cls::HangingTest& t : cls::hanging_tests()) {
    const cls::HangingRates& r = p.by_test.at(t.key());
    std::vector<std::string> row = {t.name};
    for (double v : r.rate) row.push_back(percent(v));
    row.push_back(percent(r.mean));
    rows.push_back(row);
  }
  return "### " + p.title + "\n\n" + markdown_table(header, rows);
}

cv::Mat protocol_chart(const ProtocolTable& p, const std::vector<std::string>& categories, const std::string& title) {
  BarChart chart;
  chart.title = title;
  chart.y_label = "classification rate";
  for (const auto& c : categories) chart.groups.push_back(pretty_category(c));
  chart.groups.push_back("Mean");
  for (const cls::HangingTest& t : cls::hanging_tests()) {
    chart.series.push_back(t.name);
    const cls::HangingRates& r = p.by_test.at(t.key());
    std::vector<double> v;
    for (double x : r.rate) v.push_back(std::isnan(x) ? 0.0 : x);
    v.push_back(r.mean);
    chart.values.push_back(v);
  }
  chart.y_max = 1.0;
  return draw_bar_chart(chart);
}

std::vector<std::vector<double>> row_normalised(const std::vector<std::vector<int>>& confusion) {
  std::vector<std::vector<double>> out;
  for (const auto& row : confusion) {
    double total = 0;
    for (int v : row) total += v;
    std::vector<double> r;
    for (int v : row) r.push_back(total > 0 ? v / total : 0.0);
    out.push_back(r);
  }
  return out;
}

// Everything one variant of the features gives: the four protocols for the eight tests, the views
// curve of the combination tests, the split and normalisers.
struct Evaluation {
  std::vector<std::string> categories;
  std::vector<std::vector<int>> articles;
  std::size_t views_per_article = 0;
  ProtocolTable loo{"image_loo", "(a) Image leave-one-out, as [Diss] (Fig. 3.21)", {}};
  ProtocolTable tt{"train_test", "(b) Train and test (Fig. 3.22)", {}};
  ProtocolTable mv{"multi_view", "(c) Multi-view: article against article, all views (Fig. 3.23)", {}};
  ProtocolTable ad{"article_disjoint_loo", "(d) Article-disjoint leave-one-out (ours)", {}};
  cls::HangingProtocolResult combo_a_loo, combo_a_disjoint, combo_a_multi_view;
  // The same for the test of the defaults (HangingClassifierOptions{}.test; [Diss]'s preset is Combo A).
  cls::HangingProtocolResult default_loo, default_disjoint, default_multi_view;
  cls::HangingProtocolResult binary_edges_disjoint, binary_edges_multi_view;  // the 1-NN defaults before shape_svm
  std::shared_ptr<const cls::HangingPairDistances> pairs;  // f_i of every pair of views
  std::vector<int> view_counts;
  int repeats = 0;
  std::map<std::string, std::vector<double>> curves;
  cls::HangingFeatureVector m_all{}, m_train{};
  int train_per_category = 0;
  std::vector<int> train_articles, train, test;
  int same_article_matches = 0;  // Combo A, protocol (a)
};

// The decisions of a protocol as one cluster per query article (its views are not independent), for
// the bootstrap interval of the mean rate. `article_queries`: decision.query is an article id, else a view.
std::vector<RateCluster> article_clusters(const cls::HangingProtocolResult& r, const cls::HangingDataset& data,
                                          const std::vector<std::string>& categories, bool article_queries) {
  std::map<int, RateCluster> by_article;
  std::map<int, int> category_of_article;
  for (const auto& l : data.labels)
    category_of_article[l.article] =
        static_cast<int>(std::find(categories.begin(), categories.end(), l.category) - categories.begin());
  for (const cls::HangingDecision& d : r.decisions) {
    const int article = article_queries ? d.query : data.labels[static_cast<std::size_t>(d.query)].article;
    RateCluster& c = by_article[article];
    c.category = category_of_article.at(article);
    c.correct += d.correct ? 1 : 0;
    ++c.total;
  }
  std::vector<RateCluster> out;
  for (const auto& [article, c] : by_article) out.push_back(c);
  return out;
}

constexpr double kPercentile = 0.95;  // [Diss §3.3.1] m_i = 95th percentile of f_i

// The tests of `classify hanging train` with --preset diss and without.
std::string test_key(const std::string& test) {
  return cls::is_hanging_shape_method(test) ? test : cls::hanging_test(test).key();
}
std::string diss_test() { return test_key(cls::HangingClassifierOptions::diss().test); }
std::string default_test() { return test_key(cls::HangingClassifierOptions{}.test); }

Evaluation evaluate(const cls::HangingDataset& data, const ExperimentContext& ctx, Report& report,
                    const std::string& tag) {
  Evaluation ev;
  const int n = static_cast<int>(data.size());
  ev.categories = cls::hanging_categories(data.labels);
  ev.articles = cls::views_by_article(data.labels);
  const auto& categories = ev.categories;
  const auto& articles = ev.articles;
  std::map<std::string, int> articles_per_category;
  for (const auto& a : articles) ++articles_per_category[data.labels[static_cast<std::size_t>(a.front())].category];
  int min_articles = 1 << 30;
  for (const auto& [c, k] : articles_per_category) min_articles = std::min(min_articles, k);
  if (min_articles < 2)
    throw Error("experiment hanging", "every category needs at least two articles (train and test)");
  ev.views_per_article = articles.front().size();
  for (const auto& a : articles) ev.views_per_article = std::min(ev.views_per_article, a.size());

  auto t0 = std::chrono::steady_clock::now();
  ev.pairs = std::make_shared<const cls::HangingPairDistances>(cls::hanging_pair_distances(data.features, ctx.progress));
  const cls::HangingPairDistances& pairs = *ev.pairs;
  report.add_timing("pair_distances" + tag, seconds_since(t0));
  t0 = std::chrono::steady_clock::now();

  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  ev.m_all = cls::hanging_normalisers(pairs, all, kPercentile);

  // [Diss §3.5] "three articles of clothing from each category are selected for the training set and
  // the remaining two articles are used for the test set" (3 of 5; the same share in the quick set).
  ev.train_per_category = std::clamp(static_cast<int>(std::lround(0.6 * min_articles)), 1, min_articles - 1);
  ev.train_articles = cls::choose_training_articles(data.labels, ev.train_per_category, core::derive_seed(ctx.seed, 1));
  for (int i : all)
    (std::binary_search(ev.train_articles.begin(), ev.train_articles.end(),
                        data.labels[static_cast<std::size_t>(i)].article)
         ? ev.train
         : ev.test)
        .push_back(i);
  // m_i from the training pairs only: the test views are unseen.
  ev.m_train = cls::hanging_normalisers(pairs, ev.train, kPercentile);

  std::map<std::string, std::vector<double>> score_matrices;
  for (const cls::HangingTest& t : cls::hanging_tests()) {
    const std::vector<double> s = cls::hanging_score_matrix(pairs, t.weights, ev.m_all);
    const std::vector<double> s_train = cls::hanging_score_matrix(pairs, t.weights, ev.m_train);
    auto a = cls::image_nearest_neighbour(s, data.labels, all, all, /*exclude_same_article=*/false, categories);
    auto b = cls::image_nearest_neighbour(s_train, data.labels, ev.test, ev.train, false, categories);
    auto c = cls::article_nearest_neighbour(s, data.labels, articles, all, categories);
    auto d = cls::image_nearest_neighbour(s, data.labels, all, all, /*exclude_same_article=*/true, categories);
    ev.loo.by_test[t.key()] = a.rates;
    ev.tt.by_test[t.key()] = b.rates;
    ev.mv.by_test[t.key()] = c.rates;
    ev.ad.by_test[t.key()] = d.rates;
    if (t.key() == "combo_a") ev.combo_a_loo = a, ev.combo_a_disjoint = d, ev.combo_a_multi_view = c;
    if (t.key() == default_test()) ev.default_loo = a, ev.default_disjoint = d, ev.default_multi_view = c;
    if (t.key() == "binary_edges") ev.binary_edges_disjoint = d, ev.binary_edges_multi_view = c;
    score_matrices[t.key()] = s;
  }
  for (const auto& dec : ev.combo_a_loo.decisions)
    ev.same_article_matches += data.labels[static_cast<std::size_t>(dec.match)].article ==
                               data.labels[static_cast<std::size_t>(dec.query)].article;
  report.add_timing("protocols" + tag, seconds_since(t0));

  // Accuracy against the number of query views (not in [Diss]): each article queried with k of its
  // views (random subsets, `repeats` per article and k) against all views of every other article.
  t0 = std::chrono::steady_clock::now();
  const int vpa = static_cast<int>(ev.views_per_article);
  ev.view_counts = {1};
  for (int k = 2; k <= vpa; k += 2) ev.view_counts.push_back(k);
  if (ev.view_counts.back() != vpa) ev.view_counts.push_back(vpa);
  ev.repeats = ctx.quick ? 10 : 20;
  for (const std::string key : {"combo_a", "combo_b", "combo_c", "combo_d"}) {
    const std::vector<double>& s = score_matrices.at(key);
    core::Rng rng(core::derive_seed(ctx.seed, 2));
    for (int k : ev.view_counts) {
      std::vector<std::vector<int>> queries;
      const int reps = k == vpa ? 1 : ev.repeats;
      for (int r = 0; r < reps; ++r)
        for (const auto& views : articles) {
          std::vector<int> v = views;
          rng.shuffle(v);
          v.resize(static_cast<std::size_t>(k));
          queries.push_back(v);
        }
      ev.curves[key].push_back(cls::article_nearest_neighbour(s, data.labels, queries, all, categories).rates.mean);
    }
  }
  report.add_timing("views_curve" + tag, seconds_since(t0));
  return ev;
}

// Beyond [Diss]: the learned method (test shape_svm) scored article-disjoint. It learns from its
// references, so every article is held out in turn: leave one article out, train on the other
// articles' views, classify the held-out article's views one by one (protocol (d)) and together (sum
// of log probabilities: protocol (c), and the views curve with random subsets).
struct ShapeEvaluation {
  cls::HangingProtocolResult single_view, multi_view, five_views;
  std::vector<int> view_counts;
  std::vector<double> curve;
  double train_s = 0;  // mean training time of one fold
  int folds = 0;
};

// Scores the shape SVM from each view's per-category log-scores (log_p[v][c], larger = likelier): one view at a
// time (protocol (d)), all of an article's views fused by summing (protocol (c)), and random subsets of an
// article's views (the views curve; 5 views for "within 5 views").
void score_fused_views(const std::vector<std::vector<double>>& log_p, const cls::HangingDataset& data,
                       const Evaluation& ev, std::uint64_t seed, ShapeEvaluation& out) {
  const auto& categories = ev.categories;
  const std::size_t n = data.size(), k = categories.size();
  auto index_of = [&](const std::string& c) {
    return static_cast<int>(std::find(categories.begin(), categories.end(), c) - categories.begin());
  };
  // Fused decision over a set of views: the category with the largest Σ log P.
  auto decide = [&](const std::vector<int>& views) {
    std::vector<double> sum(k, 0.0);
    for (int v : views)
      for (std::size_t c = 0; c < k; ++c) sum[c] += log_p[static_cast<std::size_t>(v)][c];
    return static_cast<int>(std::max_element(sum.begin(), sum.end()) - sum.begin());
  };
  auto result_of = [&](const std::vector<std::vector<int>>& queries, bool article_queries) {
    cls::HangingProtocolResult r;
    std::vector<std::pair<int, int>> tp;
    for (const auto& views : queries) {
      const cls::HangingViewLabel& l = data.labels[static_cast<std::size_t>(views.front())];
      const int truth = index_of(l.category), pred = decide(views);
      tp.emplace_back(truth, pred);
      r.decisions.push_back({article_queries ? l.article : views.front(), pred, 0.0, pred == truth});
    }
    r.rates = cls::hanging_rates(tp, categories);
    return r;
  };
  std::vector<std::vector<int>> singles;
  for (std::size_t i = 0; i < n; ++i) singles.push_back({static_cast<int>(i)});
  out.single_view = result_of(singles, false);
  out.multi_view = result_of(ev.articles, true);
  const int vpa = static_cast<int>(ev.views_per_article);
  out.view_counts.clear();
  out.curve.clear();
  for (int c = 1; c <= std::min(5, vpa); ++c) out.view_counts.push_back(c);  // "within 5 views" in steps of one
  for (int c = 6; c <= vpa; c += 2) out.view_counts.push_back(c);
  if (out.view_counts.back() != vpa) out.view_counts.push_back(vpa);
  core::Rng rng(core::derive_seed(seed, 2));
  for (int c : out.view_counts) {
    std::vector<std::vector<int>> queries;
    const int reps = c == vpa ? 1 : ev.repeats;
    for (int r = 0; r < reps; ++r)
      for (const auto& views : ev.articles) {
        std::vector<int> v = views;
        rng.shuffle(v);
        v.resize(static_cast<std::size_t>(c));
        queries.push_back(v);
      }
    const cls::HangingProtocolResult res = result_of(queries, true);
    out.curve.push_back(res.rates.mean);
    if (c == std::min(5, vpa)) out.five_views = res;
  }
}

// Beyond [Diss]: the learned method (test shape_svm) scored article-disjoint. It learns from its
// references, so every article is held out in turn: leave one article out, train on the other
// articles' views, classify the held-out article's views one by one (protocol (d)) and together (sum
// of log probabilities: protocol (c), and the views curve with random subsets).
ShapeEvaluation evaluate_shape(const cls::HangingDataset& data, const Evaluation& ev, const ExperimentContext& ctx,
                               Report& report) {
  ShapeEvaluation out;
  const auto t0 = std::chrono::steady_clock::now();
  cls::HangingClassifierOptions o;
  o.test = cls::kHangingShapeSvm;
  const double floor = o.shape.probability_floor;
  const double T = o.shape.binary_edges_temperature;
  // The fold's model is trained without its Binary Edges term (that would repeat the pair pass each
  // fold); the term is added here from the pair distances, with m_3 from the fold's training views
  // only, as the model would compute it: exactly the classifier's scores.
  cls::HangingClassifierOptions svm_only = o;
  svm_only.shape.binary_edges_temperature = 0;
  const auto& categories = ev.categories;
  const std::size_t n = data.size(), k = categories.size();
  // -score_c of every view (log max(P(c | v), floor) - min_{d ∈ c} Φ_BE / T), from the model that did
  // not see its article.
  std::vector<std::vector<double>> log_p(n, std::vector<double>(k, 0.0));
  auto index_of = [&](const std::string& c) {
    return static_cast<std::size_t>(std::find(categories.begin(), categories.end(), c) - categories.begin());
  };
  double train_total = 0;
  for (std::size_t a = 0; a < ev.articles.size(); ++a) {
    core::report(ctx.progress, "shape SVM, leave one article out", a, ev.articles.size());
    const int article = data.labels[static_cast<std::size_t>(ev.articles[a].front())].article;
    cls::HangingDataset train;
    std::vector<int> train_index;
    for (std::size_t i = 0; i < n; ++i)
      if (data.labels[i].article != article) {
        train_index.push_back(static_cast<int>(i));
        train.labels.push_back(data.labels[i]);
        train.features.push_back(data.features[i]);
        train.color_files.push_back(data.color_files[i]);
        train.background_files.push_back(data.background_files[i]);
      }
    const auto t1 = std::chrono::steady_clock::now();
    const cls::HangingClassifier model(std::move(train), svm_only);
    const cls::HangingFeatureVector m = cls::hanging_normalisers(*ev.pairs, train_index, o.percentile);
    train_total += seconds_since(t1);
    for (int v : ev.articles[a]) {
      auto& row = log_p[static_cast<std::size_t>(v)];
      const auto p = model.category_probabilities(data.features[static_cast<std::size_t>(v)]);
      for (const auto& [c, prob] : p) row[index_of(c)] = std::log(std::max(prob, floor));
      if (T <= 0) continue;
      std::vector<double> best(k, std::numeric_limits<double>::infinity());
      for (int d : train_index) {
        const std::size_t c = index_of(data.labels[static_cast<std::size_t>(d)].category);
        best[c] = std::min(best[c], cls::hanging_match_score({0, 0, ev.pairs->at(2, v, d), 0}, {0, 0, 1, 0}, m));
      }
      for (std::size_t c = 0; c < k; ++c) row[c] -= best[c] / T;
    }
  }
  core::report(ctx.progress, "shape SVM, leave one article out", ev.articles.size(), ev.articles.size());
  out.folds = static_cast<int>(ev.articles.size());
  out.train_s = train_total / std::max(1, out.folds);
  score_fused_views(log_p, data, ev, ctx.seed, out);
  report.add_timing("shape_svm_leave_one_article_out", seconds_since(t0));
  return out;
}

// Beyond [Diss]: the shape SVM (the defaults) trained once on a separate dataset of other articles (the world's
// `hanging` dataset from a seed of its own), and scored on every view of the protocol's dataset: article-disjoint
// and seed-disjoint by construction.
struct TrainedEvaluation {
  ShapeEvaluation scores;
  int train_articles = 0, train_views = 0;
  double classify_ms_per_view = 0;
};

TrainedEvaluation evaluate_trained(const std::string& train_dir, const cls::HangingDataset& data,
                                   const Evaluation& ev, const ExperimentContext& ctx, Report& report) {
  TrainedEvaluation out;
  const auto t0 = std::chrono::steady_clock::now();
  const cls::HangingClassifierOptions o;  // the defaults
  cls::HangingDataset train = cls::load_hanging_dataset(train_dir, o.view, ctx.progress);
  out.train_views = static_cast<int>(train.size());
  out.train_articles = static_cast<int>(cls::views_by_article(train.labels).size());
  const cls::HangingClassifier model(std::move(train), o, ctx.progress);
  out.scores.train_s = seconds_since(t0);
  out.scores.folds = 1;
  const auto t1 = std::chrono::steady_clock::now();
  const auto& categories = ev.categories;
  std::vector<std::vector<double>> log_p(data.size(), std::vector<double>(categories.size(), 0.0));
  const char* stage = "shape SVM trained on other articles";
  core::report(ctx.progress, stage, 0, data.size());
  core::parallel_for(
      ctx.pool, data.size(),
      [&](std::size_t v) {
        const cls::HangingImagePrediction p = model.predict_image(data.features[v]);
        for (std::size_t c = 0; c < categories.size(); ++c) {
          const auto it = p.category_scores.find(categories[c]);
          log_p[v][c] = it == p.category_scores.end() ? -std::numeric_limits<double>::infinity() : -it->second;
        }
      },
      [&](std::size_t done) { core::report(ctx.progress, stage, done, data.size()); });
  const double threads = ctx.pool ? static_cast<double>(ctx.pool->threads()) : 1.0;
  out.classify_ms_per_view =
      1000.0 * threads * seconds_since(t1) / static_cast<double>(std::max<std::size_t>(1, data.size()));
  score_fused_views(log_p, data, ev, ctx.seed, out.scores);
  report.add_timing("shape_svm_trained_on_other_articles", seconds_since(t0));
  return out;
}

json protocols_json(const Evaluation& ev) {
  json out = json::object();
  for (const ProtocolTable* p : {&ev.loo, &ev.tt, &ev.mv, &ev.ad}) {
    json j = json::object();
    for (const auto& [test, r] : p->by_test) j[test] = rates_json(r);
    out[p->key] = j;
  }
  return out;
}

/// Silhouettes by background subtraction against the true silhouettes, over the views that have both.
struct SilhouetteIou {
  double sum = 0, min = 1;
  int n = 0;
  std::string worst;
};

SilhouetteIou silhouette_iou(const cls::HangingDataset& data) {
  SilhouetteIou s;
  for (std::size_t i = 0; i < data.silhouette_iou.size(); ++i) {
    const double v = data.silhouette_iou[i];
    if (std::isnan(v)) continue;
    s.sum += v, ++s.n;
    if (v <= s.min) s.min = v, s.worst = data.labels[i].id;
  }
  return s;
}

/// Beyond [Diss]: 95% intervals of the headline rates (Combo A, and the defaults' test), resampling whole articles.
struct ComboAIntervals {
  Interval loo, disjoint, multi_view;
  Interval default_loo, default_disjoint, default_multi_view;
  Interval binary_edges_disjoint, binary_edges_multi_view;
  Interval shape_single_view, shape_multi_view, shape_five_views;
};

ComboAIntervals combo_a_intervals(const cls::HangingDataset& data, const Evaluation& ev, const ShapeEvaluation& shape,
                                  std::uint64_t seed) {
  auto interval_of = [&](const cls::HangingProtocolResult& r, bool article_queries) {
    return bootstrap_rate_interval(article_clusters(r, data, ev.categories, article_queries),
                                   core::derive_seed(seed, 77));
  };
  const bool shape_default = cls::is_hanging_shape_method(default_test());
  // The learned method has no view leave-one-out (its training never sees the query's article): its
  // (a) is its (d).
  const cls::HangingProtocolResult& d_loo = shape_default ? shape.single_view : ev.default_loo;
  const cls::HangingProtocolResult& d_ad = shape_default ? shape.single_view : ev.default_disjoint;
  const cls::HangingProtocolResult& d_mv = shape_default ? shape.multi_view : ev.default_multi_view;
  return {interval_of(ev.combo_a_loo, false),
          interval_of(ev.combo_a_disjoint, false),
          interval_of(ev.combo_a_multi_view, true),
          interval_of(d_loo, false),
          interval_of(d_ad, false),
          interval_of(d_mv, true),
          interval_of(ev.binary_edges_disjoint, false),
          interval_of(ev.binary_edges_multi_view, true),
          interval_of(shape.single_view, false),
          interval_of(shape.multi_view, true),
          interval_of(shape.five_views, true)};
}

std::string interval_text(const Interval& i) {
  return "[" + fixed(100 * i.low, 1) + "–" + fixed(100 * i.high, 1) + "]";
}

/// Beyond [Diss]: the same run with every view rescaled to one viewing distance (needs depth).
struct Normalised {
  cls::HangingViewOptions options;
  std::optional<Evaluation> ev;
};

Normalised evaluate_normalised(const std::string& dataset_dir, const cls::HangingViewOptions& view_options,
                               const ExperimentContext& ctx, Report& report) {
  Normalised out{view_options, std::nullopt};
  out.options.normalise_distance_m = 2.5;  // farther than any fitted side camera: views shrink, none is cropped
  bool has_depth = true;
  for (const auto& item : core::read_dataset_index(dataset_dir).items)
    has_depth = has_depth && item.files.count("depth") && item.files.count("camera");
  if (has_depth) {
    const auto t0 = std::chrono::steady_clock::now();
    const cls::HangingDataset nd = cls::load_hanging_dataset(dataset_dir, out.options, ctx.progress);
    report.add_timing("features_distance_normalised", seconds_since(t0));
    out.ev = evaluate(nd, ctx, report, "_distance_normalised");
  }
  return out;
}

void write_results(Report& report, const Evaluation& ev, const ShapeEvaluation& shape, const Normalised& norm,
                   const SilhouetteIou& iou, const ComboAIntervals& ci, int n) {
  const auto& loo = ev.loo;
  const auto& mv = ev.mv;
  const auto& ad = ev.ad;
  const Interval &i_loo = ci.loo, &i_ad = ci.disjoint, &i_mv = ci.multi_view;
  const auto& curves = ev.curves;
  const auto& view_counts = ev.view_counts;
  const int repeats = ev.repeats;
  const auto& normalised = norm.ev;
  const auto& normalised_options = norm.options;
  const json protocols = protocols_json(ev);
  for (const auto& [key, value] : protocols.items()) report.results[key] = value;
  report.results["combo_a_interval_95"] = {{"image_loo", {i_loo.low, i_loo.high}},
                                           {"article_disjoint_loo", {i_ad.low, i_ad.high}},
                                           {"multi_view", {i_mv.low, i_mv.high}}};
  report.results["presets"] = {{"diss", diss_test()}, {"default", default_test()}};
  report.results["default_interval_95"] = {{"image_loo", {ci.default_loo.low, ci.default_loo.high}},
                                           {"article_disjoint_loo", {ci.default_disjoint.low, ci.default_disjoint.high}},
                                           {"multi_view", {ci.default_multi_view.low, ci.default_multi_view.high}}};
  auto interval_json = [](const Interval& i) { return json::array({i.low, i.high}); };
  report.results["binary_edges_interval_95"] = {{"article_disjoint_loo", interval_json(ci.binary_edges_disjoint)},
                                                {"multi_view", interval_json(ci.binary_edges_multi_view)}};
  report.results["shape_svm"] = {
      {"protocol", "leave one article out: trained on the other articles' views, scored on the held-out article's"},
      {"folds", shape.folds},
      {"train_s_per_fold", shape.train_s},
      {"article_disjoint_loo", rates_json(shape.single_view.rates)},
      {"article_disjoint_loo_interval_95", interval_json(ci.shape_single_view)},
      {"multi_view", rates_json(shape.multi_view.rates)},
      {"multi_view_interval_95", interval_json(ci.shape_multi_view)},
      {"multi_view_5_views", rates_json(shape.five_views.rates)},
      {"multi_view_5_views_interval_95", interval_json(ci.shape_five_views)},
      {"views_curve", {{"views", shape.view_counts}, {"mean", shape.curve}, {"random_subsets_per_article", ev.repeats}}}};
  report.results["views_curve"] = {{"test", "combo_a"},
                                   {"views", view_counts},
                                   {"mean", curves.at("combo_a")},
                                   {"random_subsets_per_article", repeats}};
  report.results["views_curve_combos"] = curves;
  report.results["diss"] = {{"combo_a_single_view_mean", kDissComboASingleView},
                            {"combo_a_multi_view_mean", kDissComboAMultiView},
                            {"source", "[Diss §3.5.1, Fig. 3.24]"}};
  report.results["compare_to_diss"] = {
      {"combo_a_single_view_mean",
       {{"diss", kDissComboASingleView},
        {"ours_image_loo", loo.by_test.at("combo_a").mean},
        {"ours_article_disjoint_loo", ad.by_test.at("combo_a").mean}}},
      {"combo_a_multi_view_mean", {{"diss", kDissComboAMultiView}, {"ours", mv.by_test.at("combo_a").mean}}}};
  report.results["combo_a_image_loo_same_article_match_fraction"] = static_cast<double>(ev.same_article_matches) / n;
  if (iou.n > 0)
    report.results["silhouette_iou"] = {
        {"mean", iou.sum / iou.n}, {"min", iou.min}, {"worst_view", iou.worst}, {"views", iou.n}};
  if (normalised) {
    json b = protocols_json(*normalised);
    b["normalise_distance_m"] = normalised_options.normalise_distance_m;
    b["views_curve_combos"] = normalised->curves;
    report.results["beyond_diss"] = {{"distance_normalised", b}};
  }
}

json config_json(const std::string& dataset_dir, int n, const Evaluation& ev,
                 const cls::HangingViewOptions& view_options) {
  return {{"dataset", dataset_dir},
          {"views", n},
          {"articles", ev.articles.size()},
          {"categories", ev.categories},
          {"views_per_article", ev.views_per_article},
          {"percentile", kPercentile},
          {"normalisers_all", ev.m_all},
          {"normalisers_train", ev.m_train},
          {"train_articles_per_category", ev.train_per_category},
          {"train_articles", ev.train_articles},
          {"silhouette_source", cls::to_string(view_options.source)},
          {"silhouette_difference_threshold", view_options.silhouette.difference_threshold},
          {"canny_thresholds",
           {view_options.features.gray_canny.low_threshold, view_options.features.gray_canny.high_threshold}},
          {"gray_edges_inside_silhouette", view_options.features.gray_edges_inside_silhouette},
          {"tests", [] {
             json t = json::object();
             for (const auto& x : cls::hanging_tests()) t[x.key()] = x.weights;
             return t;
           }()}};
}

void write_against_diss(Report& report, const Evaluation& ev, const SilhouetteIou& iou, const ComboAIntervals& ci,
                        int n) {
  const auto& categories = ev.categories;
  const auto& loo = ev.loo;
  const auto& mv = ev.mv;
  const auto& ad = ev.ad;
  const auto& articles = ev.articles;
  const Interval &i_loo = ci.loo, &i_ad = ci.disjoint, &i_mv = ci.multi_view;
  const int same_article_matches = ev.same_article_matches;
  report.add_markdown(
      "Hanging classification [Diss §3.3.1, §3.5]: " + std::to_string(n) + " views of " +
      std::to_string(articles.size()) + " articles in " + std::to_string(categories.size()) +
      " categories; silhouettes by background subtraction; match score Φ = Σ w_i f_i / m_i [Diss Eq. 3.1] with "
      "m_i the 95th percentile of f_i over the pairs; 1-NN. Rates are per category; the mean is over categories.");
  report.add_markdown(
      "## Against [Diss]\n\n" +
      markdown_table(
          {"Combo A, mean over categories", "[Diss]", "ours", "ours, 95% interval"},
          {{"single view, leave-one-out (a)", percent(kDissComboASingleView, 2),
            percent(loo.by_test.at("combo_a").mean, 2), interval_text(i_loo)},
           {"single view, article-disjoint (d)", "—", percent(ad.by_test.at("combo_a").mean, 2), interval_text(i_ad)},
           {"all views, multi-view (c)", percent(kDissComboAMultiView, 2), percent(mv.by_test.at("combo_a").mean, 2),
            interval_text(i_mv)}}) +
      "\nIntervals: stratified bootstrap over articles (2000 resamples; an article's views are resampled together, "
      "since they are not independent), percentile 95%. [Diss] reports point estimates only.\n" +
      "\nIn protocol (a), as in [Diss], a view may match another view of its own article; with Combo A that "
      "happened for " +
      percent(static_cast<double>(same_article_matches) / n) +
      " of the queries. Protocol (d) forbids it and shows what a single view tells about an unseen article. "
      "Chance is " +
      percent(1.0 / static_cast<double>(categories.size())) + ".");
  const std::string dt = default_test();
  // One row: the test's mean rate in protocols (a), (d), (c), each with its interval.
  auto row = [&](const std::string& label, const std::string& test, const std::string& a, const Interval& d,
                 const Interval& c) -> std::vector<std::string> {
    return {label, a, percent(ad.by_test.at(test).mean) + " " + interval_text(d),
            percent(mv.by_test.at(test).mean) + " " + interval_text(c)};
  };
  auto mark = [&](const std::string& key) { return key == dt ? std::string(" (the defaults)") : std::string(); };
  std::vector<std::vector<std::string>> rows = {
      row("Combo A (`--preset diss`, [Diss §3.5.1])", "combo_a",
          percent(loo.by_test.at("combo_a").mean) + " " + interval_text(i_loo), i_ad, i_mv),
      row("Binary Edges" + mark("binary_edges"), "binary_edges", percent(loo.by_test.at("binary_edges").mean),
          ci.binary_edges_disjoint, ci.binary_edges_multi_view),
      row("Shape SVM (`--test shape_svm`)" + mark(cls::kHangingShapeSvm), cls::kHangingShapeSvm, "—",
          ci.shape_single_view, ci.shape_multi_view)};
  report.add_markdown(
      "### The presets: `classify hanging train --preset diss` and the defaults\n\n" +
      markdown_table({"test", "(a) leave-one-out", "(d) article-disjoint", "(c) multi-view"}, rows) +
      "\nShape SVM (ours): HOG, width and height profiles, aspect/extent/solidity and Fourier descriptors of the "
      "silhouette, HOG of the grey image inside it, log area and eccentricity; one RBF SVM per category with Platt probabilities; a category's score "
      "is -log P + (its Binary Edges 1-NN Φ) / T; views fused by summing the scores. It learns, so it is scored by leave one article out (train on the other "
      "articles, classify the held-out one): (d) one view at a time, (c) all its views; no (a). With 5 random views "
      "of the held-out article: " +
      percent(report.results["shape_svm"]["multi_view_5_views"]["mean"].get<double>()) + " " +
      interval_text(ci.shape_five_views) +
      ".\nThe defaults' method was chosen on protocol (d) in the seed-1 run of this experiment (docs/results.md), "
      "so on that seed its rate is the best measured, not an unbiased one.");
  if (iou.n > 0)
    report.add_markdown("Silhouettes by background subtraction against the true silhouettes: mean IoU " +
                        fixed(iou.sum / iou.n, 3) + ", worst " + fixed(iou.min, 3) + " (" + iou.worst + ") over " +
                        std::to_string(iou.n) + " views.");
}

// Beyond [Diss]: the shape SVM trained on a separate set of other articles (results key shape_svm_trained), its
// table, confusion and views curve.
void write_trained(Report& report, const cls::HangingDataset& data, const Evaluation& ev, const TrainedEvaluation& t,
                   std::uint64_t seed) {
  auto interval_of = [&](const cls::HangingProtocolResult& r, bool article_queries) {
    return bootstrap_rate_interval(article_clusters(r, data, ev.categories, article_queries),
                                   core::derive_seed(seed, 77));
  };
  const ShapeEvaluation& s = t.scores;
  const Interval single = interval_of(s.single_view, false), multi = interval_of(s.multi_view, true),
                 five = interval_of(s.five_views, true);
  auto interval_json = [](const Interval& i) { return json::array({i.low, i.high}); };
  report.results["shape_svm_trained"] = {
      {"protocol", "the defaults (shape SVM) trained once on a separate training set of other articles (the world's "
                   "hanging dataset from a seed of its own), scored on every view of this dataset"},
      {"train_articles", t.train_articles},
      {"train_views", t.train_views},
      {"train_s", s.train_s},
      {"classify_ms_per_view", t.classify_ms_per_view},
      {"single_view", rates_json(s.single_view.rates)},
      {"single_view_interval_95", interval_json(single)},
      {"multi_view", rates_json(s.multi_view.rates)},
      {"multi_view_interval_95", interval_json(multi)},
      {"multi_view_5_views", rates_json(s.five_views.rates)},
      {"multi_view_5_views_interval_95", interval_json(five)},
      {"views_curve", {{"views", s.view_counts}, {"mean", s.curve}, {"random_subsets_per_article", ev.repeats}}}};
  std::vector<std::string> header = {"protocol"};
  for (const auto& c : s.single_view.rates.categories) header.push_back(pretty_category(c));
  header.push_back("Mean");
  auto row = [&](const std::string& name, const cls::HangingProtocolResult& r, const Interval& i) {
    std::vector<std::string> cells = {name};
    for (double rate : r.rates.rate) cells.push_back(percent(rate));
    cells.push_back(percent(r.rates.mean) + " " + interval_text(i));
    return cells;
  };
  std::vector<std::vector<std::string>> curve_rows;
  for (std::size_t i = 0; i < s.view_counts.size(); ++i)
    curve_rows.push_back({std::to_string(s.view_counts[i]), percent(s.curve[i])});
  report.add_markdown(
      "## Beyond [Diss]: the defaults trained on other articles\n\n"
      "The shape SVM (the defaults of `classify hanging train`) trained once on " +
      std::to_string(t.train_articles) + " other articles (" + std::to_string(t.train_views) +
      " views; the world's hanging dataset from a seed of its own, so no article of this dataset is among them) in " +
      fixed(s.train_s, 1) + " s, then scored on all " + std::to_string(data.size()) + " views here (" +
      fixed(t.classify_ms_per_view, 1) + " ms CPU per view). Intervals as above.\n\n" +
      markdown_table(header, {row("single view", s.single_view, single),
                              row("5 random views of the article", s.five_views, five),
                              row("all views of the article", s.multi_view, multi)}) +
      "\nArticle accuracy against the number of random views fused (" + std::to_string(ev.repeats) +
      " subsets per article):\n\n" + markdown_table({"views", "mean rate"}, curve_rows));
  std::vector<std::string> pretty;
  for (const auto& c : ev.categories) pretty.push_back(pretty_category(c));
  report.add_figure("hanging_confusion_shape_svm_trained.png",
                    draw_confusion_matrix(pretty, row_normalised(s.single_view.rates.confusion),
                                          "Shape SVM trained on other articles, single view"),
                    "Confusion of the defaults trained on other articles, one view at a time (rows: true category)");
}

void write_normalised_table(Report& report, const Evaluation& ev, const Normalised& norm) {
  const auto& normalised = norm.ev;
  const auto& normalised_options = norm.options;
  if (normalised) {
    std::vector<std::vector<std::string>> rows;
    for (const cls::HangingTest& t : cls::hanging_tests()) {
      std::vector<std::string> row = {t.name};
      for (const auto pt : {&Evaluation::loo, &Evaluation::ad, &Evaluation::tt, &Evaluation::mv}) {
        row.push_back(percent((ev.*pt).by_test.at(t.key()).mean));
        row.push_back(percent(((*normalised).*pt).by_test.at(t.key()).mean));
      }
      rows.push_back(row);
    }
    report.add_markdown(
        "## Beyond [Diss]: views rescaled to one distance\n\n"
        "The side camera backs off to fit long items, so pixel areas and edge distances mix garment size with "
        "camera distance. Rescaling each view by z / " +
        fixed(normalised_options.normalise_distance_m, 1) +
        " m (z = median depth of its silhouette) removes that; mean rates, [Diss]'s features → rescaled:\n\n" +
        markdown_table(
            {"Test", "(a) Diss", "(a) ours", "(d) Diss", "(d) ours", "(b) Diss", "(b) ours", "(c) Diss", "(c) ours"},
            rows));
  }
}

void write_protocols(Report& report, const Evaluation& ev) {
  const auto& categories = ev.categories;
  const auto& loo = ev.loo;
  const auto& tt = ev.tt;
  const auto& mv = ev.mv;
  const auto& ad = ev.ad;
  for (const ProtocolTable* p : {&loo, &tt, &mv, &ad}) report.add_markdown(protocol_markdown(*p, categories));
  report.add_markdown("Train and test used " + std::to_string(ev.train_per_category) +
                      " articles per category for training (" + std::to_string(ev.train.size()) +
                      " views) and the rest for testing (" + std::to_string(ev.test.size()) +
                      " views); m_i from the training pairs only.");

  report.add_figure("hanging_fig_3_21_image_loo.png",
                    protocol_chart(loo, categories, "Leave-one-out (as Diss Fig. 3.21)"),
                    "Leave-one-out classification, all categories, eight tests (cf. [Diss] Fig. 3.21)");
  report.add_figure("hanging_fig_3_22_train_test.png",
                    protocol_chart(tt, categories, "Train and test (as Diss Fig. 3.22)"),
                    "Train-and-test classification (cf. [Diss] Fig. 3.22)");
  report.add_figure("hanging_fig_3_23_multi_view.png",
                    protocol_chart(mv, categories, "All views per article (as Diss Fig. 3.23)"),
                    "Article classification with all views (cf. [Diss] Fig. 3.23)");
  report.add_figure("hanging_article_disjoint_loo.png",
                    protocol_chart(ad, categories, "Article-disjoint leave-one-out (ours)"),
                    "Leave-one-out with views of the query's own article excluded (ours)");
  {
    BarChart c;
    c.title = "Single vs all views (cf. Diss Fig. 3.24)";
    c.y_label = "mean classification rate";
    c.series = {"single view (a)", "single view, other articles (d)", "all views (c)"};
    c.values.assign(3, {});
    for (const std::string key : {"combo_a", "combo_b", "combo_c", "combo_d"}) {
      c.groups.push_back(cls::hanging_test(key).name);
      c.values[0].push_back(loo.by_test.at(key).mean);
      c.values[1].push_back(ad.by_test.at(key).mean);
      c.values[2].push_back(mv.by_test.at(key).mean);
    }
    c.y_max = 1.0;
    report.add_figure("hanging_fig_3_24_single_vs_multi.png", draw_bar_chart(c),
                      "Single view against all views for the combination tests (cf. [Diss] Fig. 3.24)");
  }
}

void write_views_curve(Report& report, const Evaluation& ev) {
  const auto& categories = ev.categories;
  const auto& curves = ev.curves;
  const auto& view_counts = ev.view_counts;
  const int repeats = ev.repeats;
  {
    LineChart c;
    c.title = "Accuracy against number of views";
    c.x_label = "views of the query article";
    c.y_label = "mean classification rate";
    for (const std::string key : {"combo_a", "combo_b", "combo_c", "combo_d"}) {
      LineSeries s;
      s.name = cls::hanging_test(key).name;
      for (int k : view_counts) s.x.push_back(k);
      s.y = curves.at(key);
      c.series.push_back(s);
    }
    LineSeries chance;  // 1-NN that guesses: one category in k
    chance.name = "chance";
    chance.x = {static_cast<double>(view_counts.front()), static_cast<double>(view_counts.back())};
    chance.y.assign(2, 1.0 / static_cast<double>(categories.size()));
    c.series.push_back(chance);
    c.y_min = 0;
    c.y_max = 1;
    report.add_figure("hanging_views_curve.png", draw_line_chart(c),
                      "Article accuracy against the number of views used (not in [Diss]); each point averages " +
                          std::to_string(repeats) + " random view subsets per article");
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < view_counts.size(); ++i)
      rows.push_back({std::to_string(view_counts[i]), percent(curves.at("combo_a")[i]),
                      percent(curves.at("combo_b")[i]), percent(curves.at("combo_c")[i]),
                      percent(curves.at("combo_d")[i])});
    report.add_markdown("### Accuracy against number of views\n\n" +
                        markdown_table({"views", "Combo A", "Combo B", "Combo C", "Combo D"}, rows));
  }
}

void write_confusions_and_examples(Report& report, const cls::HangingDataset& data, const Evaluation& ev,
                                   const cls::HangingViewOptions& view_options) {
  const auto& categories = ev.categories;
  const auto& combo_a_loo = ev.combo_a_loo;
  const auto& combo_a_disjoint = ev.combo_a_disjoint;
  const int n = static_cast<int>(data.size());
  std::vector<std::string> pretty;
  for (const auto& c : categories) pretty.push_back(pretty_category(c));
  report.add_figure(
      "hanging_confusion_combo_a_loo.png",
      draw_confusion_matrix(pretty, row_normalised(combo_a_loo.rates.confusion), "Combo A, leave-one-out (a)"),
      "Confusion of Combo A, leave-one-out (rows: true category)");
  report.add_figure(
      "hanging_confusion_combo_a_disjoint.png",
      draw_confusion_matrix(pretty, row_normalised(combo_a_disjoint.rates.confusion), "Combo A, article-disjoint (d)"),
      "Confusion of Combo A, article-disjoint leave-one-out (rows: true category)");
  {
    // Example views and their silhouettes, one article per category (cf. [Diss] Fig. 3.5).
    std::vector<cv::Mat> images;
    std::vector<std::string> captions;
    std::set<std::string> shown;
    for (int i = 0; i < n && images.size() < 12; ++i) {
      const std::string& c = data.labels[static_cast<std::size_t>(i)].category;
      if (shown.count(c) || data.color_files[static_cast<std::size_t>(i)].empty()) continue;
      shown.insert(c);
      const cv::Mat color = core::read_image_file(data.color_files[static_cast<std::size_t>(i)], cv::IMREAD_COLOR);
      cls::HangingViewImages view;
      view.color = color;
      if (!data.background_files[static_cast<std::size_t>(i)].empty())
        view.background = core::read_image_file(data.background_files[static_cast<std::size_t>(i)], cv::IMREAD_COLOR);
      cv::Mat sil;
      cls::hanging_view_features(view, view_options, &sil);
      images.push_back(color);
      images.push_back(sil);
      captions.push_back(pretty_category(c));
      captions.push_back("silhouette");
    }
    if (!images.empty())
      report.add_figure("hanging_examples.png", image_strip(images, captions, 200),
                        "One view per category and its silhouette by background subtraction (cf. [Diss] Fig. 3.5)");
  }
}

}  // namespace

void run_hanging_experiment_on(const std::string& dataset_dir, const ExperimentContext& ctx) {
  run_hanging_experiment_on(dataset_dir, ctx, {}, -1.0);
}

void run_hanging_experiment_on(const std::string& dataset_dir, const ExperimentContext& ctx,
                               const HangingExperimentOptions& options, double generation_s,
                               const std::string& train_dir) {
  Report report("hanging", run_info(ctx, options.to_json(), options.flags()));
  if (generation_s >= 0) report.add_timing("dataset", generation_s);
  // Set-up: the views' features.
  auto t0 = std::chrono::steady_clock::now();
  const cls::HangingViewOptions view_options;  // [Diss §3.3.1] background subtraction, pixels as they come
  const cls::HangingDataset data = cls::load_hanging_dataset(dataset_dir, view_options, ctx.progress);
  report.add_timing("features", seconds_since(t0));
  const int n = static_cast<int>(data.size());
  // Run: every protocol, with [Diss]'s features and (beyond [Diss]) with views rescaled to one distance.
  Evaluation ev = evaluate(data, ctx, report, "");
  // Beyond [Diss]: the learned method, leave one article out.
  const ShapeEvaluation shape = evaluate_shape(data, ev, ctx, report);
  ev.ad.by_test[cls::kHangingShapeSvm] = shape.single_view.rates;
  ev.mv.by_test[cls::kHangingShapeSvm] = shape.multi_view.rates;
  std::optional<TrainedEvaluation> trained;
  if (!train_dir.empty()) trained = evaluate_trained(train_dir, data, ev, ctx, report);
  const Normalised norm = evaluate_normalised(dataset_dir, view_options, ctx, report);
  // Score.
  const SilhouetteIou iou = silhouette_iou(data);
  const ComboAIntervals ci = combo_a_intervals(data, ev, shape, ctx.seed);
  // Write.
  write_results(report, ev, shape, norm, iou, ci, n);
  report.config = config_json(dataset_dir, n, ev, view_options);
  write_against_diss(report, ev, iou, ci, n);
  if (trained) write_trained(report, data, ev, *trained, ctx.seed);
  if (norm.ev) write_normalised_table(report, ev, norm);
  write_protocols(report, ev);
  write_views_curve(report, ev);
  write_confusions_and_examples(report, data, ev, view_options);
  report.write();
}

namespace {

// Beyond [Diss]: the training set of other articles (DIR/data/hanging-train-<items>x<grasps>), generated or reused;
// "" when options.train_items is 0. Its base seed is derived from the run's seed, so its articles are not the
// protocol's (those take core::derive_seed(seed, article)).
// The world's `hanging` dataset of `count` items × `grasps` (0 = the default size) with base seed `seed`, generated
// or reused in DIR/data/<kind> (this run's share when sharded); throws when an unsharded run leaves it incomplete.
std::string generate_hanging(const ExperimentContext& ctx, const std::string& kind, int count, int grasps,
                             std::uint64_t seed, const char* what) {
  simulation::DatasetOptions o;
  o.count = count;
  o.grasps = grasps;
  // Absolute: with a relative folder the generator's resumed index doubles the prefix of its file paths.
  o.out_dir = std::filesystem::absolute(data_dir(ctx, kind)).string();
  o.seed = seed;
  o.quick = ctx.quick;
  o.progress = ctx.progress;
  o.pool = ctx.pool;
  o.shard_index = ctx.shard_index;
  o.shard_count = ctx.shard_count;
  const core::DatasetIndex index = simulation::generate_hanging_dataset(o);
  if (!ctx.sharded() && !std::filesystem::exists(std::filesystem::path(o.out_dir) / "index.json"))
    throw Error("experiment hanging", std::string("the ") + what + " at " + o.out_dir + " is incomplete (" +
                                          std::to_string(index.items.size()) + " items)");
  return o.out_dir;
}

std::string generate_training_set(const ExperimentContext& ctx, const HangingExperimentOptions& options) {
  const int items = options.train_items.value_or(ctx.quick ? 2 : 40);
  const int grasps = options.train_grasps.value_or(ctx.quick ? 1 : 2);
  if (items == 0) return {};
  return generate_hanging(ctx, "hanging-train-" + std::to_string(items) + "x" + std::to_string(grasps), items,
                          grasps, core::derive_seed(ctx.seed, kTrainingSetSeedTag), "training set");
}

}  // namespace

void run_hanging_experiment(const ExperimentContext& ctx, const HangingExperimentOptions& options) {
  if (auto e = options.validate()) throw Error("experiment hanging", *e);
  if (!options.data.empty()) {
    // A missing or malformed folder fails before anything is generated or written.
    if (!ctx.sharded()) core::check_dataset_kind(core::read_dataset_index(options.data), options.data, "hanging");
    const std::string train_dir = generate_training_set(ctx, options);
    if (ctx.sharded()) return;  // a shard makes its share of the training set only
    return run_hanging_experiment_on(options.data, ctx, options, -1.0, train_dir);
  }
  // The world's `hanging` dataset [Diss §3.5]: 6 categories × 5 items × 10 grasps × 2 views (quick:
  // 6 × 2 × 2 × 2), cached: the generator skips finished units, so a second run reuses it.
  // --items / --grasps: a reduced dataset (0 = the default size), cached in a folder of its own.
  const int count = options.items.value_or(0), grasps = options.grasps.value_or(0);
  const std::string kind = count == 0 && grasps == 0
                               ? std::string("hanging")
                               : "hanging-" + std::to_string(count) + "x" + std::to_string(grasps);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = generate_hanging(ctx, kind, count, grasps, ctx.seed, "hanging dataset");
  const double generation_s = seconds_since(t0);
  const std::string train_dir = generate_training_set(ctx, options);
  if (ctx.sharded()) return;  // a shard makes its share of the datasets only; the unsharded run writes the report
  run_hanging_experiment_on(dir, ctx, options, generation_s, train_dir);
}

}  // namespace clothsense::experiments
