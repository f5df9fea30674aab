#pragma once
/// \file hanging_classifier.hpp
/// The hanging-garment classifier [Diss §3.3.1, §3.5.1, Appendix A Fig. A.1]: labelled reference
/// views, the normalisers m_i of [Diss Eq. 3.1], one test of [Diss Table 3.3]; 1-NN for one view and
/// the multi-view article distance of interactive perception for several. Saved as one
/// self-describing file with a format version.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/classification/hanging_dataset.hpp"
#include "clothsense/classification/hanging_match.hpp"

namespace clothsense::classification {

struct HangingClassifierOptions {
  HangingViewOptions view;      ///< how a query's features are computed (stored in the model)
  /// The [Diss Table 3.3] test used. Default Binary Edges, the best measured on unseen articles (docs/results.md,
  /// hanging, protocol (d) article-disjoint: 72 % against Combo A's 51 %; all views: 93 % against 87 %).
  std::string test = "binary_edges";
  double percentile = 0.95;     ///< m_i = this percentile of f_i over the references' pairs [Diss §3.3.1]
  std::optional<std::string> validate() const;

  /// The `diss` preset: Combo A, [Diss]'s best test (§3.5.1), on [Diss]'s features (no distance rescaling).
  static HangingClassifierOptions diss();
};

/// 1-NN of one view.
struct HangingImagePrediction {
  std::string category;                          ///< of the nearest reference view ("" when there is none)
  int reference = -1;                            ///< index of that view
  std::string reference_id;
  double score = 0;                              ///< its Φ
  std::map<std::string, double> category_scores; ///< smallest Φ per category
};

/// Article 1-NN over several views [Diss §3.5.1].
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

  /// Writes the model atomically (CBOR, "clothsense-hanging-model", format_version 1).
  void save(const std::string& path) const;
  /// Reads a model; throws clothsense::Error naming the file on a wrong format or version.
  static HangingClassifier load(const std::string& path);

  static constexpr int kFormatVersion = 1;

 private:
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
};

}  // namespace clothsense::classification
