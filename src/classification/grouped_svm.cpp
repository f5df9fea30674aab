#include "grouped_svm.hpp"

#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/features/silhouette_shape.hpp"
#include "svm_json.hpp"

namespace clothsense::classification::detail {

using nlohmann::json;

std::vector<FeatureGroup> silhouette_groups(double hog, double profile, double scalar, double fourier, double gray_hog) {
  const features::SilhouetteShapeOptions s;
  return {{s.hog_size(), hog},
          {s.profile_bins + s.column_bins, profile},
          {3, scalar},
          {s.fourier_terms, fourier},
          {s.hog_size(), gray_hog}};
}

GroupScaling GroupScaling::fit(const Eigen::MatrixXd& X, const std::vector<FeatureGroup>& groups, const std::string& what) {
  int columns = 0;
  for (const FeatureGroup& g : groups) columns += g.size;
  if (columns != X.cols())
    throw Error(what, "groups cover " + std::to_string(columns) + " values, rows have " + std::to_string(X.cols()));
  GroupScaling s;
  s.mean = X.colwise().mean().transpose();
  s.scale.resize(X.cols());
  int k = 0;
  for (const FeatureGroup& g : groups) {
    s.total_weight += g.weight;
    for (int i = 0; i < g.size; ++i, ++k) {
      const double sd = std::sqrt((X.col(k).array() - s.mean(k)).square().mean());
      s.scale(k) = (sd > 1e-12 ? 1.0 / sd : 0.0) * std::sqrt(g.weight / g.size);
    }
  }
  return s;
}

GroupedSvm GroupedSvm::train(const Eigen::MatrixXd& X, const std::vector<std::string>& labels,
                             const std::vector<FeatureGroup>& groups, const GroupedSvmOptions& options,
                             const std::string& what, const std::string& stage, const core::ProgressFn& progress) {
  if (static_cast<std::size_t>(X.rows()) != labels.size()) throw Error(what, "labels and rows differ in count");
  const GroupScaling scaling = GroupScaling::fit(X, groups, what);
  GroupedSvm m;
  for (const std::string& l : labels)
    if (std::find(m.categories_.begin(), m.categories_.end(), l) == m.categories_.end()) m.categories_.push_back(l);
  std::sort(m.categories_.begin(), m.categories_.end());
  if (m.categories_.size() < 2) throw Error(what, "need rows of at least two categories");
  m.mean_ = scaling.mean;
  m.scale_ = scaling.scale;
  const double total_weight = scaling.total_weight;
  m.training_ = scaling.apply(X);
  SvmOptions so;
  so.C = options.C;
  so.gamma = options.gamma_factor / (2.0 * std::max(total_weight, 1e-12));
  so.balance_classes = true;
  so.probability = true;
  so.seed = options.seed;
  for (std::size_t c = 0; c < m.categories_.size(); ++c) {
    core::report(progress, stage, c, m.categories_.size());
    std::vector<bool> y;
    for (const std::string& l : labels) y.push_back(l == m.categories_[c]);
    m.svms_.push_back(BinarySvm::train(m.training_, y, so));
  }
  core::report(progress, stage, m.categories_.size(), m.categories_.size());
  return m;
}

std::vector<double> GroupedSvm::probabilities(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd z = (x - mean_).cwiseProduct(scale_);
  std::vector<double> p(categories_.size());
  double sum = 0;
  for (std::size_t c = 0; c < p.size(); ++c) sum += p[c] = std::max(svms_[c].probability(z), 1e-12);
  for (double& v : p) v /= sum;
  return p;
}

json GroupedSvm::to_json() const {
  json svms = json::array();
  for (const BinarySvm& s : svms_) svms.push_back(svm_to_json(s, /*support_vectors_as_indices=*/true));
  return {{"categories", categories_},
          {"input_size", input_size()},
          {"mean", vector_to_json(mean_)},
          {"scale", vector_to_json(scale_)},
          {"training_rows", matrix_to_json(training_)},
          {"svms", svms}};
}

GroupedSvm GroupedSvm::from_json(const json& j, int expected_input_size, const std::string& where) {
  GroupedSvm m;
  try {
    m.categories_ = j.at("categories").get<std::vector<std::string>>();
    const int d = core::json_integer<int>(j.at("input_size"), where, "shape_model.input_size");
    if (d != expected_input_size)
      throw Error(where, "shape model input_size " + std::to_string(d) + " does not match this build's " +
                             std::to_string(expected_input_size));
    m.mean_ = vector_from_json(j.at("mean"), where);
    m.scale_ = vector_from_json(j.at("scale"), where);
    m.training_ = matrix_from_json(j.at("training_rows"), where);
    if (m.mean_.size() != d || m.scale_.size() != d || m.training_.cols() != d)
      throw Error(where, "shape model vectors do not have input_size values");
    for (const json& s : j.at("svms")) m.svms_.push_back(svm_from_json(s, &m.training_, where));
    if (m.svms_.size() != m.categories_.size() || m.categories_.size() < 2)
      throw Error(where, "shape model needs one SVM per category and at least two categories");
  } catch (const json::exception& e) {
    throw Error(where, std::string("malformed shape model: ") + e.what());
  }
  return m;
}

}  // namespace clothsense::classification::detail
