#pragma once
/// \file lying.hpp
/// `clothsense experiment lying`: [Diss §3.6] lying classification, Tables 3.4–3.9, 6.1 and
/// Fig. 3.25 on the simulated `lying` dataset. For the category sets 3 (shirt, dress, socks),
/// 4 (+ cloth) and 7 (+ pants, shorts, jacket) × feature sets local, global, local+global ×
/// methods baseline, L-C-H, L-C-S-H: 5-fold article-disjoint cross-validation, confusion matrices
/// and mean TPR beside [Diss]'s; per-characteristic accuracy; the selection-mask curves.
///
/// results: `summary` {method: {"3"|"4"|"7": {"local"|"global"|"local+global": mean TPR}}},
/// `confusion` (same nesting: {"categories", "matrix" row-normalised}), `characteristic_accuracy`
/// {characteristic: accuracy} (7 categories, local+global features), `diss_summary` ([Diss]
/// Table 6.1, fractions), plus `improved_summary` (our SVM settings, same nesting),
/// `characteristic_accuracy_by_features`, `selection_curves`, `diss_lch` and `dataset`; beyond [Diss],
/// `outline_svm` and `outline_svm_trained` ({summary, mean_tpr_interval_95, confusion} per category set: the
/// outline classifier on the folds alone and with the training set of other articles) and `characteristic_rates`
/// (TPR, TNR, balanced accuracy per characteristic, [Diss]'s settings and ours).
///
/// Full: [Diss Table 3.1]'s 202 articles × 5 instances. Quick: 3 articles per category (three
/// quick datasets of one article per category each) × 2 instances, smaller codebook fits.

#include "clothsense/experiments/context.hpp"

namespace clothsense::experiments {

/// Throws clothsense::Error on bad input (e.g. a dataset folder generated with other settings).
/// The experiment's own options (beside ExperimentContext).
struct LyingExperimentOptions {
  std::optional<int>
      articles;  ///< articles of the generated dataset, in [1, 100000]; unset = 202 as [Diss Table 3.1]
  std::optional<int> instances;                 ///< instances per article, in [1, 1000]; unset = 5 as [Diss]
  /// Beyond [Diss]: a training set of other articles (seed derive_seed(seed, "train"), categories in equal
  /// numbers) for the outline SVM, in [0, 100000]; unset = 140 (quick 14); 0 = none.
  std::optional<int> train_articles;
  std::optional<int> train_instances;  ///< its instances per article, in [1, 1000]; unset = 2 (quick 1)
  std::optional<std::string> validate() const;  ///< nullopt = valid
  nlohmann::json to_json() const;
  std::string flags() const;  ///< the options that were set, as command-line flags
};

void run_lying_experiment(const ExperimentContext& ctx, const LyingExperimentOptions& options = {});

}  // namespace clothsense::experiments
