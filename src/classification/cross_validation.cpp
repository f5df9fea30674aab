#include "clothsense/classification/cross_validation.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <tuple>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {

std::optional<std::string> CrossValidationOptions::validate() const {
  if (folds < 2) return "folds must be >= 2";
  return std::nullopt;
}

void check_article_disjoint(const std::vector<CvSample>& samples, const std::vector<int>& folds) {
  if (samples.size() != folds.size()) throw Error("check_article_disjoint", "one fold per sample needed");
  std::map<int, std::size_t> first;  // article -> first sample
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto [it, inserted] = first.emplace(samples[i].article, i);
    if (!inserted && folds[it->second] != folds[i])
      throw Error("cross-validation", "article " + std::to_string(samples[i].article) + " has sample '" +
                                          samples[it->second].id + "' in fold " + std::to_string(folds[it->second]) +
                                          " and sample '" + samples[i].id + "' in fold " + std::to_string(folds[i]));
  }
}

namespace {

using CharCounts = std::array<int, core::kCharacteristicCount>;

struct FoldArticle {
  int id = -1, category = -1;
  core::Characteristics characteristics;
  std::string first_sample;
};

/// The articles of the samples, each checked to carry one category and one characteristic set.
std::map<int, FoldArticle> articles_of(const std::vector<CvSample>& samples) {
  std::map<int, FoldArticle> articles;
  std::set<std::string> ids;
  for (const CvSample& s : samples) {
    if (!ids.insert(s.id).second) throw Error("cross-validation", "duplicate sample id '" + s.id + "'");
    if (s.article < 0) throw Error("cross-validation", "sample '" + s.id + "' has no article id");
    if (s.category < 0) throw Error("cross-validation", "sample '" + s.id + "' has no category");
    auto [it, inserted] = articles.emplace(s.article, FoldArticle{s.article, s.category, s.characteristics, s.id});
    if (!inserted && (it->second.category != s.category || it->second.characteristics != s.characteristics))
      throw Error("cross-validation", "samples '" + it->second.first_sample + "' and '" + s.id + "' of article " +
                                          std::to_string(s.article) + " disagree on category or characteristics");
  }
  return articles;
}

/// The folds being filled: articles per fold, per fold and characteristic, and each article's fold.
struct FoldState {
  std::vector<int> total;
  std::vector<CharCounts> chars;
  std::map<int, int> article_fold;
  explicit FoldState(int F) : total(static_cast<std::size_t>(F), 0), chars(static_cast<std::size_t>(F)) {
    for (auto& fc : chars) fc.fill(0);
  }
};

/// Greedy placement per category: rarer characteristics first (they spread over the folds before the folds fill up),
/// each article into the fold with the fewest of its category, then the fewest shared characteristics, then the
/// fewest articles.
void place_articles(std::map<int, std::vector<const FoldArticle*>>& by_category,
                    const std::map<int, FoldArticle>& articles, int F, core::Rng& rng, FoldState& st) {
  CharCounts carriers{};
  for (const auto& [id, a] : articles)
    for (int k = 0; k < core::kCharacteristicCount; ++k) carriers[static_cast<std::size_t>(k)] += a.characteristics.test(static_cast<std::size_t>(k));
  auto rarity = [&](const FoldArticle& a) {
    int r = 1 << 30;
    for (int k = 0; k < core::kCharacteristicCount; ++k)
      if (a.characteristics.test(static_cast<std::size_t>(k))) r = std::min(r, carriers[static_cast<std::size_t>(k)]);
    return r;
  };
  for (auto& [category, list] : by_category) {
    rng.shuffle(list);
    std::stable_sort(list.begin(), list.end(), [&](const FoldArticle* a, const FoldArticle* b) { return rarity(*a) < rarity(*b); });
    std::vector<int> fold_cat(static_cast<std::size_t>(F), 0);
    for (const FoldArticle* a : list) {
      int best = -1;
      std::tuple<int, int, int> best_key;
      for (int f = 0; f < F; ++f) {
        int shared = 0;
        for (int k = 0; k < core::kCharacteristicCount; ++k)
          if (a->characteristics.test(static_cast<std::size_t>(k))) shared += st.chars[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)];
        const auto key = std::make_tuple(fold_cat[static_cast<std::size_t>(f)], shared, st.total[static_cast<std::size_t>(f)]);
        if (best < 0 || key < best_key) {
          best = f;
          best_key = key;
        }
      }
      st.article_fold[a->id] = best;
      ++fold_cat[static_cast<std::size_t>(best)];
      ++st.total[static_cast<std::size_t>(best)];
      for (int k = 0; k < core::kCharacteristicCount; ++k)
        if (a->characteristics.test(static_cast<std::size_t>(k))) ++st.chars[static_cast<std::size_t>(best)][static_cast<std::size_t>(k)];
    }
  }
}

