#pragma once
/// \file lcsh_model.hpp
/// The whole trained lying-clothing classifier of [Diss §3.3.2–3.6] ([Diss Fig. A.2, A.3]):
///   L  the low-level article vector (features::ArticleFeatureBuilder, codebooks included),
///   C  27 characteristic SVMs on the chosen feature set (characteristic_classifier.hpp),
///   H  mean characteristic vectors per category (category_means.hpp),
///   S  selection masks per category (selection_mask.hpp),
/// and the one-versus-all SVM baseline of [Diss §3.6.2] trained on the same vectors, so one
/// prediction gives L-C-S-H, L-C-H (the same without masks) and the baseline.
///
/// Saved as one self-describing JSON file (format "clothsense.lying_model", format_version 1):
/// categories, characteristic names, feature set, options, the training vectors (once; every SVM
/// names its support vectors by row), the SVMs, means, masks, the masks' search curves and the
/// feature builder.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/classification/baseline_svm.hpp"
#include "clothsense/classification/category_means.hpp"
#include "clothsense/classification/characteristic_classifier.hpp"
#include "clothsense/classification/selection_mask.hpp"
#include "clothsense/classification/svm.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/progress.hpp"
#include "clothsense/features/low_level.hpp"

namespace clothsense::classification {

/// Which characteristic vectors of the training articles give the category means.
enum class MeanTraining {
  kGroundTruth,  ///< [Diss §3.6.3] "The training set still consists of the ground truth characteristics to compute the mean vectors"
  kPredicted,    ///< ours: the C level's own outputs on the training articles (what test vectors look like)
};

/// Which training vectors the selection-mask search classifies (Result(.) of [Diss Algorithm 1]).
enum class SelectionInput {
  kTrainingPredictions,  ///< the C level's outputs on the training articles ("running the new selection mask on the training set")
  kGroundTruth,          ///< the ground-truth characteristic vectors of the training articles
  /// ours: the C level's outputs on each training article from SVMs trained without it (inner
  /// k-fold), so the search sees vectors as noisy as the test articles' (RBF SVMs on the training
  /// set itself tend to reproduce the ground truth, which makes every mask look harmless)
  kCrossValidatedPredictions,
};

/// Our SVM settings (the default of LcshOptions' SVMs; "*" in the lying experiment): libsvm's RBF SVM with the
/// unit-free gamma = 1 / (d · variance of the training values) and class-balanced C (C_+ / C_- = n_- / n_+).
/// [Diss §3.6.1] used libsvm's defaults (gamma = 1 / d, one C), with which every classifier here predicts one class.
SvmOptions balanced_svm_options();

struct LcshOptions {
  features::FeatureSet feature_set = features::FeatureSet::kLocalAndGlobal;  ///< [Diss §3.3.4.4]: all 534 values
  SvmOptions characteristic_svm = balanced_svm_options();  ///< the 27 SVMs of the C level
  SvmOptions baseline_svm = balanced_svm_options();        ///< the one-versus-all SVMs of the baseline
  bool train_baseline = true;
  MeanTraining mean_training = MeanTraining::kGroundTruth;
  SelectionInput selection_input = SelectionInput::kTrainingPredictions;
  SelectionMaskOptions selection;
  int selection_folds = 5;  ///< inner folds of SelectionInput::kCrossValidatedPredictions
  std::optional<std::string> validate() const;  ///< nullopt = valid

  /// The `diss` preset [Diss §3.6.1]: both SVM kinds at libsvm's defaults (C = 1, gamma = 1 / number of features,
  /// no class weights); the rest is as the defaults, which are [Diss]'s (ground-truth means, selection masks
  /// searched on the C level's outputs on its training set).
  static LcshOptions diss();
};

struct LcshPrediction {
  int category = -1;           ///< L-C-S-H: nearest masked mean
  int category_lch = -1;       ///< L-C-H: nearest unmasked mean
  int category_baseline = -1;  ///< the baseline's; -1 when the model has none
  CharacteristicPrediction characteristics;
  Eigen::VectorXd distances;             ///< to every masked mean (+inf for an absent category)
  Eigen::VectorXd distances_lch;         ///< to every unmasked mean
  Eigen::VectorXd baseline_probability;  ///< per category (empty without a baseline)
};

class LcshModel {
 public:
  LcshModel() = default;

