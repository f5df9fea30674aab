#pragma once
/// \file low_level.hpp
/// The low-level feature vector of a lying article ("L" of L-C-S-H) [Diss §3.3.2.3, §3.3.4.4]:
/// CH (35) + HLL (20) + TPFH (263) + boundary (16) + SIFT bag of words (100) + FPFH bag of words
/// (100) = 534 values, five instances combined by [Diss Eq. 3.13], each block scaled to 0..100.
///
/// Two steps, so that codebooks are learned on training folds only:
///   1. compute_instance_features(frame, mask) per instance: the global blocks and the raw SIFT and
///      FPFH descriptors (independent of any training);
///   2. ArticleFeatureBuilder::fit(training instances) learns the two codebooks; then
///      builder.article_vector(instances of one article) gives its 534 values.

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/features/bag_of_words.hpp"
#include "clothsense/features/boundary.hpp"
#include "clothsense/features/color_histogram.hpp"
#include "clothsense/features/fpfh.hpp"
#include "clothsense/features/line_lengths.hpp"
#include "clothsense/features/sift_bow.hpp"
#include "clothsense/features/tpfh.hpp"
#include "clothsense/geometry/normals.hpp"

namespace clothsense::features {

/// One block of the article vector.
struct FeatureBlock {
  const char* name;  ///< "color_histogram", "line_lengths", "tpfh", "boundary", "sift_bow", "fpfh_bow"
  int offset;        ///< first index in the 534-vector
  int size;
  bool local;        ///< true for the two bag-of-words blocks ([Diss Table 6.1] "local")
};

enum BlockId : int { kBlockColor = 0, kBlockLines, kBlockTpfh, kBlockBoundary, kBlockSift, kBlockFpfh };
constexpr int kLowLevelBlockCount = 6;
/// The blocks in vector order ([Diss §3.3.4.4]: global first, then SIFT, then FPFH).
constexpr std::array<FeatureBlock, kLowLevelBlockCount> kLowLevelBlocks = {{
    {"color_histogram", 0, kColorHistogramSize, false},
    {"line_lengths", 35, kLineLengthBins, false},
    {"tpfh", 55, kTpfhSize, false},
    {"boundary", 318, kBoundaryRadii, false},
    {"sift_bow", 334, kBagOfWordsSize, true},
    {"fpfh_bow", 434, kBagOfWordsSize, true},
}};
constexpr int kGlobalFeatureSize = 334;  ///< 35 + 20 + 263 + 16
constexpr int kLocalFeatureSize = 200;   ///< 100 + 100
constexpr int kLowLevelSize = kGlobalFeatureSize + kLocalFeatureSize;  // 534

/// The feature sets of [Diss Table 6.1].
enum class FeatureSet { kLocal, kGlobal, kLocalAndGlobal };
/// "local", "global", "local+global".
const char* feature_set_name(FeatureSet set);
/// Inverse of feature_set_name; std::nullopt for another string.
std::optional<FeatureSet> parse_feature_set(const std::string& name);
/// Indices into the 534-vector of the set's blocks, ascending.
std::vector<int> feature_indices(FeatureSet set);
/// The set's entries of a 534-vector (334 global, 200 local or all 534). Throws clothsense::Error
/// when `article_vector` does not have 534 entries.
std::vector<double> select_features(const std::vector<double>& article_vector, FeatureSet set);

// ---------------------------------------------------------------------------------------------
// Step 1: one instance

struct InstanceFeatureOptions {
  LineLengthOptions line_lengths;
  geometry::NormalOptions normals;  ///< k = 10 nearest neighbours, viewpoint = camera centre
  TpfhOptions tpfh;
  SiftOptions sift;
  FpfhOptions fpfh;
  /// FPFH descriptors kept per instance for the bag of words: an even stride over the cloud's
  /// points, at most this many (0 = every point). Departure from [Diss §3.3.4.2], which bags every
  /// point: ~20k x 33 floats per instance would make a 1010-instance dataset 2.7 GB; a stride of
  /// the cloud gives the same word frequencies up to sampling noise.
  int max_fpfh_descriptors = 2000;
  /// The 3-D blocks (normals, TPFH, FPFH) use the points of every n-th pixel column and row
  /// (1 = every point). [Diss §3.3.2.3] leaves the cloud density open. 2 (about 4 mm apart at
  /// 1.1 m) makes the k = 10 normals span ~1 cm, which averages out the sensor's 1 mm depth steps,
  /// and keeps one article of 5 x 20k points within the 300 ms budget (the bench measures 1 and 2).
  int cloud_pixel_stride = 2;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// Raw low-level features of one instance (one frame of one article).
struct InstanceFeatures {
  std::vector<double> color_histogram;  ///< kColorHistogramSize, see color_histogram()
  std::vector<double> line_lengths;     ///< kLineLengthBins, see histogram_of_line_lengths()
  std::vector<double> tpfh;             ///< kTpfhSize, see tpfh()
  std::vector<double> boundary;         ///< kBoundaryRadii [px], see boundary_feature()
  cv::Mat sift_descriptors;             ///< n x 128, CV_32F (n may be 0)
  cv::Mat fpfh_descriptors;             ///< m x 33, CV_32F (m may be 0)
  std::size_t cloud_points = 0;         ///< points of the article's cloud (valid depth in the mask)
};

/// Features of the article where `mask` (CV_8U, frame-sized, non-zero = article) is set. Depth
/// pixels without a reading are left out of the cloud. Throws clothsense::Error on an invalid frame,
/// a mask of another size or type, or invalid options. An empty mask gives all-zero blocks and no
/// descriptors.
InstanceFeatures compute_instance_features(const core::RgbdFrame& frame, const cv::Mat& mask,
                                           const InstanceFeatureOptions& options = {});

/// Binary file of one InstanceFeatures, written atomically; the reader throws clothsense::Error on
/// a bad or truncated file. Layout (little-endian): the 8 bytes "CSLYFEAT", u32 version (1),
/// u64 cloud_points; then CH, HLL, TPFH, boundary each as u32 count + that many f64; then SIFT and
/// FPFH each as u32 rows, u32 cols (128, 33) + rows x cols f32, row-major.
void save_instance_features(const InstanceFeatures& features, const std::string& path);
InstanceFeatures load_instance_features(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Combining instances [Diss Eq. 3.13] and scaling [Diss §3.3.4.4]

/// [Diss Eq. 3.13] C_j = 1/N sum_{i=1..N} ( v_ij + 1/2 (v_i,j-1 + v_i,j+1) ) over N instance
/// histograms of equal size; a missing neighbour (j = 0 or j = size-1) counts 0. Throws
/// clothsense::Error on no input or unequal sizes.
std::vector<double> combine_histograms(const std::vector<std::vector<double>>& instance_histograms);

/// Scales a block to 0..100 by its maximum: v * 100 / max(v) ([Diss §3.3.4.4] "scaled from 0 to
/// 100"; entries are non-negative). All zeros stay zeros.
void scale_block_to_100(std::vector<double>& block);

// ---------------------------------------------------------------------------------------------
// Step 2: codebooks and the article vector

struct ArticleFeatureOptions {
  CodebookOptions sift_codebook;
  CodebookOptions fpfh_codebook = [] {
    CodebookOptions o;
    o.seed = 2;
    return o;
  }();
  /// [Diss Eq. 3.13] is applied to every histogram, the two bag-of-words ones included (faithful
  /// default). Codeword order is arbitrary, so false (plain mean of the instances' word
  /// histograms) is the variant that does not mix unrelated words.
  bool smooth_bag_of_words = true;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// Holds the SIFT and FPFH codebooks and builds 534-vectors.
///
/// Per block of an article with instances i = 1..N:
///   CH: Eq. 3.13 within each of its hue, saturation and value sub-histograms;
///   HLL: Eq. 3.13; TPFH: Eq. 3.13 within each of its four sub-histograms;
///   boundary: the mean of the instances' radii (it is not a histogram);
///   SIFT / FPFH: each instance's word histogram, then Eq. 3.13 (or the mean, see options);
/// then each of the six blocks scaled to 0..100 by scale_block_to_100.
class ArticleFeatureBuilder {
 public:
  explicit ArticleFeatureBuilder(ArticleFeatureOptions options = {});

  /// Learns both codebooks from the pooled descriptors of the training instances only.
  /// Throws clothsense::Error when they hold fewer descriptors than words.
  void fit(const std::vector<const InstanceFeatures*>& training_instances);
  void fit(const std::vector<InstanceFeatures>& training_instances);

  bool fitted() const { return !sift_.empty() && !fpfh_.empty(); }
  const ArticleFeatureOptions& options() const { return options_; }
  const Codebook& sift_codebook() const { return sift_; }
  const Codebook& fpfh_codebook() const { return fpfh_; }

  /// The kLowLevelSize vector of one article from its instances (any N >= 1; [Diss] uses 5).
  /// Throws clothsense::Error before fit(), on no instance or on a block of the wrong size.
  std::vector<double> article_vector(const std::vector<const InstanceFeatures*>& instances) const;
  std::vector<double> article_vector(const std::vector<InstanceFeatures>& instances) const;

  /// Self-describing text (JSON: format, version, options, both codebooks) to embed in a model
  /// file; from_text throws clothsense::Error on bad text.
  std::string to_text() const;
  static ArticleFeatureBuilder from_text(const std::string& text);
  /// to_text written atomically to a file / read back.
  void save(const std::string& path) const;
  static ArticleFeatureBuilder load(const std::string& path);

 private:
  ArticleFeatureOptions options_;
  Codebook sift_;
  Codebook fpfh_;
};

}  // namespace clothsense::features
