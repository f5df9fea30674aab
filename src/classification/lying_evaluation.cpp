#include "clothsense/classification/lying_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clothsense/classification/cross_validation.hpp"
#include "clothsense/core/error.hpp"

namespace clothsense::classification {

std::vector<int> lying_article_folds(const core::DatasetIndex& index, const std::vector<LyingArticle>& articles,
                                     const CrossValidationOptions& options) {
  const auto& names = core::lying_categories();
  std::vector<CvSample> samples;
  std::vector<int> sample_article;
  for (std::size_t a = 0; a < articles.size(); ++a) {
    const int cat = static_cast<int>(std::find(names.begin(), names.end(), articles[a].category) - names.begin());
    if (cat >= static_cast<int>(names.size())) throw Error("lying_article_folds", "unknown lying category " + articles[a].category);
    for (int i : articles[a].items) {
      samples.push_back({index.items.at(static_cast<std::size_t>(i)).id, articles[a].article, cat, articles[a].characteristics});
      sample_article.push_back(static_cast<int>(a));
    }
  }
  const std::vector<int> folds = assign_folds(samples, options);  // checks article-disjointness on the ids
  std::vector<int> out(articles.size(), -1);
  for (std::size_t s = 0; s < samples.size(); ++s) out[static_cast<std::size_t>(sample_article[s])] = folds[s];
  return out;
}

std::vector<Eigen::MatrixXd> fold_article_vectors(const std::vector<LyingArticle>& articles,
                                                  const std::vector<const features::InstanceFeatures*>& instances,
                                                  const std::vector<int>& article_fold, int folds,
                                                  const features::ArticleFeatureOptions& options,
                                                  const core::ProgressFn& progress) {
  if (article_fold.size() != articles.size()) throw Error("fold_article_vectors", "one fold per article needed");
  auto instance = [&](int item) {
    if (item < 0 || static_cast<std::size_t>(item) >= instances.size() || !instances[static_cast<std::size_t>(item)])
      throw Error("fold_article_vectors", "no instance features for item " + std::to_string(item));
    return instances[static_cast<std::size_t>(item)];
  };
  std::vector<Eigen::MatrixXd> out;
  for (int f = 0; f < folds; ++f) {
    core::report(progress, "codebooks and article vectors", static_cast<std::size_t>(f), static_cast<std::size_t>(folds));
    std::vector<const features::InstanceFeatures*> training;
    for (std::size_t a = 0; a < articles.size(); ++a)
      if (article_fold[a] != f)
        for (int i : articles[a].items) training.push_back(instance(i));
    // [Diss §3.3.4.3] codebooks from the training set only: the test fold's descriptors are not seen.
    features::ArticleFeatureBuilder builder(options);
    builder.fit(training);
    Eigen::MatrixXd V(static_cast<Eigen::Index>(articles.size()), features::kLowLevelSize);
    for (std::size_t a = 0; a < articles.size(); ++a) {
      std::vector<const features::InstanceFeatures*> inst;
      for (int i : articles[a].items) inst.push_back(instance(i));
      V.row(static_cast<Eigen::Index>(a)) = to_eigen(builder.article_vector(inst)).transpose();
    }
    out.push_back(std::move(V));
  }
  core::report(progress, "codebooks and article vectors", static_cast<std::size_t>(folds), static_cast<std::size_t>(folds));
  return out;
}

LyingCvResult cross_validate_lying(const std::vector<std::string>& categories, const std::vector<LyingArticle>& articles,
                                   const std::vector<int>& article_fold, const std::vector<Eigen::MatrixXd>& fold_vectors,
                                   const LcshOptions& options, const core::ProgressFn& progress) {
  if (article_fold.size() != articles.size()) throw Error("cross_validate_lying", "one fold per article needed");
  const int folds = static_cast<int>(fold_vectors.size());
  for (const Eigen::MatrixXd& V : fold_vectors)
    if (V.rows() != static_cast<Eigen::Index>(articles.size()) || V.cols() != features::kLowLevelSize)
      throw Error("cross_validate_lying", "fold vectors must be articles × " + std::to_string(features::kLowLevelSize));
  const int K = static_cast<int>(categories.size());
  std::vector<int> label(articles.size(), -1);
  for (std::size_t a = 0; a < articles.size(); ++a) {
    const auto it = std::find(categories.begin(), categories.end(), articles[a].category);
    if (it != categories.end()) label[a] = static_cast<int>(it - categories.begin());
  }
  LyingCvResult r;
  r.categories = categories;
  r.confusion_baseline = r.confusion_lch = r.confusion_lcsh = Eigen::MatrixXd::Zero(K, K);
  for (int f = 0; f < folds; ++f) {
    core::report(progress, "cross-validation folds", static_cast<std::size_t>(f), static_cast<std::size_t>(folds));
    std::vector<int> train, test;
    for (std::size_t a = 0; a < articles.size(); ++a) {
      if (label[a] < 0) continue;
      if (article_fold[a] < 0 || article_fold[a] >= folds) throw Error("cross_validate_lying", "fold out of range");
      (article_fold[a] == f ? test : train).push_back(static_cast<int>(a));
    }
    if (test.empty()) {
      r.curves.emplace_back();
      continue;
    }
    if (train.empty()) throw Error("cross_validate_lying", "fold " + std::to_string(f) + " leaves no training article");
    Eigen::MatrixXd X(static_cast<Eigen::Index>(train.size()), features::kLowLevelSize);
    std::vector<int> y;
    std::vector<core::Characteristics> c;
    for (std::size_t t = 0; t < train.size(); ++t) {
      X.row(static_cast<Eigen::Index>(t)) = fold_vectors[static_cast<std::size_t>(f)].row(train[t]);
      y.push_back(label[static_cast<std::size_t>(train[t])]);
      c.push_back(articles[static_cast<std::size_t>(train[t])].characteristics);
    }
    const LcshModel model = LcshModel::train(categories, X, y, c, options);
    r.curves.push_back(model.selection_curves());
    for (int a : test) {
      const LcshPrediction p = model.predict(fold_vectors[static_cast<std::size_t>(f)].row(a).transpose());
      const int t = label[static_cast<std::size_t>(a)];
      if (p.category_baseline >= 0) r.confusion_baseline(t, p.category_baseline) += 1;
      r.confusion_lch(t, p.category_lch) += 1;
      r.confusion_lcsh(t, p.category) += 1;
      r.count_characteristics(articles[static_cast<std::size_t>(a)].characteristics, p.characteristics.present);
      ++r.tested_articles;
    }
  }
  core::report(progress, "cross-validation folds", static_cast<std::size_t>(folds), static_cast<std::size_t>(folds));
  return r;
}

Eigen::MatrixXd row_normalised(const Eigen::MatrixXd& counts) {
  Eigen::MatrixXd out = counts;
  for (int r = 0; r < counts.rows(); ++r) {
    const double s = counts.row(r).sum();
    if (s > 0) out.row(r) /= s;
  }
  return out;
}

double mean_tpr(const Eigen::MatrixXd& counts) {
  double s = 0;
  int n = 0;
  for (int r = 0; r < counts.rows(); ++r) {
    const double row = counts.row(r).sum();
    if (row <= 0) continue;
    s += counts(r, r) / row;  // TPR_w
    ++n;
  }
  return n > 0 ? s / n : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace clothsense::classification
