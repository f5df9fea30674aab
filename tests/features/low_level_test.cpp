#include "clothsense/features/low_level.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>

#include "clothsense/core/error.hpp"
#include "support/lying_scene.hpp"
#include "support/test_paths.hpp"

namespace clothsense::features {
namespace {

constexpr double kSumTol = 1e-9;

// Small articles (~5k points) keep the test fast; the bench uses ~20k.
std::vector<InstanceFeatures> article(std::uint64_t seed, int instances = 5) {
  std::vector<InstanceFeatures> out;
  for (int i = 0; i < instances; ++i) {
    const auto s = test::make_lying_scene(core::derive_seed(seed, static_cast<std::uint64_t>(i)), {50, 32}, 10.0 * i);
    out.push_back(compute_instance_features(s.frame, s.mask));
  }
  return out;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         (a.empty() || std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0);
}

TEST(LowLevel, BlockLayoutIs534) {
  EXPECT_EQ(kLowLevelSize, 534);
  int offset = 0;
  for (const FeatureBlock& b : kLowLevelBlocks) {
    EXPECT_EQ(b.offset, offset) << b.name;
    offset += b.size;
  }
  EXPECT_EQ(offset, 534);
  EXPECT_EQ(feature_indices(FeatureSet::kLocal).size(), 200u);
  EXPECT_EQ(feature_indices(FeatureSet::kGlobal).size(), 334u);
  EXPECT_EQ(feature_indices(FeatureSet::kLocalAndGlobal).size(), 534u);
  EXPECT_EQ(feature_indices(FeatureSet::kLocal).front(), 334);
  for (FeatureSet s : {FeatureSet::kLocal, FeatureSet::kGlobal, FeatureSet::kLocalAndGlobal}) {
    EXPECT_EQ(parse_feature_set(feature_set_name(s)), s);
  }
  EXPECT_FALSE(parse_feature_set("both").has_value());
  std::vector<double> v(534);
  std::iota(v.begin(), v.end(), 0.0);
  EXPECT_EQ(select_features(v, FeatureSet::kGlobal).back(), 333.0);
  EXPECT_THROW(select_features(std::vector<double>(10), FeatureSet::kGlobal), Error);
}

TEST(LowLevel, Equation313ByHand) {
  // Instance 1 [1, 0, 0] -> [1, 0.5, 0]; instance 2 [0, 0, 2] -> [0, 1, 2]; mean [0.5, 0.75, 1].
  const auto c = combine_histograms({{1, 0, 0}, {0, 0, 2}});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c[0], 0.5);
  EXPECT_DOUBLE_EQ(c[1], 0.75);
  EXPECT_DOUBLE_EQ(c[2], 1.0);
  EXPECT_THROW(combine_histograms({}), Error);
  EXPECT_THROW(combine_histograms({{1, 2}, {1}}), Error);
  std::vector<double> b = {0, 2, 5};
  scale_block_to_100(b);
  EXPECT_EQ(b, (std::vector<double>{0, 40, 100}));
  std::vector<double> z = {0, 0};
  scale_block_to_100(z);
  EXPECT_EQ(z, (std::vector<double>{0, 0}));
}

TEST(LowLevel, InstanceFeaturesOfAConstructedSceneSeed21) {
  const auto s = test::make_lying_scene(21);
  const InstanceFeatures f = compute_instance_features(s.frame, s.mask);
  EXPECT_EQ(f.color_histogram.size(), 35u);
  EXPECT_EQ(f.line_lengths.size(), 20u);
  EXPECT_EQ(f.tpfh.size(), 263u);
  EXPECT_EQ(f.boundary.size(), 16u);
  EXPECT_EQ(f.cloud_points, static_cast<std::size_t>(cv::countNonZero(s.mask)));
  EXPECT_GT(f.cloud_points, 19000u);
  EXPECT_NEAR(std::accumulate(f.tpfh.begin(), f.tpfh.end(), 0.0), 4.0, kSumTol);
  EXPECT_NEAR(std::accumulate(f.color_histogram.begin(), f.color_histogram.end(), 0.0), 3.0, kSumTol);
  EXPECT_GT(std::accumulate(f.line_lengths.begin(), f.line_lengths.end(), 0.0), 0.0);  // stripes and blobs
  EXPECT_NEAR(f.boundary[0], 100.0, 1.5);  // the ellipse's semi-major axis
  EXPECT_EQ(f.sift_descriptors.cols, 128);
  EXPECT_GT(f.sift_descriptors.rows, 20);
  EXPECT_EQ(f.fpfh_descriptors.cols, 33);
  EXPECT_EQ(f.fpfh_descriptors.rows, 2000);  // max_fpfh_descriptors of a ~20k-point cloud
  // Deterministic: the same frame gives the same bytes.
  const InstanceFeatures g = compute_instance_features(s.frame, s.mask);
  EXPECT_EQ(f.tpfh, g.tpfh);
  EXPECT_TRUE(same_bytes(f.sift_descriptors, g.sift_descriptors));
  EXPECT_TRUE(same_bytes(f.fpfh_descriptors, g.fpfh_descriptors));
}

TEST(LowLevel, CloudPixelStrideThinsThe3DBlocksSeed23) {
  const auto s = test::make_lying_scene(23, {40, 30});
  const int mask_px = cv::countNonZero(s.mask);
  InstanceFeatureOptions o;
  o.max_fpfh_descriptors = 0;  // one descriptor per 3-D point
  o.cloud_pixel_stride = 1;
  const InstanceFeatures full = compute_instance_features(s.frame, s.mask, o);
  o.cloud_pixel_stride = 2;
  const InstanceFeatures half = compute_instance_features(s.frame, s.mask, o);
  EXPECT_EQ(full.fpfh_descriptors.rows, mask_px);  // a smooth surface: every point has a descriptor
  EXPECT_NEAR(half.fpfh_descriptors.rows, mask_px / 4.0, 0.05 * mask_px / 4.0);  // every 2nd row and column
  EXPECT_EQ(full.cloud_points, half.cloud_points);  // the cloud itself, before thinning
  EXPECT_EQ(full.color_histogram, half.color_histogram);  // the 2-D blocks do not change
  EXPECT_NEAR(std::accumulate(half.tpfh.begin(), half.tpfh.end(), 0.0), 4.0, kSumTol);
}

TEST(LowLevel, EmptyMaskAndBadInput) {
  const auto s = test::make_lying_scene(22, {30, 20});
  const InstanceFeatures f = compute_instance_features(s.frame, cv::Mat::zeros(s.mask.size(), CV_8U));
  EXPECT_EQ(f.cloud_points, 0u);
  EXPECT_EQ(f.tpfh, std::vector<double>(263, 0.0));
  EXPECT_EQ(f.sift_descriptors.rows, 0);
  EXPECT_EQ(f.fpfh_descriptors.rows, 0);
  EXPECT_THROW(compute_instance_features(s.frame, cv::Mat::zeros(10, 10, CV_8U)), Error);
  InstanceFeatureOptions bad;
  bad.max_fpfh_descriptors = -1;
  EXPECT_THROW(compute_instance_features(s.frame, s.mask, bad), Error);
}

TEST(LowLevel, ArticleVectorIs534WithBlocksScaledTo100Seeds31To34) {
  std::vector<InstanceFeatures> training;
  for (std::uint64_t a : {31u, 32u, 33u}) {
    auto inst = article(a);
    training.insert(training.end(), inst.begin(), inst.end());
  }
  ArticleFeatureBuilder builder;
  EXPECT_THROW(builder.article_vector(training), Error);  // not fitted
  builder.fit(training);
  ASSERT_TRUE(builder.fitted());
  const auto test_article = article(34);
  const std::vector<double> v = builder.article_vector(test_article);
  ASSERT_EQ(v.size(), 534u);
  for (const FeatureBlock& b : kLowLevelBlocks) {
    const auto first = v.begin() + b.offset, last = first + b.size;
    EXPECT_DOUBLE_EQ(*std::max_element(first, last), 100.0) << b.name;
    EXPECT_GE(*std::min_element(first, last), 0.0) << b.name;
  }
  // Round trip through text gives the same vector, bit for bit.
  const ArticleFeatureBuilder copy = ArticleFeatureBuilder::from_text(builder.to_text());
  EXPECT_EQ(copy.article_vector(test_article), v);
  // Same seed, same training data -> the same codebooks (deterministic).
  ArticleFeatureBuilder again;
  again.fit(training);
  EXPECT_TRUE(same_bytes(again.sift_codebook().words(), builder.sift_codebook().words()));
  EXPECT_TRUE(same_bytes(again.fpfh_codebook().words(), builder.fpfh_codebook().words()));
  // Without Eq. 3.13 on the bags the local blocks change, the global ones do not.
  ArticleFeatureOptions plain;
  plain.smooth_bag_of_words = false;
  ArticleFeatureBuilder unsmoothed(plain);
  unsmoothed.fit(training);
  const auto u = unsmoothed.article_vector(test_article);
  EXPECT_TRUE(std::equal(v.begin(), v.begin() + kGlobalFeatureSize, u.begin()));
  EXPECT_FALSE(std::equal(v.begin() + kGlobalFeatureSize, v.end(), u.begin() + kGlobalFeatureSize));
  EXPECT_THROW(ArticleFeatureBuilder::from_text("{\"format\": \"other\"}"), Error);
  EXPECT_THROW(ArticleFeatureBuilder::from_text("not json"), Error);
}

TEST(LowLevel, TooFewTrainingDescriptorsThrow) {
  std::vector<InstanceFeatures> one = article(41, 1);
  one[0].sift_descriptors = one[0].sift_descriptors.rowRange(0, 5).clone();
  ArticleFeatureBuilder builder;
  EXPECT_THROW(builder.fit(one), Error);
}

TEST(LowLevel, InstanceFeaturesFileRoundTripSeed51) {
  const auto inst = article(51, 1);
  const std::string dir = test::fresh_temp_dir("low_level_test").string();
  const std::string path = dir + "/instance.bin";
  save_instance_features(inst[0], path);
  const InstanceFeatures back = load_instance_features(path);
  EXPECT_EQ(back.color_histogram, inst[0].color_histogram);
  EXPECT_EQ(back.line_lengths, inst[0].line_lengths);
  EXPECT_EQ(back.tpfh, inst[0].tpfh);
  EXPECT_EQ(back.boundary, inst[0].boundary);
  EXPECT_EQ(back.cloud_points, inst[0].cloud_points);
  EXPECT_TRUE(same_bytes(back.sift_descriptors, inst[0].sift_descriptors));
  EXPECT_TRUE(same_bytes(back.fpfh_descriptors, inst[0].fpfh_descriptors));
  // A truncated file is refused.
  std::filesystem::resize_file(path, 100);
  EXPECT_THROW(load_instance_features(path), Error);
  EXPECT_THROW(load_instance_features(dir + "/missing.bin"), Error);
}

// A 2 KB cache file whose SIFT header declares 2^24 rows made the reader allocate 8 GB before reading
// (found with fuzz/instance_features_fuzz.cpp's target). The declared bytes are checked against the file first.
TEST(LowLevel, InstanceFeaturesFileDeclaringMoreRowsThanItHoldsIsRefusedBeforeAllocating) {
  InstanceFeatures f;
  f.color_histogram.assign(kColorHistogramSize, 0.0);
  f.line_lengths.assign(kLineLengthBins, 0.0);
  f.tpfh.assign(kTpfhSize, 0.0);
  f.boundary.assign(kBoundaryRadii, 0.0);
  const std::string path = (test::fresh_temp_dir("instance_rows") / "instance.bin").string();
  save_instance_features(f, path);  // no descriptors: the SIFT header (rows, cols) follows the four vectors
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t sift_header = 8 + 4 + 8 + (4 + 8 * kColorHistogramSize) + (4 + 8 * kLineLengthBins) +
                                  (4 + 8 * kTpfhSize) + (4 + 8 * kBoundaryRadii);
  ASSERT_EQ(bytes.size(), sift_header + 16);
  const std::uint32_t rows = 1u << 24;
  std::memcpy(&bytes[sift_header], &rows, sizeof rows);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    load_instance_features(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sift matrix declares 16777216 rows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace clothsense::features
