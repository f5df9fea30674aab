#pragma once
// Private: the learned hanging classifier behind HangingClassifierOptions::test = "shape_svm" (ours,
// not in [Diss]). Each view becomes x = [features::silhouette_shape_descriptor, silhouette_gray_hog,
// log a, e]; every value is standardised over the training views and each group of values (HOG,
// profiles, aspect/extent/solidity, Fourier, grey HOG, size) scaled by sqrt(weight_g / dim_g), so each group adds about 2 weight_g to
// E||x - x'||²; one RBF C-SVC per category against the rest (class-balanced C, Platt probabilities,
// [Chang01]); the per-category probabilities are renormalised to sum to one.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/svm.hpp"

namespace clothsense::classification::detail {

class HangingShapeModel {
 public:
  /// Trains on the non-empty views of `views` (labels index-aligned). Throws clothsense::Error when
  /// fewer than two categories have a non-empty view.
  static HangingShapeModel train(const std::vector<features::SilhouetteFeatures>& views,
                                 const std::vector<HangingViewLabel>& labels, const HangingShapeOptions& options,
                                 const core::ProgressFn& progress = {});
  /// P(category | view) in categories() order, summing to 1; uniform for an empty view. Throws
  /// clothsense::Error when the view's descriptor has the wrong length.
  std::vector<double> probabilities(const features::SilhouetteFeatures& view) const;
  const std::vector<std::string>& categories() const { return categories_; }

  nlohmann::json to_json() const;
  static HangingShapeModel from_json(const nlohmann::json& j, const std::string& where);

 private:
  Eigen::VectorXd input(const features::SilhouetteFeatures& view) const;  // standardised, weighted x

  std::vector<std::string> categories_;
  Eigen::VectorXd mean_, scale_;  // x' = (x - mean) .* scale
  Eigen::MatrixXd training_;      // standardised training rows (the SVMs' support vectors index into it)
  std::vector<BinarySvm> svms_;   // one per category, against the rest
};

/// x = [shape descriptor, grey HOG, log a, e] of a view (unstandardised); empty for an empty view.
Eigen::VectorXd hanging_shape_input(const features::SilhouetteFeatures& view);

}  // namespace clothsense::classification::detail
