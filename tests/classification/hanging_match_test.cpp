#include "clothsense/classification/hanging_match.hpp"

#include <gtest/gtest.h>

#include <set>

#include "clothsense/classification/hanging_protocols.hpp"
#include "clothsense/core/error.hpp"
#include "hanging_toy_data.hpp"

namespace clothsense::classification {
namespace {

TEST(HangingMatch, TableThreeThreeWeights) {
  const auto& t = hanging_tests();
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t[0].name, "Area");
  EXPECT_EQ(t[4].key(), "combo_a");
  EXPECT_EQ(hanging_test("Combo B").weights, (HangingFeatureVector{1, 1, 0, 1}));
  EXPECT_EQ(hanging_test("combo_c").weights, (HangingFeatureVector{0, 1, 0, 1}));
  EXPECT_EQ(hanging_test("combo_d").weights, (HangingFeatureVector{1, 0, 0, 1}));
  EXPECT_EQ(hanging_test("binary_edges").weights, (HangingFeatureVector{0, 0, 1, 0}));
  EXPECT_THROW(hanging_test("combo_e"), Error);
}

TEST(HangingMatch, ScoreIsWeightedNormalisedSum) {
  const HangingFeatureVector f{100, 0.2, 30, features::kInfiniteDistance};
  const HangingFeatureVector m{50, 0.4, 10, 20};
  EXPECT_DOUBLE_EQ(hanging_match_score(f, {1, 1, 0, 0}, m), 2.0 + 0.5);  // unused infinite f4 is skipped
  EXPECT_DOUBLE_EQ(hanging_match_score(f, {0, 0, 1, 0}, m), 3.0);
  EXPECT_EQ(hanging_match_score(f, {0, 0, 0, 1}, m), features::kInfiniteDistance);
}

TEST(HangingMatch, PairDistancesEqualDirectComputationSeed4) {
  const HangingDataset d = test::toy_dataset(6, 2, 1.0, 4);
  const HangingPairDistances p = hanging_pair_distances(d.features);
  ASSERT_EQ(p.n, 12);
  for (int a = 0; a < p.n; ++a)
    for (int b = 0; b < p.n; ++b) {
      const HangingFeatureVector f = hanging_feature_distances(d.features[static_cast<std::size_t>(a)],
                                                               d.features[static_cast<std::size_t>(b)]);
      for (int k = 0; k < 4; ++k) ASSERT_NEAR(p.at(k, a, b), f[k], 1e-4) << a << " " << b << " f" << k + 1;
      for (int k = 0; k < 4; ++k) ASSERT_EQ(p.at(k, a, b), p.at(k, b, a));
      if (a == b) {
        for (int k = 0; k < 4; ++k) ASSERT_EQ(p.at(k, a, b), 0.0);
      }
    }
}

TEST(HangingMatch, NormaliserIsPercentileOfPairs) {
  // Areas 0, 10, 20, 30 → pair differences {10, 20, 30, 10, 20, 10} sorted 10 10 10 20 20 30;
  // 95th percentile at position 0.95·5 = 4.75: 20 + 0.75·(30 - 20) = 27.5.
  std::vector<features::SilhouetteFeatures> v(4);
  for (int i = 0; i < 4; ++i) v[static_cast<std::size_t>(i)].area_px = 10.0 * i;
  const HangingPairDistances p = hanging_pair_distances(v);
  EXPECT_DOUBLE_EQ(hanging_normalisers(p)[0], 27.5);
  EXPECT_DOUBLE_EQ(hanging_normalisers(p, {}, 0.5)[0], 15.0);
  EXPECT_DOUBLE_EQ(hanging_normalisers(p, {0, 3})[0], 30.0);
  EXPECT_THROW(hanging_normalisers(p, {1}), Error);
}

// 1-NN on well-separated silhouettes is perfect for every test of Table 3.3 and every protocol.
TEST(HangingProtocols, ToySetIsClassifiedPerfectlySeed8) {
  const HangingDataset d = test::toy_dataset(9, 4, 1.0, 8);
  const HangingPairDistances p = hanging_pair_distances(d.features);
  const HangingFeatureVector m = hanging_normalisers(p);
  const std::vector<std::string> cats = hanging_categories(d.labels);
  ASSERT_EQ(cats.size(), 3u);
  std::vector<int> all;
  for (int i = 0; i < p.n; ++i) all.push_back(i);
  const std::vector<int> train_articles = choose_training_articles(d.labels, 2, 8);
  std::vector<int> train, test_views;
  for (int i : all)
    (std::count(train_articles.begin(), train_articles.end(), d.labels[static_cast<std::size_t>(i)].article) ? train : test_views)
        .push_back(i);
  for (const HangingTest& t : hanging_tests()) {
    const std::vector<double> s = hanging_score_matrix(p, t.weights, m);
    EXPECT_EQ(image_nearest_neighbour(s, d.labels, all, all, false, cats).rates.mean, 1.0) << t.name;
    EXPECT_EQ(image_nearest_neighbour(s, d.labels, all, all, true, cats).rates.mean, 1.0) << t.name;
    EXPECT_EQ(image_nearest_neighbour(s, d.labels, test_views, train, false, cats).rates.mean, 1.0) << t.name;
    const auto mv = article_nearest_neighbour(s, d.labels, views_by_article(d.labels), all, cats);
    EXPECT_EQ(mv.rates.mean, 1.0) << t.name;
    EXPECT_EQ(mv.decisions.size(), 9u);
  }
}

TEST(HangingProtocols, ArticleDisjointNeverPairsOneArticleSeed2) {
  // All views of an article identical: plain leave-one-out always matches the article's own other
  // view (Φ = 0); the article-disjoint protocol must never.
  const HangingDataset d = test::toy_dataset(6, 3, 0.0, 2);
  const HangingPairDistances p = hanging_pair_distances(d.features);
  const std::vector<double> s = hanging_score_matrix(p, hanging_test("combo_b").weights, hanging_normalisers(p));
  std::vector<int> all;
  for (int i = 0; i < p.n; ++i) all.push_back(i);
  const auto cats = hanging_categories(d.labels);
  auto article_of_id = [&](const std::string& id) { return id.substr(0, id.find('_')); };
  const auto loo = image_nearest_neighbour(s, d.labels, all, all, false, cats);
  int same = 0;
  for (const HangingDecision& dec : loo.decisions) {
    ASSERT_NE(dec.query, dec.match);
    same += article_of_id(d.labels[static_cast<std::size_t>(dec.query)].id) ==
            article_of_id(d.labels[static_cast<std::size_t>(dec.match)].id);
  }
  EXPECT_EQ(same, p.n);  // the plain protocol does pair views of one article here
  const auto disjoint = image_nearest_neighbour(s, d.labels, all, all, true, cats);
  ASSERT_EQ(disjoint.decisions.size(), all.size());
  for (const HangingDecision& dec : disjoint.decisions) {
    ASSERT_GE(dec.match, 0);
    const std::string qid = d.labels[static_cast<std::size_t>(dec.query)].id;
    const std::string mid = d.labels[static_cast<std::size_t>(dec.match)].id;
    EXPECT_NE(article_of_id(qid), article_of_id(mid)) << qid << " matched " << mid;
  }
}

TEST(HangingProtocols, ArticleDistanceSumsPerViewMinimaAndTrainSplit) {
  // 2 query views × 3 dataset views, S = [[0, 5, 2], [4, 1, 9]] embedded in a 5×5 matrix.
  const int n = 5;
  std::vector<double> s(25, 100.0);
  const double rows[2][3] = {{0, 5, 2}, {4, 1, 9}};
  for (int q = 0; q < 2; ++q)
    for (int d = 0; d < 3; ++d) s[static_cast<std::size_t>(q * n + 2 + d)] = rows[q][d];
  EXPECT_DOUBLE_EQ(article_distance(s, n, {0, 1}, {2, 3, 4}), 0.0 + 1.0);
  std::vector<HangingViewLabel> labels;
  for (int a = 0; a < 10; ++a) labels.push_back({"x" + std::to_string(a), a, a < 5 ? "pants" : "socks"});
  const std::vector<int> train = choose_training_articles(labels, 3, 9);
  EXPECT_EQ(train.size(), 6u);
  EXPECT_EQ(std::count_if(train.begin(), train.end(), [](int a) { return a < 5; }), 3);
  EXPECT_EQ(train, choose_training_articles(labels, 3, 9));  // same seed, same split
  EXPECT_THROW(choose_training_articles(labels, 5, 9), Error);
}

}  // namespace
}  // namespace clothsense::classification
