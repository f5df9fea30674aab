#include "clothsense/classification/lying_evaluation.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "support/lying_scene.hpp"
#include "support/toy_lying_dataset.hpp"
#include "support/test_paths.hpp"

namespace clothsense::classification {
namespace {

TEST(LyingEvaluation, Seed51ToyDatasetEndToEndInvariants) {
  const auto dir = test::fresh_temp_dir("data");
  const core::DatasetIndex index = test::write_toy_lying_dataset(dir, 3, 51);
  const std::vector<LyingArticle> articles = group_lying_articles(index);
  ASSERT_EQ(articles.size(), 6u);
  EXPECT_EQ(articles[0].category, "socks");
  EXPECT_EQ(articles[5].category, "cloth");
  EXPECT_EQ(articles[0].items, (std::vector<int>{0, 1}));

  // The mask is the article (id 1), not the table (id 250).
  const LyingInstance inst = read_lying_instance(index.items[0]);
  const test::LyingScene truth = test::make_lying_scene(core::derive_seed(51, 0), {50, 22}, 0.0);
  EXPECT_EQ(cv::countNonZero(inst.mask != truth.mask), 0);

  std::vector<int> all(index.items.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const auto cache = (dir / "cache").string();
  const auto feats = lying_instance_features(index, all, {}, cache, {});
  const auto again = lying_instance_features(index, all, {}, cache, {});  // from the cache
  ASSERT_EQ(feats.size(), 12u);
  EXPECT_EQ(feats[3].color_histogram, again[3].color_histogram);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(cache) / "a1_i1.features.bin"));

  CrossValidationOptions cvo;
  cvo.folds = 3;
  const std::vector<int> folds = lying_article_folds(index, articles, cvo);
  std::map<int, int> per_fold;
  for (int f : folds) ++per_fold[f];
  EXPECT_EQ(per_fold.size(), 3u);

  std::vector<const features::InstanceFeatures*> ptrs;
  for (const auto& f : feats) ptrs.push_back(&f);
  features::ArticleFeatureOptions fo;  // small codebook fits: this test checks plumbing, not words
  for (features::CodebookOptions* c : {&fo.sift_codebook, &fo.fpfh_codebook}) {
    c->max_iterations = 10;
    c->max_training_descriptors = 5000;
  }
  const std::vector<Eigen::MatrixXd> V = fold_article_vectors(articles, ptrs, folds, 3, fo);
  ASSERT_EQ(V.size(), 3u);
  EXPECT_EQ(V[0].cols(), features::kLowLevelSize);
  // Global blocks do not depend on the codebooks; the bag-of-words blocks do.
  EXPECT_TRUE(V[0].leftCols(features::kGlobalFeatureSize).isApprox(V[1].leftCols(features::kGlobalFeatureSize)));

  LcshOptions o;
  o.characteristic_svm.probability = false;
  const LyingCvResult r = cross_validate_lying({"socks", "cloth"}, articles, folds, V, o);
  EXPECT_EQ(r.tested_articles, 6);  // every article tested exactly once
  EXPECT_EQ(r.confusion_lcsh.sum(), 6.0);
  EXPECT_EQ(r.confusion_lch.sum(), 6.0);
  EXPECT_EQ(r.confusion_baseline.sum(), 6.0);
  EXPECT_EQ(r.confusion_lcsh.row(0).sum(), 3.0);
  EXPECT_EQ(r.curves.size(), 3u);
  // Leaving categories out: only socks -> one row, 3 articles.
  const LyingCvResult only = cross_validate_lying({"socks", "shirt"}, articles, folds, V, o);
  EXPECT_EQ(only.tested_articles, 3);
}

TEST(LyingEvaluation, MeanTprAndRowNormalisationOnConstructedCounts) {
  Eigen::MatrixXd c(3, 3);
  c << 8, 2, 0,  //
      1, 1, 2,   //
      0, 0, 0;   // no test article: left out of the mean
  EXPECT_DOUBLE_EQ(mean_tpr(c), (0.8 + 0.25) / 2);
  const Eigen::MatrixXd n = row_normalised(c);
  EXPECT_DOUBLE_EQ(n(1, 2), 0.5);
  EXPECT_DOUBLE_EQ(n.row(2).sum(), 0.0);
}

TEST(LyingEvaluation, DisagreeingInstancesOfOneArticleThrow) {
  core::DatasetIndex index;
  core::DatasetItem a, b;
  a.id = "x0";
  b.id = "x1";
  a.article = b.article = 3;
  a.category = "pants";
  b.category = "shorts";
  index.items = {a, b};
  EXPECT_THROW(group_lying_articles(index), Error);
  index.items[1].category = "underwear";  // no lying category: left out
  EXPECT_EQ(group_lying_articles(index).size(), 1u);
}

}  // namespace
}  // namespace clothsense::classification
