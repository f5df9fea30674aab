#pragma once
/// \file lying_evaluation.hpp
/// Cross-validated evaluation of the lying classifier [Diss §3.6]: article-disjoint folds
/// (cross_validation.hpp), per fold the low-level codebooks fitted on the training articles only,
/// then the baseline, L-C-H and L-C-S-H trained on the training articles and scored on the test
/// articles; confusion matrices over all folds (every article tested exactly once).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "clothsense/classification/cross_validation.hpp"
#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/features/low_level.hpp"

namespace clothsense::classification {

/// Fold of every article (cross_validation.hpp's assign_folds over the articles' instances, with
/// the item ids of `index`, categories = lying categories).
std::vector<int> lying_article_folds(const core::DatasetIndex& index, const std::vector<LyingArticle>& articles,
                                     const CrossValidationOptions& options);

/// For every fold f: an ArticleFeatureBuilder fitted on the instances of the articles not in f,
/// and the full low-level vector (features::kLowLevelSize) of every article built with it.
/// `instances[i]` are the features of index item i (only the articles' items are read).
/// Returns one articles × 534 matrix per fold (row a = articles[a]).
std::vector<Eigen::MatrixXd> fold_article_vectors(const std::vector<LyingArticle>& articles,
                                                  const std::vector<const features::InstanceFeatures*>& instances,
                                                  const std::vector<int>& article_fold, int folds,
                                                  const features::ArticleFeatureOptions& options,
                                                  const core::ProgressFn& progress = {});

struct LyingCvResult {
  std::vector<std::string> categories;   ///< rows / columns of the matrices
  Eigen::MatrixXd confusion_baseline;    ///< counts: row = true category, column = predicted
  Eigen::MatrixXd confusion_lch;
  Eigen::MatrixXd confusion_lcsh;
  std::array<int, core::kCharacteristicCount> characteristic_correct{};  ///< test articles whose bit k was right
  std::array<int, core::kCharacteristicCount> characteristic_positives{};       ///< test articles with k
  std::array<int, core::kCharacteristicCount> characteristic_true_positives{};  ///< ... of them predicted with k
  int tested_articles = 0;
  /// Counts one test article: its true and its predicted characteristics (tested_articles is the caller's).
  void count_characteristics(const core::Characteristics& truth, const core::Characteristics& said) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(core::kCharacteristicCount); ++k) {
      characteristic_correct[k] += said.test(k) == truth.test(k);
      characteristic_positives[k] += truth.test(k);
      characteristic_true_positives[k] += truth.test(k) && said.test(k);
    }
  }
  /// curves[f][w]: fold f's selection curve of category w (empty if w had no training article).
  std::vector<std::vector<SelectionCurve>> curves;
};

/// Cross-validates on the articles whose category is in `categories` (others are left out):
/// for each fold f the model (options) is trained on those articles outside f, with vectors
/// fold_vectors[f], and tested on those in f. Throws clothsense::Error on mismatched sizes.
LyingCvResult cross_validate_lying(const std::vector<std::string>& categories, const std::vector<LyingArticle>& articles,
                                   const std::vector<int>& article_fold, const std::vector<Eigen::MatrixXd>& fold_vectors,
                                   const LcshOptions& options, const core::ProgressFn& progress = {});

/// Row-normalised confusion matrix (rows summing to 1; an empty row stays 0).
Eigen::MatrixXd row_normalised(const Eigen::MatrixXd& counts);
/// [Diss Tables 3.4-3.9] "Average TPR": the mean over categories with test articles of
/// TPR_w = counts(w, w) / sum_j counts(w, j). NaN without any article.
double mean_tpr(const Eigen::MatrixXd& counts);

}  // namespace clothsense::classification
