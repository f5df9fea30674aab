#pragma once
/// \file cross_validation.hpp
/// 5-fold cross-validation of [Diss §3.6.1]: 80 % of the articles with and 80 % of those without
/// each characteristic / in each category train, the rest test, "five equally-sized groups that
/// share the same amount of characteristics and same amount of categories". All instances (views)
/// of one article go to the same fold (article-disjoint), so no test article is ever seen in training.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/clothing.hpp"

namespace clothsense::classification {

/// One sample to split: an instance of an article (several samples may share an article).
struct CvSample {
  std::string id;      ///< unique sample id (e.g. the dataset item id)
  int article = -1;    ///< article id; samples with the same article always share a fold
  int category = -1;   ///< category index (any labelling, >= 0)
  core::Characteristics characteristics;
};

struct CrossValidationOptions {
  int folds = 5;               ///< [Diss §3.6.1]
  std::uint64_t seed = 1;      ///< order of articles with equal keys
  std::optional<std::string> validate() const;
};

/// Fold (0 … folds-1) of every sample. Articles are dealt category by category (categories in
/// index order, articles of a category in a seeded shuffle with the rarest characteristics first)
/// to the fold that holds the fewest articles of that category, ties broken by the fewest articles
/// sharing this article's characteristics, then by the fewest articles overall, then the lowest
/// fold; then articles of one category swap folds while that evens out the characteristics
/// (sum over characteristics and folds of the squared deviation from the per-fold mean). So every
/// category's articles spread over the folds with counts differing by at most one, and each
/// characteristic's as evenly as that allows.
/// Throws clothsense::Error on invalid options, a duplicate sample id, a sample without an article
/// or category, or samples of one article with different categories or characteristics.
std::vector<int> assign_folds(const std::vector<CvSample>& samples, const CrossValidationOptions& options);

/// Checks (on the ids) that no article has samples in two folds; throws clothsense::Error naming
/// the article and two of its sample ids otherwise. assign_folds runs it on its own result.
void check_article_disjoint(const std::vector<CvSample>& samples, const std::vector<int>& folds);

/// Indices of the samples in fold `f` (test) and in every other fold (train).
struct FoldSplit {
  std::vector<int> train, test;
};
FoldSplit fold_split(const std::vector<int>& folds, int f);

}  // namespace clothsense::classification
