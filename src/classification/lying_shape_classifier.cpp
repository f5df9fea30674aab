#include "clothsense/classification/lying_shape_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "clothsense/core/error.hpp"
#include "grouped_svm.hpp"

namespace clothsense::classification {

std::optional<std::string> LyingShapeOptions::validate() const {
  if (!(C > 0) || !std::isfinite(C)) return "C must be positive";
  if (!(gamma_factor > 0) || !std::isfinite(gamma_factor)) return "gamma_factor must be positive";
  for (double w : {hog_weight, profile_weight, scalar_weight, fourier_weight, gray_hog_weight, size_weight, border_weight})
    if (!(w >= 0) || !std::isfinite(w)) return "group weights must be >= 0";
  if (!(probability_floor > 0 && probability_floor < 1)) return "probability_floor must be in (0, 1)";
  return std::nullopt;
}

namespace {

// The groups of features::lying_shape_vector, in order, for the default descriptor options.
std::vector<detail::FeatureGroup> groups(const LyingShapeOptions& o) {
  std::vector<detail::FeatureGroup> g =
      detail::silhouette_groups(o.hog_weight, o.profile_weight, o.scalar_weight, o.fourier_weight, o.gray_hog_weight);
  g.push_back({3, o.size_weight});
  g.push_back({1, o.border_weight});
  return g;
}

Eigen::VectorXd input(const features::LyingShape& shape) {
  const std::vector<double> v = features::lying_shape_vector(shape);
  if (static_cast<int>(v.size()) != features::lying_shape_size())
    throw Error("lying shape classifier", "an instance has " + std::to_string(v.size()) + " shape values, expected " +
                                              std::to_string(features::lying_shape_size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

LyingShapeClassifier LyingShapeClassifier::train(const std::vector<features::LyingShape>& instances,
                                                 const std::vector<std::string>& categories,
                                                 const LyingShapeOptions& options, const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("lying shape options", *e);
  if (instances.size() != categories.size()) throw Error("lying shape classifier", "categories and instances differ in count");
  std::vector<const features::LyingShape*> rows;
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < instances.size(); ++i)
    if (!instances[i].empty()) {
      rows.push_back(&instances[i]);
      labels.push_back(categories[i]);
    }
  if (std::set<std::string>(labels.begin(), labels.end()).size() < 2)
    throw Error("lying shape classifier", "need non-empty instances of at least two categories");
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), features::lying_shape_size());
  for (std::size_t r = 0; r < rows.size(); ++r) X.row(static_cast<Eigen::Index>(r)) = input(*rows[r]).transpose();
  detail::GroupedSvmOptions so;
  so.C = options.C;
  so.gamma_factor = options.gamma_factor;
  so.seed = options.seed;
  LyingShapeClassifier c;
  c.options_ = options;
  c.svm_ = std::make_shared<const detail::GroupedSvm>(
      detail::GroupedSvm::train(X, labels, groups(options), so, "lying shape classifier", "lying shape SVMs", progress));
  return c;
}

const std::vector<std::string>& LyingShapeClassifier::categories() const {
  if (!svm_) throw Error("lying shape classifier", "not trained");
  return svm_->categories();
}

std::vector<double> LyingShapeClassifier::probabilities(const features::LyingShape& instance) const {
  const std::size_t n = categories().size();
  if (instance.empty()) return std::vector<double>(n, 1.0 / static_cast<double>(n));
  return svm_->probabilities(input(instance));
}

std::vector<double> LyingShapeClassifier::article_scores(const std::vector<const features::LyingShape*>& instances) const {
  std::vector<double> score(categories().size(), 0.0);
  for (const features::LyingShape* s : instances) {
    const std::vector<double> p = probabilities(*s);
    for (std::size_t c = 0; c < score.size(); ++c) score[c] += std::log(std::max(p[c], options_.probability_floor));
  }
  return score;
}

const std::string& LyingShapeClassifier::classify(const std::vector<const features::LyingShape*>& instances) const {
  if (instances.empty()) throw Error("lying shape classifier", "an article needs at least one instance");
  const std::vector<double> s = article_scores(instances);
  return categories()[static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin())];
}

}  // namespace clothsense::classification
