#pragma once
// Private: the learned hanging classifier behind HangingClassifierOptions::test = "shape_svm" (ours,
// not in [Diss]). Each view becomes x = [features::silhouette_shape_descriptor, silhouette_gray_hog,
// log a, e], classified by a GroupedSvm (grouped_svm.hpp) whose groups are HOG, profiles,
// aspect/extent/solidity, Fourier, grey HOG and size, weighted by HangingShapeOptions.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_classifier.hpp"
#include "grouped_svm.hpp"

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
  const std::vector<std::string>& categories() const { return svm_.categories(); }

  nlohmann::json to_json() const;
  static HangingShapeModel from_json(const nlohmann::json& j, const std::string& where);

 private:
  GroupedSvm svm_;
};

/// x = [shape descriptor, grey HOG, log a, e] of a view (unstandardised); empty for an empty view.
Eigen::VectorXd hanging_shape_input(const features::SilhouetteFeatures& view);

}  // namespace clothsense::classification::detail
