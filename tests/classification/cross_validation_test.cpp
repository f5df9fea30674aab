#include "clothsense/classification/cross_validation.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {
namespace {

/// `articles` articles of random category (of `categories`) and characteristics, 5 instances each,
/// listed in a shuffled order so instances of one article are not adjacent.
std::vector<CvSample> random_samples(std::uint64_t seed, int articles, int categories) {
  core::Rng rng(seed);
  std::vector<CvSample> s;
  for (int a = 0; a < articles; ++a) {
    const int cat = rng.uniform_int(0, categories - 1);
    core::Characteristics c;
    for (int k = 0; k < core::kCharacteristicCount; ++k) c.set(static_cast<std::size_t>(k), rng.bernoulli(0.1 + 0.03 * k));
    for (int i = 0; i < 5; ++i) s.push_back({"a" + std::to_string(a) + "_i" + std::to_string(i), 100 + a, cat, c});
  }
  rng.shuffle(s);
  return s;
}

TEST(CrossValidation, Seed11NeverSplitsAnArticleAcrossFolds) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const auto samples = random_samples(seed, 97, 7);
    const auto folds = assign_folds(samples, {});
    std::map<int, std::set<int>> folds_of_article;
    std::map<int, std::set<std::string>> ids_of_article;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      folds_of_article[samples[i].article].insert(folds[i]);
      ids_of_article[samples[i].article].insert(samples[i].id);
    }
    for (const auto& [article, f] : folds_of_article) {
      EXPECT_EQ(f.size(), 1u) << "article " << article;
      EXPECT_EQ(ids_of_article[article].size(), 5u);  // all five ids seen, all in that one fold
    }
    for (int f : folds) {
      EXPECT_GE(f, 0);
      EXPECT_LT(f, 5);
    }
  }
}

TEST(CrossValidation, Seed14StratifiesCategoriesExactlyAndCharacteristicsClosely) {
  const auto samples = random_samples(14, 202, 7);
  const auto folds = assign_folds(samples, {});
  std::map<int, int> article_fold, article_cat;
  std::map<int, core::Characteristics> article_chars;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    article_fold[samples[i].article] = folds[i];
    article_cat[samples[i].article] = samples[i].category;
    article_chars[samples[i].article] = samples[i].characteristics;
  }
  for (int c = 0; c < 7; ++c) {
    std::vector<int> n(5, 0);
    for (const auto& [a, f] : article_fold)
      if (article_cat[a] == c) ++n[static_cast<std::size_t>(f)];
    EXPECT_LE(*std::max_element(n.begin(), n.end()) - *std::min_element(n.begin(), n.end()), 1) << "category " << c;
  }
  constexpr int kCharacteristicSpread = 3;  // 27 overlapping labels cannot all split exactly (random: ~10)
  for (int k = 0; k < core::kCharacteristicCount; ++k) {
    std::vector<int> n(5, 0);
    for (const auto& [a, f] : article_fold)
      if (article_chars[a].test(static_cast<std::size_t>(k))) ++n[static_cast<std::size_t>(f)];
    EXPECT_LE(*std::max_element(n.begin(), n.end()) - *std::min_element(n.begin(), n.end()), kCharacteristicSpread)
        << "characteristic " << k;
  }
}

TEST(CrossValidation, Seed15SameSeedSameFolds) {
  const auto samples = random_samples(15, 40, 4);
  EXPECT_EQ(assign_folds(samples, {}), assign_folds(samples, {}));
}

TEST(CrossValidation, CheckerNamesTheArticleAndBothIds) {
  std::vector<CvSample> s = {{"x_i0", 7, 0, {}}, {"x_i1", 7, 0, {}}, {"y_i0", 8, 1, {}}};
  try {
    check_article_disjoint(s, {0, 1, 1});
    FAIL() << "no throw";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("article 7"), std::string::npos) << m;
    EXPECT_NE(m.find("x_i0"), std::string::npos) << m;
    EXPECT_NE(m.find("x_i1"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(check_article_disjoint(s, {1, 1, 0}));
}

TEST(CrossValidation, InconsistentInputThrows) {
  EXPECT_THROW(assign_folds({{"a", 1, 0, {}}, {"a", 2, 0, {}}}, {}), Error);           // duplicate id
  EXPECT_THROW(assign_folds({{"a", 1, 0, {}}, {"b", 1, 1, {}}}, {}), Error);           // category differs
  EXPECT_THROW(assign_folds({{"a", -1, 0, {}}}, {}), Error);                            // no article
  CrossValidationOptions one;
  one.folds = 1;
  EXPECT_THROW(assign_folds({{"a", 1, 0, {}}}, one), Error);
}

TEST(CrossValidation, FoldSplitPartitionsTheSamples) {
  const std::vector<int> folds = {0, 1, 2, 0, 1};
  const FoldSplit s = fold_split(folds, 1);
  EXPECT_EQ(s.test, (std::vector<int>{1, 4}));
  EXPECT_EQ(s.train, (std::vector<int>{0, 2, 3}));
}

}  // namespace
}  // namespace clothsense::classification
