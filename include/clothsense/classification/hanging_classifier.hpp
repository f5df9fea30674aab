#pragma once
/// \file hanging_classifier.hpp
/// The hanging-garment classifier [Diss §3.3.1, §3.5.1, Appendix A Fig. A.1]: labelled reference
/// views, the normalisers m_i of [Diss Eq. 3.1], one test of [Diss Table 3.3]; 1-NN for one view and
/// the multi-view article distance of interactive perception for several. Saved as one
/// self-describing file with a format version.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/classification/hanging_match.hpp"

namespace clothsense::classification {

namespace detail {
class HangingShapeModel;
}

/// The learned method (ours, not in [Diss]): test = kHangingShapeSvm. Each view's
/// features::silhouette_shape_descriptor (HOG, width/height profiles, aspect/extent/solidity, Fourier
/// descriptors), the HOG of its grey image inside the silhouette, log a and e, standardised; one RBF SVM per category against the rest with
/// class-balanced C and Platt probabilities [Chang01]; several views are fused by the sum of log
/// probabilities.
struct HangingShapeOptions {
  double C = 4.0;             ///< soft-margin cost of each SVM (the minority side gets C n_- / n_+)
  double gamma_factor = 1.0;  ///< γ = gamma_factor / E||x - x'||² of the weighted standardised inputs
  double hog_weight = 1.0;    ///< group weights: each group adds about 2 weight to E||x - x'||²
  double profile_weight = 1.0;
  double scalar_weight = 1.0;
  double fourier_weight = 1.0;
  double gray_hog_weight = 1.0;  ///< HOG of the grey image inside the silhouette (inner edges)
  double size_weight = 3.0;   ///< log a and e (a depends on the camera distance); 3: seed-1 tuning (0 loses 10 points)
  double probability_floor = 1e-3;  ///< p raised to this before the log when views are fused
  /// > 0: each category's score also takes the Binary Edges 1-NN term of [Diss Table 3.3],
  /// score_c = -log max(P(c | v), floor) + min_{d ∈ c} Φ_BE(v, d) / binary_edges_temperature
  /// (Φ_BE = H(BE_v, BE_d) / m_3 [Diss Eq. 3.1]); 0 = the SVM alone.
  double binary_edges_temperature = 0.02;  ///< seed-1 tuning over {0.01 … 0.5}; 0 = the SVM alone
  std::uint64_t seed = 1;     ///< Platt's inner folds
  std::optional<std::string> validate() const;
};

/// test name of the learned method.
inline constexpr const char* kHangingShapeSvm = "shape_svm";
/// true for kHangingShapeSvm; false for the tests of [Diss Table 3.3].
bool is_hanging_shape_method(const std::string& test);

struct HangingClassifierOptions {
  HangingViewOptions view;      ///< how a query's features are computed (stored in the model)
  /// The method: a [Diss Table 3.3] test (1-NN) or kHangingShapeSvm. Default the shape SVM with the Binary
  /// Edges term, the best measured on unseen articles (docs/results.md, hanging, leave one article out, seed 1:
  /// one view 78.5 % against Binary Edges' 72.2 % and Combo A's 51 %).
  std::string test = kHangingShapeSvm;
  double percentile = 0.95;     ///< m_i = this percentile of f_i over the references' pairs [Diss §3.3.1]
  HangingShapeOptions shape;    ///< the learned method's parameters (used when test = kHangingShapeSvm)
  std::optional<std::string> validate() const;

