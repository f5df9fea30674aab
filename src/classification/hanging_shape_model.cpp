#include "hanging_shape_model.hpp"

#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/features/silhouette_shape.hpp"
#include "svm_json.hpp"

namespace clothsense::classification::detail {

using nlohmann::json;

namespace {

// The groups of x, in order, with their lengths for the default descriptor options.
std::vector<std::pair<int, double>> groups(const HangingShapeOptions& o) {
  const features::SilhouetteShapeOptions s;
  return {{s.hog_size(), o.hog_weight},
          {s.profile_bins + s.column_bins, o.profile_weight},
          {3, o.scalar_weight},
          {s.fourier_terms, o.fourier_weight},
          {s.hog_size(), o.gray_hog_weight},
          {2, o.size_weight}};
}

int input_size() {
  const features::SilhouetteShapeOptions s;
  return s.size() + s.hog_size() + 2;
}

}  // namespace

Eigen::VectorXd hanging_shape_input(const features::SilhouetteFeatures& view) {
  if (view.empty()) return {};
  const features::SilhouetteShapeOptions so;
  if (static_cast<int>(view.shape.size()) != so.size() || static_cast<int>(view.gray_hog.size()) != so.hog_size())
    throw Error("hanging shape model", "view has a shape descriptor of " + std::to_string(view.shape.size()) + " + " +
                                           std::to_string(view.gray_hog.size()) + " values, expected " +
                                           std::to_string(so.size()) + " + " + std::to_string(so.hog_size()));
  Eigen::VectorXd x(input_size());
  Eigen::Index k = 0;
  for (double v : view.shape) x(k++) = v;
  for (double v : view.gray_hog) x(k++) = v;
  x(input_size() - 2) = std::log(view.area_px);
  x(input_size() - 1) = view.eccentricity;
  return x;
}

HangingShapeModel HangingShapeModel::train(const std::vector<features::SilhouetteFeatures>& views,
                                           const std::vector<HangingViewLabel>& labels,
                                           const HangingShapeOptions& options, const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("hanging shape options", *e);
  if (views.size() != labels.size()) throw Error("hanging shape model", "labels and views differ in count");
  HangingShapeModel m;
  std::vector<int> rows;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (!views[i].empty()) {
      rows.push_back(static_cast<int>(i));
      if (std::find(m.categories_.begin(), m.categories_.end(), labels[i].category) == m.categories_.end())
        m.categories_.push_back(labels[i].category);
    }
  std::sort(m.categories_.begin(), m.categories_.end());
  if (m.categories_.size() < 2)
    throw Error("hanging shape model", "need non-empty views of at least two categories");
  const int d = input_size();
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), d);
  for (std::size_t r = 0; r < rows.size(); ++r)
    X.row(static_cast<Eigen::Index>(r)) = hanging_shape_input(views[static_cast<std::size_t>(rows[r])]).transpose();
  m.mean_ = X.colwise().mean().transpose();
  m.scale_.resize(d);
  int k = 0;
  double total_weight = 0;
  for (const auto& [dim, weight] : groups(options)) {
    total_weight += weight;
    for (int i = 0; i < dim; ++i, ++k) {
      const double sd = std::sqrt((X.col(k).array() - m.mean_(k)).square().mean());
      m.scale_(k) = (sd > 1e-12 ? 1.0 / sd : 0.0) * std::sqrt(weight / dim);
    }
  }
  m.training_ = (X.rowwise() - m.mean_.transpose()).array().rowwise() * m.scale_.transpose().array();
  SvmOptions so;
  so.C = options.C;
  // E||x - x'||² ≈ 2 Σ_g weight_g on the weighted standardised values: γ = gamma_factor / that.
  so.gamma = options.gamma_factor / (2.0 * std::max(total_weight, 1e-12));
  so.balance_classes = true;
  so.probability = true;
  so.seed = options.seed;
  for (std::size_t c = 0; c < m.categories_.size(); ++c) {
    core::report(progress, "shape SVMs", c, m.categories_.size());
    std::vector<bool> y;
    for (int r : rows) y.push_back(labels[static_cast<std::size_t>(r)].category == m.categories_[c]);
    m.svms_.push_back(BinarySvm::train(m.training_, y, so));
  }
  core::report(progress, "shape SVMs", m.categories_.size(), m.categories_.size());
  return m;
}

Eigen::VectorXd HangingShapeModel::input(const features::SilhouetteFeatures& view) const {
  const Eigen::VectorXd x = hanging_shape_input(view);
  return (x - mean_).cwiseProduct(scale_);
}

std::vector<double> HangingShapeModel::probabilities(const features::SilhouetteFeatures& view) const {
  const std::size_t n = categories_.size();
  std::vector<double> p(n, 1.0 / static_cast<double>(n));
  if (view.empty()) return p;
  const Eigen::VectorXd x = input(view);
  double sum = 0;
  for (std::size_t c = 0; c < n; ++c) sum += p[c] = std::max(svms_[c].probability(x), 1e-12);
  for (double& v : p) v /= sum;
  return p;
}

json HangingShapeModel::to_json() const {
  json svms = json::array();
  for (const BinarySvm& s : svms_) svms.push_back(svm_to_json(s, /*support_vectors_as_indices=*/true));
  return {{"categories", categories_},
          {"input_size", input_size()},
          {"mean", vector_to_json(mean_)},
          {"scale", vector_to_json(scale_)},
          {"training_rows", matrix_to_json(training_)},
          {"svms", svms}};
}

HangingShapeModel HangingShapeModel::from_json(const json& j, const std::string& where) {
  HangingShapeModel m;
  try {
    m.categories_ = j.at("categories").get<std::vector<std::string>>();
    const int d = core::json_integer<int>(j.at("input_size"), where, "shape_model.input_size");
    if (d != input_size())
      throw Error(where, "shape model input_size " + std::to_string(d) + " does not match this build's " +
                             std::to_string(input_size()));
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
