#pragma once
/// \file lying_training.hpp
/// A labelled lying dataset read for training and evaluation, and the L-C-S-H model trained on all of it: what
/// `clothsense classify lying` and the Python module do with a dataset folder.

#include <cstdint>
#include <string>
#include <vector>

#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/classification/lying_shape_classifier.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/progress.hpp"

namespace clothsense::classification {

/// The articles of the wanted categories and every instance's low-level features.
struct LyingData {
  core::DatasetIndex index;
  std::vector<LyingArticle> articles;
  std::vector<features::InstanceFeatures> features;     ///< one per item of the articles, in article order
  std::vector<const features::InstanceFeatures*> by_item;  ///< per index item; null for items not read
  /// The features of the article's instances.
  std::vector<const features::InstanceFeatures*> instances(const LyingArticle& a) const;
};

/// Reads dataset folder `dir` (index.json): the articles of `wanted` categories (empty = all) and their instances'
/// features, cached in `cache_dir` when it is not empty. Throws clothsense::Error when no article is left.
LyingData load_lying_data(const std::string& dir, const std::vector<std::string>& wanted, const std::string& cache_dir,
                          const core::ProgressFn& progress = {});

/// What the outline SVM needs of a dataset: the articles of `wanted` categories (empty = all) and each article's
/// instances' features::lying_shape (shapes[a][i] = instance i of articles[a]).
struct LyingOutlineData {
  core::DatasetIndex index;
  std::vector<LyingArticle> articles;
  std::vector<std::vector<features::LyingShape>> shapes;
  /// The article's non-empty instances.
  std::vector<const features::LyingShape*> instances(std::size_t article) const;
};
/// Reads dataset folder `dir` (index.json) as load_lying_data, computing outlines instead of the low-level features.
/// Throws clothsense::Error when no article is left.
LyingOutlineData load_lying_outlines(const std::string& dir, const std::vector<std::string>& wanted,
                                     const core::ProgressFn& progress = {});
/// The outline SVM trained on every instance of `data`'s articles of `categories`.
LyingShapeClassifier train_lying_outline_model(const LyingOutlineData& data, const std::vector<std::string>& categories,
                                               const LyingShapeOptions& options = {}, const core::ProgressFn& progress = {});

/// The lying categories to classify: `wanted` (checked against core::lying_categories()), else those present in
/// the articles, in [Diss Table 3.1]'s order. Throws clothsense::Error with fewer than two.
std::vector<std::string> lying_categories_of(const std::vector<LyingArticle>& articles,
                                             const std::vector<std::string>& wanted);

/// Training options: `preset` (LcshOptions{} = ours, or LcshOptions::diss()) on `feature_set`, with the SVMs' inner
/// folds seeded from `seed`; `grid_search` chooses each SVM's C and gamma by inner cross-validation.
LcshOptions lying_training_options(LcshOptions preset, features::FeatureSet feature_set, std::uint64_t seed,
                                   bool grid_search);

/// Codebooks fitted on every instance, one article vector per article, and the model trained on them.
LcshModel train_lying_model(const LyingData& data, const std::vector<std::string>& categories, const LcshOptions& options,
                            const core::ProgressFn& progress = {});

}  // namespace clothsense::classification
