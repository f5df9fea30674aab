#pragma once
/// \file hanging.hpp
/// `clothsense experiment hanging`: [Diss §3.5, §3.5.1, Figs. 3.21–3.24] on the world's `hanging`
/// dataset (6 categories × 5 items × 10 grasps × 2 views; quick: 6 × 2 × 3 × 2), every protocol for
/// all eight tests of [Diss Table 3.3]:
///   image_loo             each view against all other views, as [Diss] (it may match another view of
///                         the same article)
///   train_test            3 of 5 articles per category train, 2 test, m_i from the training pairs
///   multi_view            each article against all others, all its views, D = Σ_q min_d Φ [Diss §3.5.1]
///   article_disjoint_loo  our honest leave-one-out: only views of other articles are candidates
///   views_curve           Combo A article accuracy against the number of query views
/// Writes DIR/hanging.json (results keys as named above plus `diss`), DIR/hanging.md and figures.

#include <string>

#include "clothsense/experiments/context.hpp"

namespace clothsense::experiments {

/// The experiment's own options (beside ExperimentContext).
struct HangingExperimentOptions {
  /// An existing hanging dataset folder to run on instead of generating DIR/data/hanging ("" = generate).
  std::string data;
  /// Items per category of the generated dataset, 0 or in [2, 1000]; unset or 0 = 5 as [Diss] (a reduced protocol).
  std::optional<int> items;
  /// Grasps per item of the generated dataset, in [0, 1000]; unset or 0 = 10 as [Diss] (a reduced protocol).
  std::optional<int> grasps;
  /// Beyond [Diss]: items per category of a separate training set of other articles (the world's `hanging` dataset
  /// from a seed of its own), on which the shape SVM is trained and then scored on every view of the protocol's
  /// dataset; unset = 40 (quick 2), 0 = no training set.
  std::optional<int> train_items;
  /// Grasps per item of that training set, in [1, 1000]; unset = 2 (quick 1).
  std::optional<int> train_grasps;
  std::optional<std::string> validate() const;  ///< nullopt = valid
  nlohmann::json to_json() const;
  std::string flags() const;  ///< the options that were set, as command-line flags
};

/// Generates (or reuses) the dataset under data_dir(ctx, "hanging") (or uses options.data) and runs the
/// experiment on it.
void run_hanging_experiment(const ExperimentContext& ctx, const HangingExperimentOptions& options = {});

/// The experiment on an existing `hanging` dataset folder (an index.json as the world writes it).
/// Throws clothsense::Error when the folder is not a dataset with at least two articles per category.
void run_hanging_experiment_on(const std::string& dataset_dir, const ExperimentContext& ctx);
/// The same with the options the report records, `generation_s` (the dataset's generation time, < 0 = not
/// generated here) and `train_dir`: a `hanging` dataset of other articles on which the shape SVM is trained and
/// scored on every view of `dataset_dir` (results key `shape_svm_trained`; "" = none).
void run_hanging_experiment_on(const std::string& dataset_dir, const ExperimentContext& ctx,
                               const HangingExperimentOptions& options, double generation_s,
                               const std::string& train_dir = {});

}  // namespace clothsense::experiments
