#include "clothsense/features/bag_of_words.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <opencv2/core.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::features {

std::optional<std::string> CodebookOptions::validate() const {
  if (words < 1) return "words must be >= 1, got " + std::to_string(words);
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(epsilon >= 0.0)) return "epsilon must be >= 0";
  if (attempts < 1) return "attempts must be >= 1";
  if (max_training_descriptors < 0) return "max_training_descriptors must be >= 0";
  if (max_training_descriptors > 0 && max_training_descriptors < words) {
    return "max_training_descriptors must be 0 or >= words";
  }
  return std::nullopt;
}

Codebook::Codebook(cv::Mat words) : words_(std::move(words)) {
  if (!words_.empty() && words_.type() != CV_32F) throw Error("Codebook", "words must be CV_32F");
  if (!words_.isContinuous()) words_ = words_.clone();
}

Codebook Codebook::fit(const cv::Mat& descriptors, const CodebookOptions& options) {
  if (auto err = options.validate()) throw Error("CodebookOptions", *err);
  if (descriptors.type() != CV_32F || descriptors.cols < 1) throw Error("Codebook::fit", "descriptors must be CV_32F rows");
  if (descriptors.rows < options.words) {
    throw Error("Codebook::fit", std::to_string(descriptors.rows) + " training descriptors for " +
                                     std::to_string(options.words) + " words");
  }
  core::Rng rng(options.seed);
  cv::Mat data = descriptors;
  if (options.max_training_descriptors > 0 && descriptors.rows > options.max_training_descriptors) {
    // Seeded subsample without replacement, kept in the original order.
    std::vector<int> idx(static_cast<std::size_t>(descriptors.rows));
    std::iota(idx.begin(), idx.end(), 0);
    rng.shuffle(idx);
    idx.resize(static_cast<std::size_t>(options.max_training_descriptors));
    std::sort(idx.begin(), idx.end());
    data = cv::Mat(options.max_training_descriptors, descriptors.cols, CV_32F);
    for (int r = 0; r < data.rows; ++r) descriptors.row(idx[static_cast<std::size_t>(r)]).copyTo(data.row(r));
  }
  // [Diss §3.3.4.3] k-means clustering of the training descriptors into the codewords [MacQueen67].
  // cv::kmeans draws from the calling thread's cv::theRNG(): seed it from options.seed for
  // determinism, and restore it so callers see no side effect.
  cv::RNG& cv_rng = cv::theRNG();
  const std::uint64_t saved_state = cv_rng.state;
  cv_rng.state = rng.next_u64() | 1u;
  cv::Mat labels, centres;
  cv::kmeans(data, options.words, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations, options.epsilon),
             options.attempts, cv::KMEANS_PP_CENTERS, centres);
  cv_rng.state = saved_state;
  return Codebook(centres);
}

std::vector<int> Codebook::assign(const cv::Mat& descriptors) const {
  if (empty()) throw Error("Codebook", "the codebook is empty (not fitted)");
  if (descriptors.empty()) return {};
  if (descriptors.type() != CV_32F || descriptors.cols != dimension()) {
    throw Error("Codebook", "descriptors must be CV_32F with " + std::to_string(dimension()) + " columns, got " +
                                std::to_string(descriptors.cols));
  }
  std::vector<int> out(static_cast<std::size_t>(descriptors.rows));
  const int dim = dimension();
  for (int r = 0; r < descriptors.rows; ++r) {
    const float* d = descriptors.ptr<float>(r);
    float best = std::numeric_limits<float>::infinity();
    int best_w = 0;
    for (int w = 0; w < size(); ++w) {
      const float* c = words_.ptr<float>(w);
      float s = 0.0f;
      for (int k = 0; k < dim; ++k) {
        const float e = d[k] - c[k];
        s += e * e;
      }
      if (s < best) {
        best = s;
        best_w = w;
      }
    }
    out[static_cast<std::size_t>(r)] = best_w;
  }
  return out;
}

std::vector<double> Codebook::histogram(const cv::Mat& descriptors) const {
  if (empty()) throw Error("Codebook", "the codebook is empty (not fitted)");
  std::vector<double> hist(static_cast<std::size_t>(size()), 0.0);
  const std::vector<int> words = assign(descriptors);
  for (int w : words) hist[static_cast<std::size_t>(w)] += 1.0;
  if (!words.empty()) {
    for (double& h : hist) h /= static_cast<double>(words.size());
  }
  return hist;
}

}  // namespace clothsense::features
