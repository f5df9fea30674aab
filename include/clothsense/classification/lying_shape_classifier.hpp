#pragma once
/// \file lying_shape_classifier.hpp
/// Lying garments classified by their outline (ours, not in [Diss]): each instance's
/// features::lying_shape (the turned outline's HOG, profiles and Fourier magnitudes, the grey image's
/// HOG inside it, the size in metres, the share on the image border) into one RBF SVM per category
/// against the rest (class-balanced C, Platt probabilities); an article's score of category c is
/// Σ_instances log max(P(c | instance), probability_floor), the highest wins. Beside [Diss §3.6]'s
/// L-C-S-H and its baseline in the lying experiment.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/classification/svm.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/features/lying_shape.hpp"

namespace clothsense::classification {

namespace detail {
class GroupedSvm;
struct GroupScaling;
}

struct LyingShapeOptions {
  double C = 8.0;             ///< soft-margin cost of each SVM (the minority side gets C n_- / n_+)
  double gamma_factor = 1.0;  ///< γ = gamma_factor / E||x - x'||² of the weighted standardised inputs
  /// Group weights (each group adds about 2 weight to E||x - x'||²).
  double hog_weight = 1.0, profile_weight = 1.0, scalar_weight = 1.0, fourier_weight = 1.0;
  double gray_hog_weight = 1.0;
  double size_weight = 3.0;    ///< log area, log major and minor axis [m]
  double border_weight = 1.0;  ///< share of the outline on the image border
  double color_weight = 0.0;   ///< the colour histogram (0: the category is told by shape alone)
  double texture_weight = 0.0;  ///< the texture block (features::LyingShape::texture)
  double probability_floor = 1e-3;  ///< P raised to this before the log when instances are fused
  std::uint64_t seed = 1;           ///< Platt's inner folds
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

class LyingShapeClassifier {
 public:
  /// Trains on the non-empty `instances` (categories index-aligned). Throws clothsense::Error on
  /// invalid options, a count mismatch, or fewer than two categories.
  static LyingShapeClassifier train(const std::vector<features::LyingShape>& instances,
                                    const std::vector<std::string>& categories, const LyingShapeOptions& options = {},
                                    const core::ProgressFn& progress = {});
  /// The categories, sorted by name.
  const std::vector<std::string>& categories() const;
  /// P(category | instance) in categories() order, summing to 1; uniform for an empty shape.
  std::vector<double> probabilities(const features::LyingShape& instance) const;
  /// Per category, Σ log max(P, floor) over the article's instances (higher is better).
  std::vector<double> article_scores(const std::vector<const features::LyingShape*>& instances) const;
  /// The category of the highest article score (the first in categories() order on a tie). Throws
  /// clothsense::Error with no instance.
  const std::string& classify(const std::vector<const features::LyingShape*>& instances) const;
  const LyingShapeOptions& options() const { return options_; }

  /// Writes the model as one JSON file (format "clothsense.lying_outline_model": options, categories, the
  /// standardisation and the SVMs with their support vectors), atomically. Throws clothsense::Error when untrained.
  void save(const std::string& path) const;
  /// Inverse of save. Throws clothsense::Error naming the file when it is not such a model, has another format
  /// version, or its input size differs from this build's features::lying_shape_size().
  static LyingShapeClassifier load(const std::string& path);
  /// True when the JSON file at `path` is an outline model (its "format"), false for any other readable JSON
  /// object (e.g. an L-C-S-H model); throws clothsense::Error when the file is unreadable or not JSON.
  static bool is_model_file(const std::string& path);

 private:
  LyingShapeOptions options_;
  std::shared_ptr<const detail::GroupedSvm> svm_;
};


/// The 27 characteristics of [Diss §3.3.2.2] detected from the outline and colour (ours, beyond [Diss §3.3.5]'s C
/// level, which sees the low-level article vector): per characteristic one RBF SVM on the instances'
/// features::lying_shape_vector (standardised in the outline classifier's groups, colour included), class-balanced
/// C so a rare characteristic is not simply called absent; an article has characteristic k when the mean of its
/// instances' decision values f_k is > 0.
class LyingCharacteristicDetectors {
 public:
  /// C = 0.5, texture weight 8, colour weight 3, size weight 1, the other groups 1: tuned on seed 1 (experiment
  /// lying's folds with its training set; mean balanced accuracy C 4 / 1 / 0.5: 79.2 / 82.8 / 83.3 %, texture
  /// 0 / 3 / 8 / 16: 79.1 / 82.0 / 82.8 / 82.9 %, colour 6 instead of 3: 80.9 %).
  static LyingShapeOptions default_options();
  /// Trains on the non-empty `instances` (characteristics index-aligned; probability_floor is not used). A
  /// characteristic that every or no training instance has gets a constant detector. Throws clothsense::Error on
  /// invalid options, a count mismatch, or no non-empty instance.
  static LyingCharacteristicDetectors train(const std::vector<features::LyingShape>& instances,
                                            const std::vector<core::Characteristics>& characteristics,
                                            const LyingShapeOptions& options = default_options(),
                                            const core::ProgressFn& progress = {});
  /// f_k of one non-empty instance, k in core::Characteristic order (> 0 = present). Throws clothsense::Error on
  /// an empty or malformed shape.
  Eigen::VectorXd decision_values(const features::LyingShape& instance) const;
  /// An article's characteristics: bit k set when the mean f_k over its non-empty instances is > 0. Throws
  /// clothsense::Error when no instance is non-empty.
  core::Characteristics detect(const std::vector<const features::LyingShape*>& instances) const;

 private:
  std::shared_ptr<const detail::GroupScaling> scaling_;
  std::shared_ptr<const Eigen::MatrixXd> training_;  // standardised training rows (the support vectors' source)
  double gamma_ = 0;
  std::vector<BinarySvm> svms_;  // one per characteristic
};

}  // namespace clothsense::classification
