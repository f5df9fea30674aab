#include "hanging_shape_model.hpp"

#include <set>

#include "clothsense/core/error.hpp"
#include "clothsense/features/silhouette_shape.hpp"

namespace clothsense::classification::detail {

using nlohmann::json;

namespace {

// The groups of x, in order, with their lengths for the default descriptor options.
std::vector<FeatureGroup> groups(const HangingShapeOptions& o) {
  std::vector<FeatureGroup> g =
      silhouette_groups(o.hog_weight, o.profile_weight, o.scalar_weight, o.fourier_weight, o.gray_hog_weight);
  g.push_back({2, o.size_weight});
  return g;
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
  std::vector<int> rows;
  std::vector<std::string> row_labels;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (!views[i].empty()) {
      rows.push_back(static_cast<int>(i));
      row_labels.push_back(labels[i].category);
    }
  if (std::set<std::string>(row_labels.begin(), row_labels.end()).size() < 2)
    throw Error("hanging shape model", "need non-empty views of at least two categories");
  Eigen::MatrixXd X(static_cast<Eigen::Index>(rows.size()), input_size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    X.row(static_cast<Eigen::Index>(r)) = hanging_shape_input(views[static_cast<std::size_t>(rows[r])]).transpose();
  GroupedSvmOptions so;
  so.C = options.C;
  so.gamma_factor = options.gamma_factor;
  so.seed = options.seed;
  HangingShapeModel m;
  m.svm_ = GroupedSvm::train(X, row_labels, groups(options), so, "hanging shape model", "shape SVMs", progress);
  return m;
}

std::vector<double> HangingShapeModel::probabilities(const features::SilhouetteFeatures& view) const {
  const std::size_t n = categories().size();
  if (view.empty()) return std::vector<double>(n, 1.0 / static_cast<double>(n));
  return svm_.probabilities(hanging_shape_input(view));
}

json HangingShapeModel::to_json() const { return svm_.to_json(); }

HangingShapeModel HangingShapeModel::from_json(const json& j, const std::string& where) {
  HangingShapeModel m;
  m.svm_ = GroupedSvm::from_json(j, input_size(), where);
  return m;
}

}  // namespace clothsense::classification::detail
