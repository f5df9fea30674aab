#include "clothsense/classification/lying_training.hpp"

#include <algorithm>

#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::classification {

std::vector<const features::InstanceFeatures*> LyingData::instances(const LyingArticle& a) const {
  std::vector<const features::InstanceFeatures*> out;
  for (int i : a.items) out.push_back(by_item[static_cast<std::size_t>(i)]);
  return out;
}

LyingData load_lying_data(const std::string& dir, const std::vector<std::string>& wanted, const std::string& cache_dir,
                          const core::ProgressFn& progress) {
  LyingData d;
  d.index = core::read_dataset_index(dir);
  core::check_dataset_kind(d.index, dir, "lying");
  std::vector<LyingArticle> all = group_lying_articles(d.index);
  for (auto& a : all)
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), a.category) != wanted.end()) d.articles.push_back(a);
  if (d.articles.empty()) throw Error(dir, "no lying article of the wanted categories");
  std::vector<int> items;
  for (const auto& a : d.articles) items.insert(items.end(), a.items.begin(), a.items.end());
  d.features = lying_instance_features(d.index, items, {}, cache_dir, progress);
  d.by_item.assign(d.index.items.size(), nullptr);
  for (std::size_t k = 0; k < items.size(); ++k) d.by_item[static_cast<std::size_t>(items[k])] = &d.features[k];
  return d;
}

LyingOutlineData load_lying_outlines(const std::string& dir, const std::vector<std::string>& wanted,
                                     const core::ProgressFn& progress) {
  LyingOutlineData d;
  d.index = core::read_dataset_index(dir);
  core::check_dataset_kind(d.index, dir, "lying");
  for (auto& a : group_lying_articles(d.index))
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), a.category) != wanted.end()) d.articles.push_back(a);
  if (d.articles.empty()) throw Error(dir, "no lying article of the wanted categories");
  std::size_t total = 0, done = 0;
  for (const auto& a : d.articles) total += a.items.size();
  for (const auto& a : d.articles) {
    std::vector<features::LyingShape> shapes;
    for (int i : a.items) {
      core::report(progress, "lying outlines", done++, total);
      const LyingInstance in = read_lying_instance(d.index.items[static_cast<std::size_t>(i)]);
      shapes.push_back(features::lying_shape(in.frame, in.mask));
    }
    d.shapes.push_back(std::move(shapes));
  }
  core::report(progress, "lying outlines", total, total);
  return d;
}

std::vector<const features::LyingShape*> LyingOutlineData::instances(std::size_t article) const {
  std::vector<const features::LyingShape*> out;
  for (const features::LyingShape& s : shapes.at(article))
    if (!s.empty()) out.push_back(&s);
  return out;
}

LyingShapeClassifier train_lying_outline_model(const LyingOutlineData& d, const std::vector<std::string>& categories,
                                               const LyingShapeOptions& options, const core::ProgressFn& progress) {
  std::vector<features::LyingShape> shapes;
  std::vector<std::string> labels;
  for (std::size_t a = 0; a < d.articles.size(); ++a)
    if (std::find(categories.begin(), categories.end(), d.articles[a].category) != categories.end())
      for (const features::LyingShape& s : d.shapes[a]) {
        shapes.push_back(s);
        labels.push_back(d.articles[a].category);
      }
  return LyingShapeClassifier::train(shapes, labels, options, progress);
}

std::vector<std::string> lying_categories_of(const std::vector<LyingArticle>& articles,
                                             const std::vector<std::string>& wanted) {
  std::vector<std::string> out;
  const auto& all = core::lying_categories();
  for (const std::string& c : wanted)
    if (std::find(all.begin(), all.end(), c) == all.end()) throw Error("--categories", "unknown lying category '" + c + "'");
  for (const std::string& c : all) {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), c) == wanted.end()) continue;
    if (std::any_of(articles.begin(), articles.end(), [&](const auto& a) { return a.category == c; })) out.push_back(c);
  }
  if (out.size() < 2) throw Error("classify lying", "need articles of at least two categories, found " + std::to_string(out.size()));
  return out;
}

LcshOptions lying_training_options(LcshOptions o, features::FeatureSet feature_set, std::uint64_t seed,
                                   bool grid_search) {
  o.feature_set = feature_set;
  o.characteristic_svm.seed = core::derive_seed(seed, 11);
  o.baseline_svm.seed = core::derive_seed(seed, 12);
  for (SvmOptions* s : {&o.characteristic_svm, &o.baseline_svm}) s->grid_search = grid_search;
  return o;
}

LcshModel train_lying_model(const LyingData& d, const std::vector<std::string>& cats, const LcshOptions& options,
                            const core::ProgressFn& progress) {
  std::vector<const features::InstanceFeatures*> all;
  for (const auto& art : d.articles)
    for (const auto* f : d.instances(art)) all.push_back(f);
  features::ArticleFeatureBuilder builder;
  builder.fit(all);  // codebooks from the training set (here: all of it)
  Eigen::MatrixXd X(static_cast<Eigen::Index>(d.articles.size()), features::kLowLevelSize);
  std::vector<int> y;
  std::vector<core::Characteristics> c;
  for (std::size_t i = 0; i < d.articles.size(); ++i) {
    X.row(static_cast<Eigen::Index>(i)) = to_eigen(builder.article_vector(d.instances(d.articles[i]))).transpose();
    y.push_back(static_cast<int>(std::find(cats.begin(), cats.end(), d.articles[i].category) - cats.begin()));
    c.push_back(d.articles[i].characteristics);
  }
  LcshModel m = LcshModel::train(cats, X, y, c, options, progress);
  m.set_feature_builder(std::move(builder));
  return m;
}

}  // namespace clothsense::classification
