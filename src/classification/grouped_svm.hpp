#pragma once
// Private: one-against-the-rest RBF SVMs over inputs made of groups of values (ours, not in [Diss]),
// shared by the learned hanging classifier (hanging_shape_model) and the lying shape classifier.
// Every value is standardised over the training rows and each group of values scaled by
// sqrt(weight_g / dim_g), so each group adds about 2 weight_g to E||x - x'||² and
// γ = gamma_factor / (2 Σ_g weight_g); one RBF C-SVC per category against the rest (class-balanced C,
// Platt probabilities, [Chang01]); the per-category probabilities are renormalised to sum to one.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clothsense/classification/svm.hpp"
#include "clothsense/core/progress.hpp"

namespace clothsense::classification::detail {

struct FeatureGroup {
  int size = 0;         ///< consecutive values of x
  double weight = 1.0;  ///< share of E||x - x'||² (0 = the group is ignored)
};

/// The groups of features::silhouette_shape_descriptor followed by features::silhouette_gray_hog (default
/// descriptor options), in order: HOG, width and height profiles, aspect/extent/solidity, Fourier magnitudes, grey
/// HOG, with these weights. The hanging and lying shape classifiers append their own groups.
std::vector<FeatureGroup> silhouette_groups(double hog, double profile, double scalar, double fourier, double gray_hog);

/// The standardisation above: x' = (x - mean) .* scale, scale = sqrt(weight_g / dim_g) / sd per value (0 for a
/// constant value), fitted on the rows of X; `total_weight` = Σ_g weight_g (E||x - x'||² ≈ 2 total_weight).
struct GroupScaling {
  Eigen::VectorXd mean, scale;
  double total_weight = 0;
  /// Throws clothsense::Error naming `what` when the groups do not cover X's columns exactly.
  static GroupScaling fit(const Eigen::MatrixXd& X, const std::vector<FeatureGroup>& groups, const std::string& what);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& X) const {
    return (X.rowwise() - mean.transpose()).array().rowwise() * scale.transpose().array();
  }
  Eigen::VectorXd apply(const Eigen::VectorXd& x) const { return (x - mean).cwiseProduct(scale); }
};

struct GroupedSvmOptions {
  double C = 4.0;             ///< soft-margin cost of each SVM (the minority side gets C n_- / n_+)
  double gamma_factor = 1.0;  ///< γ = gamma_factor / E||x - x'||² of the weighted standardised inputs
  std::uint64_t seed = 1;     ///< Platt's inner folds
};

class GroupedSvm {
 public:
  /// Trains on the rows of X (labels row-aligned; categories sorted by name). `groups` must cover
  /// X's columns exactly. `what` names the model in errors ("hanging shape model"), `stage` the
  /// progress of its SVMs ("shape SVMs").
  /// Throws clothsense::Error when fewer than two categories are given or sizes disagree.
  static GroupedSvm train(const Eigen::MatrixXd& X, const std::vector<std::string>& labels,
                          const std::vector<FeatureGroup>& groups, const GroupedSvmOptions& options,
                          const std::string& what, const std::string& stage, const core::ProgressFn& progress = {});
  /// P(category | x) in categories() order, summing to 1 (x unstandardised, input_size() values).
  std::vector<double> probabilities(const Eigen::VectorXd& x) const;
  const std::vector<std::string>& categories() const { return categories_; }
  int input_size() const { return static_cast<int>(mean_.size()); }

  /// {categories, input_size, mean, scale, training_rows, svms} (support vectors as row indices).
  nlohmann::json to_json() const;
  /// Inverse; throws clothsense::Error naming `where` on malformed input or an input size other than
  /// `expected_input_size`.
  static GroupedSvm from_json(const nlohmann::json& j, int expected_input_size, const std::string& where);

 private:
  std::vector<std::string> categories_;
  Eigen::VectorXd mean_, scale_;  // x' = (x - mean) .* scale
  Eigen::MatrixXd training_;      // standardised training rows (the SVMs' support vectors index into it)
  std::vector<BinarySvm> svms_;   // one per category, against the rest
};

}  // namespace clothsense::classification::detail