  /// Trains every level on `article_vectors` (articles × features::kLowLevelSize, the full vector;
  /// the model selects options.feature_set's columns itself) with true categories `labels`
  /// (indices into `categories`) and true characteristics. Throws clothsense::Error on invalid
  /// options, mismatched sizes, a label out of range, or vectors that are not 534 wide.
  static LcshModel train(std::vector<std::string> categories, const Eigen::MatrixXd& article_vectors,
                         const std::vector<int>& labels, const std::vector<core::Characteristics>& characteristics,
                         const LcshOptions& options, const core::ProgressFn& progress = {});

  /// One article's full low-level vector (features::kLowLevelSize values).
  LcshPrediction predict(const Eigen::VectorXd& article_vector) const;
  /// From the instances of one article, through the stored feature builder (throws without one).
  LcshPrediction predict_instances(const std::vector<features::InstanceFeatures>& instances) const;

  /// The fitted low-level builder (codebooks) that made the training vectors; stored in the file.
  void set_feature_builder(features::ArticleFeatureBuilder builder) { builder_ = std::move(builder); }
  const std::optional<features::ArticleFeatureBuilder>& feature_builder() const { return builder_; }

  const std::vector<std::string>& categories() const { return categories_; }
  const LcshOptions& options() const { return options_; }
  const CharacteristicClassifier& characteristic_classifier() const { return characteristics_; }
  const CategoryMeans& means() const { return means_; }
  const Eigen::MatrixXd& selection_masks() const { return masks_; }        ///< categories × 27, 1 = kept
  const std::vector<SelectionCurve>& selection_curves() const { return curves_; }
  const std::optional<BaselineSvm>& baseline() const { return baseline_; }
  int training_articles() const { return static_cast<int>(training_vectors_.rows()); }

  /// One JSON file, written atomically; load throws clothsense::Error naming the file on a wrong
  /// format, an unsupported version or inconsistent content.
  void save(const std::string& path) const;
  static LcshModel load(const std::string& path);

 private:
  std::vector<std::string> categories_;
  LcshOptions options_;
  std::vector<int> columns_;           ///< options_.feature_set's indices into the 534-vector
  Eigen::MatrixXd training_vectors_;   ///< training articles × columns_ (support vectors are its rows)
  CharacteristicClassifier characteristics_;
  CategoryMeans means_;
  Eigen::MatrixXd masks_;
  std::vector<SelectionCurve> curves_;
  std::optional<BaselineSvm> baseline_;
  std::optional<features::ArticleFeatureBuilder> builder_;
};

/// The columns of `article_vectors` (articles × 534) that feature set `set` uses.
Eigen::MatrixXd select_feature_columns(const Eigen::MatrixXd& article_vectors, features::FeatureSet set);
/// A std::vector article vector as an Eigen vector.
Eigen::VectorXd to_eigen(const std::vector<double>& v);

/// "ground_truth" / "predicted", "training_predictions" / "ground_truth", "backward_elimination" /
/// "single_pass", "category_tpr" / "mean_tpr" and back (nullopt for an unknown name).
const char* mean_training_name(MeanTraining m);
std::optional<MeanTraining> parse_mean_training(const std::string& s);
const char* selection_input_name(SelectionInput s);
std::optional<SelectionInput> parse_selection_input(const std::string& s);
const char* selection_search_name(SelectionSearch s);
std::optional<SelectionSearch> parse_selection_search(const std::string& s);
const char* selection_objective_name(SelectionObjective s);
std::optional<SelectionObjective> parse_selection_objective(const std::string& s);

}  // namespace clothsense::classification
