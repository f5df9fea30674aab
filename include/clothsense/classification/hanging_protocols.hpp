#pragma once
/// \file hanging_protocols.hpp
/// The evaluation protocols of [Diss §3.5, §3.5.1] on a precomputed Φ matrix: image 1-NN (leave
/// one out, train-and-test, and our article-disjoint leave one out) and article 1-NN with the
/// multi-view article distance of interactive perception.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace clothsense::classification {

/// What a protocol needs to know about each view: who it shows.
struct HangingViewLabel {
  std::string id;        ///< unique view id (dataset item id)
  int article = -1;      ///< physical article (its views share it)
  std::string category;  ///< category name
};

/// Classification rates per category (queries of that category classified correctly / queries).
struct HangingRates {
  std::vector<std::string> categories;  ///< in the order given to the protocol
  std::vector<double> rate;             ///< per category, in [0, 1]; NaN when it had no queries
  std::vector<int> queries;             ///< number of queries per category
  double mean = 0;                      ///< mean of the per-category rates ([Diss]'s "average classification rate")
  std::vector<std::vector<int>> confusion;  ///< [true category][predicted category] counts
};

/// One decision: query → nearest neighbour (a view index for image protocols, an article id for
/// article protocols).
struct HangingDecision {
  int query = -1;
  int match = -1;        ///< -1 when no candidate was allowed
  double score = 0;      ///< Φ, or the article distance
  bool correct = false;
};

struct HangingProtocolResult {
  HangingRates rates;
  std::vector<HangingDecision> decisions;
};

/// Image 1-NN [Diss §3.3.1]: each view in `queries` takes the category of the candidate with the
/// smallest Φ (ties: the lowest index). A view is never its own candidate; with
/// `exclude_same_article` no view of the query's article is a candidate either (our honest
/// version of leave-one-out). `scores` is n×n row-major (hanging_score_matrix), S[q * n + d].
HangingProtocolResult image_nearest_neighbour(const std::vector<double>& scores, const std::vector<HangingViewLabel>& labels,
                                              const std::vector<int>& queries, const std::vector<int>& candidates,
                                              bool exclude_same_article, const std::vector<std::string>& categories);

/// Multi-view article distance [Diss §3.5.1]: "For each of the 20 images of the query article, the
/// 1-NN among the other 20 images is found; these 20 match scores are then added":
///   D(A_Q, A_D) = Σ_{q ∈ views(A_Q)} min_{d ∈ views(A_D)} Φ(q, d)
double article_distance(const std::vector<double>& scores, int n, const std::vector<int>& query_views,
                        const std::vector<int>& dataset_views);

/// Article 1-NN [Diss §3.5.1]: each query article (given by the subset of its views to use) takes the
/// category of the other article with the smallest D; candidate articles use all their views in
/// `candidate_views`. An article is never its own candidate.
HangingProtocolResult article_nearest_neighbour(const std::vector<double>& scores, const std::vector<HangingViewLabel>& labels,
                                                const std::vector<std::vector<int>>& query_articles,
                                                const std::vector<int>& candidate_views,
                                                const std::vector<std::string>& categories);

/// Per-category rates of (true category index, predicted index or -1) pairs over `categories`.
HangingRates hanging_rates(const std::vector<std::pair<int, int>>& true_predicted,
                           const std::vector<std::string>& categories);

/// Views of each article, articles in increasing id, views in increasing index.
std::vector<std::vector<int>> views_by_article(const std::vector<HangingViewLabel>& labels);

/// Train/test split of [Diss §3.5]: per category, `train_per_category` articles (3 of 5 in [Diss])
/// chosen at random with `seed` go to training, the rest to testing. Returns the training
/// articles' ids (sorted). Throws clothsense::Error when a category has fewer articles than needed.
std::vector<int> choose_training_articles(const std::vector<HangingViewLabel>& labels, int train_per_category,
                                          std::uint64_t seed);

/// The categories of the labels, in clothsense's category order (core::all_categories()).
std::vector<std::string> hanging_categories(const std::vector<HangingViewLabel>& labels);

}  // namespace clothsense::classification