/// Refinement: swap two articles of the same category between their folds while that lowers
/// sum_k sum_f (n_fk - n_k / F)^2 (n_fk = articles with characteristic k in fold f). Swaps keep every category's fold
/// counts, so the category stratification stays exact. Swapping a (fold fa) and b (fold fb) changes the sum by, over
/// the characteristics where they differ: 2 (n_fb,k - n_fa,k) + 2 if only a has k, 2 (n_fa,k - n_fb,k) + 2 if only b
/// has k.
void balance_by_swaps(const std::map<int, std::vector<const FoldArticle*>>& by_category, FoldState& st) {
  for (int pass = 0; pass < 100; ++pass) {
    bool improved = false;
    for (const auto& [category, list] : by_category) {
      for (std::size_t i = 0; i < list.size(); ++i)
        for (std::size_t j = i + 1; j < list.size(); ++j) {
          const FoldArticle* a = list[i];
          const FoldArticle* b = list[j];
          const int fa = st.article_fold[a->id], fb = st.article_fold[b->id];
          if (fa == fb) continue;
          auto& na = st.chars[static_cast<std::size_t>(fa)];
          auto& nb = st.chars[static_cast<std::size_t>(fb)];
          int delta = 0;
          for (std::size_t k = 0; k < static_cast<std::size_t>(core::kCharacteristicCount); ++k) {
            const bool ak = a->characteristics.test(k), bk = b->characteristics.test(k);
            if (ak && !bk) delta += 2 * (nb[k] - na[k]) + 2;
            if (bk && !ak) delta += 2 * (na[k] - nb[k]) + 2;
          }
          if (delta >= 0) continue;
          for (std::size_t k = 0; k < static_cast<std::size_t>(core::kCharacteristicCount); ++k) {
            const int ak = a->characteristics.test(k), bk = b->characteristics.test(k);
            na[k] += bk - ak;
            nb[k] += ak - bk;
          }
          st.article_fold[a->id] = fb;
          st.article_fold[b->id] = fa;
          improved = true;
        }
    }
    if (!improved) break;
  }
}

}  // namespace

std::vector<int> assign_folds(const std::vector<CvSample>& samples, const CrossValidationOptions& options) {
  if (auto err = options.validate()) throw Error("CrossValidationOptions", *err);
  const std::map<int, FoldArticle> articles = articles_of(samples);
  std::map<int, std::vector<const FoldArticle*>> by_category;
  for (const auto& [id, a] : articles) by_category[a.category].push_back(&a);
  FoldState st(options.folds);
  core::Rng rng(options.seed);
  place_articles(by_category, articles, options.folds, rng, st);
  balance_by_swaps(by_category, st);
  std::vector<int> folds(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) folds[i] = st.article_fold.at(samples[i].article);
  check_article_disjoint(samples, folds);
  return folds;
}

FoldSplit fold_split(const std::vector<int>& folds, int f) {
  FoldSplit s;
  for (std::size_t i = 0; i < folds.size(); ++i) (folds[i] == f ? s.test : s.train).push_back(static_cast<int>(i));
  return s;
}

}  // namespace clothsense::classification