  /// The `diss` preset: Combo A, [Diss]'s best test (§3.5.1), on [Diss]'s features (no distance rescaling).
  static HangingClassifierOptions diss();
};

/// 1-NN of one view (for the learned method: the most probable category, reference -1, scores -log P).
struct HangingImagePrediction {
  std::string category;                          ///< of the nearest reference view ("" when there is none)
  int reference = -1;                            ///< index of that view
  std::string reference_id;
  double score = 0;                              ///< its Φ
  std::map<std::string, double> category_scores; ///< smallest Φ per category
};

/// Article 1-NN over several views [Diss §3.5.1] (for the learned method: article -1, distances
/// -Σ_views log max(P, floor) per category).
struct HangingArticlePrediction {
  std::string category;                             ///< of the nearest reference article
  int article = -1;                                 ///< its id
  double distance = 0;                              ///< D(query, article) = Σ_q min_d Φ(q, d)
  std::map<std::string, double> category_distances; ///< smallest D per category
};

class HangingClassifier {
 public:
  /// Trains on `references`: m_i = options.percentile of f_i over all their pairs (O(n²) exact
  /// distances: seconds for 600 views). Throws clothsense::Error on invalid options, fewer than two
  /// references, or references of different image sizes.
  HangingClassifier(HangingDataset references, const HangingClassifierOptions& options = {},
                    const core::ProgressFn& progress = {});
  /// With given normalisers (no pairwise pass).
  HangingClassifier(HangingDataset references, const HangingClassifierOptions& options,
                    const HangingFeatureVector& normalisers);

  const HangingClassifierOptions& options() const { return options_; }
  const HangingFeatureVector& normalisers() const { return m_; }
  const HangingFeatureVector& weights() const { return w_; }
  const HangingDataset& references() const { return refs_; }
  cv::Size image_size() const { return image_size_; }

  /// Features of a colour image as the model computes them (background empty = plain backdrop).
  features::SilhouetteFeatures view_features(const cv::Mat& color, const cv::Mat& background = {}) const;
  /// The same with depth and camera (needed when the model normalises the viewing distance).
  features::SilhouetteFeatures view_features(const HangingViewImages& view) const;

  /// 1-NN [Diss §3.3.1]: the reference with the smallest Φ, exact. Hausdorff terms are pruned with
  /// the lower bound H(Q, D) >= h(D, Q) (read from the query's distance map) so only promising
  /// references get their second distance transform. Throws clothsense::Error when the view's image
  /// size differs from the references'.
  HangingImagePrediction predict_image(const features::SilhouetteFeatures& view) const;
  /// Article 1-NN [Diss §3.5.1] over all reference articles, D = Σ_{q ∈ views} min_{d ∈ article} Φ(q, d).
  HangingArticlePrediction predict_article(const std::vector<features::SilhouetteFeatures>& views) const;

  /// P(category | view) of the learned method (test = kHangingShapeSvm), categories in name order,
  /// summing to 1. Throws clothsense::Error for the 1-NN tests (they give no probabilities).
  std::map<std::string, double> category_probabilities(const features::SilhouetteFeatures& view) const;

  /// Writes the model atomically (CBOR, "clothsense-hanging-model", format_version 2).
  void save(const std::string& path) const;
  /// Reads a model; throws clothsense::Error naming the file on a wrong format or version.
  static HangingClassifier load(const std::string& path);

  /// 2 adds the learned method's "shape_model"; files of version 1 are still read.
  static constexpr int kFormatVersion = 2;

 private:
  HangingClassifier(HangingDataset references, const HangingClassifierOptions& options,
                    const HangingFeatureVector& normalisers, std::shared_ptr<const detail::HangingShapeModel> shape);
  /// Per category: -log max(P, floor) (+ the Binary Edges term when on) of one view.
  std::map<std::string, double> shape_scores(const features::SilhouetteFeatures& view) const;
  struct Query;
  Query prepare(const features::SilhouetteFeatures& view) const;
  /// min over `candidates` of Φ(query, d), exact, with pruning; returns (score, index), (inf, -1) if none.
  std::pair<double, int> nearest(const Query& q, const std::vector<int>& candidates) const;
  void check_references();

  HangingDataset refs_;
  HangingClassifierOptions options_;
  HangingFeatureVector w_{};
  HangingFeatureVector m_{};
  cv::Size image_size_;
  std::map<std::string, std::vector<int>> by_category_;
  std::map<int, std::vector<int>> by_article_;
  std::shared_ptr<const detail::HangingShapeModel> shape_;  // set when options_.test is kHangingShapeSvm
};

}  // namespace clothsense::classification
