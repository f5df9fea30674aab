#include "clothsense/features/bag_of_words.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::features {
namespace {

// `per_cluster` points around each of `centres` (rows), Gaussian with `sigma`.
cv::Mat clustered(const cv::Mat& centres, int per_cluster, double sigma, std::uint64_t seed) {
  core::Rng rng(seed);
  cv::Mat out(centres.rows * per_cluster, centres.cols, CV_32F);
  for (int c = 0; c < centres.rows; ++c) {
    for (int i = 0; i < per_cluster; ++i) {
      for (int d = 0; d < centres.cols; ++d) {
        out.at<float>(c * per_cluster + i, d) = centres.at<float>(c, d) + static_cast<float>(rng.normal(0, sigma));
      }
    }
  }
  return out;
}

TEST(BagOfWords, RecoversSeparatedClustersSeed11) {
  const cv::Mat centres = (cv::Mat_<float>(3, 2) << 0, 0, 10, 0, 0, 10);
  const cv::Mat data = clustered(centres, 200, 0.5, 11);
  CodebookOptions o;
  o.words = 3;
  const Codebook cb = Codebook::fit(data, o);
  ASSERT_EQ(cb.size(), 3);
  ASSERT_EQ(cb.dimension(), 2);
  for (int c = 0; c < 3; ++c) {
    double best = 1e9;
    for (int w = 0; w < 3; ++w) best = std::min(best, cv::norm(cb.words().row(w), centres.row(c)));
    EXPECT_LT(best, 0.15) << c;  // the mean of 200 samples of sigma 0.5: ~0.035 standard error
  }
  // Each cluster's points fall into one word: the histogram of one cluster is one-hot.
  const auto h = cb.histogram(data.rowRange(200, 400));
  double mx = 0, sum = 0;
  for (double v : h) {
    mx = std::max(mx, v);
    sum += v;
  }
  EXPECT_DOUBLE_EQ(mx, 1.0);
  EXPECT_DOUBLE_EQ(sum, 1.0);
}

TEST(BagOfWords, SameSeedSameWordsSeeds3And4) {
  core::Rng rng(3);
  cv::Mat data(3000, 33, CV_32F);
  for (int r = 0; r < data.rows; ++r) {
    for (int c = 0; c < data.cols; ++c) data.at<float>(r, c) = static_cast<float>(rng.uniform(0, 100));
  }
  CodebookOptions o;
  o.max_training_descriptors = 2000;  // the subsample is seeded too
  const Codebook a = Codebook::fit(data, o), b = Codebook::fit(data, o);
  ASSERT_EQ(a.size(), kBagOfWordsSize);
  ASSERT_EQ(a.words().size(), b.words().size());
  EXPECT_EQ(std::memcmp(a.words().data, b.words().data, a.words().total() * sizeof(float)), 0);
  o.seed = 4;
  const Codebook c = Codebook::fit(data, o);
  EXPECT_NE(std::memcmp(a.words().data, c.words().data, a.words().total() * sizeof(float)), 0);
  // OpenCV's global RNG is left as it was.
  const std::uint64_t before = cv::theRNG().state;
  (void)Codebook::fit(data, o);
  EXPECT_EQ(cv::theRNG().state, before);
}

TEST(BagOfWords, EmptyInputAndBadInput) {
  const cv::Mat centres = (cv::Mat_<float>(2, 2) << 0, 0, 5, 5);
  CodebookOptions o;
  o.words = 2;
  const Codebook cb = Codebook::fit(clustered(centres, 10, 0.1, 1), o);
  const auto h = cb.histogram(cv::Mat(0, 2, CV_32F));
  EXPECT_EQ(h, std::vector<double>(2, 0.0));
  EXPECT_THROW(cb.histogram(cv::Mat::zeros(3, 5, CV_32F)), Error);                  // wrong dimension
  EXPECT_THROW(Codebook::fit(cv::Mat::zeros(50, 4, CV_32F)), Error);                // 50 rows < 100 words
  EXPECT_THROW(Codebook().histogram(cv::Mat::zeros(1, 2, CV_32F)), Error);          // not fitted
  EXPECT_THROW(Codebook::fit(cv::Mat::zeros(500, 4, CV_64F)), Error);               // wrong type
}

}  // namespace
}  // namespace clothsense::features
