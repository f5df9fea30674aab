#pragma once
/// \file bag_of_words.hpp
/// Bag-of-words codebooks [Diss §3.3.4.3]: k-means words over training descriptors, and the word
/// histogram of a set of descriptors.

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace clothsense::features {

constexpr int kBagOfWordsSize = 100;  ///< codewords [Diss §3.3.4.1]

struct CodebookOptions {
  int words = kBagOfWordsSize;
  int max_iterations = 50;   ///< Lloyd iterations per attempt
  double epsilon = 1e-4;     ///< stop when no centre moves more than this
  int attempts = 1;          ///< k-means restarts, best compactness kept
  std::uint64_t seed = 1;    ///< seeds the training subsample and k-means++ initialisation
  /// Training descriptors beyond this are subsampled (seeded, without replacement); 0 = use all.
  int max_training_descriptors = 50000;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// A fitted codebook: `words` rows of `dimension` floats.
class Codebook {
 public:
  Codebook() = default;
  /// Wraps given centres (CV_32F, one word per row). Throws clothsense::Error on another type.
  explicit Codebook(cv::Mat words);

  /// k-means (OpenCV, k-means++ seeded from options.seed; same seed and input -> same words) over
  /// the rows of `descriptors` (CV_32F). Throws clothsense::Error when there are fewer rows than
  /// words, on another type or on invalid options.
  static Codebook fit(const cv::Mat& descriptors, const CodebookOptions& options = {});

  bool empty() const { return words_.empty(); }
  int size() const { return words_.rows; }
  int dimension() const { return words_.cols; }
  const cv::Mat& words() const { return words_; }

  /// Index of the nearest word (Euclidean) of each row of `descriptors`.
  std::vector<int> assign(const cv::Mat& descriptors) const;
  /// Fraction of the descriptors assigned to each word (sums to 1; all zeros for no descriptor).
  /// Throws clothsense::Error on an empty codebook or a dimension mismatch.
  std::vector<double> histogram(const cv::Mat& descriptors) const;

 private:
  cv::Mat words_;
};

}  // namespace clothsense::features
