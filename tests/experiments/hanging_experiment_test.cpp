#include "clothsense/experiments/hanging.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "support/test_paths.hpp"

namespace clothsense::experiments {
namespace {

// A folder in the layout of the world's `hanging` dataset: 6 categories × 2 articles × 6 views of
// distinct shapes (the category decides the shape, views jitter position and size a little).
std::string write_toy_hanging_dataset(const std::filesystem::path& dir, std::uint64_t seed) {
  const std::vector<std::string> cats = {"short_sleeve_shirt", "long_sleeve_shirt", "pants", "shorts", "socks", "underwear"};
  core::DatasetIndex idx;
  idx.kind = "hanging";
  idx.seed = seed;
  idx.quick = true;
  const cv::Mat background(240, 200, CV_8UC3, cv::Scalar(235, 235, 235));
  cv::imwrite((dir / "background.png").string(), background);
  int article = 0;
  for (std::size_t c = 0; c < cats.size(); ++c)
    for (int a = 0; a < 2; ++a, ++article)
      for (int v = 0; v < 6; ++v) {
        core::Rng rng(core::derive_seed(seed, static_cast<std::uint64_t>(article * 10 + v)));
        cv::Mat img = background.clone();
        const cv::Point centre(100 + rng.uniform_int(-3, 3), 120 + rng.uniform_int(-3, 3));
        const double s = 1.0 + rng.uniform(-0.04, 0.04);
        const cv::Size axes(static_cast<int>((10 + 8 * static_cast<double>(c)) * s), static_cast<int>((60 + 8 * static_cast<double>(c)) * s));  // areas 600 .. 5000 px·π
        cv::ellipse(img, centre, axes, 0, 0, 360, cv::Scalar(60, 40 + 30 * a, 150), cv::FILLED);
        core::DatasetItem item;
        item.id = "a" + std::to_string(article) + "_g" + std::to_string(v / 2) + "_v" + std::to_string(v % 2);
        item.article = article;
        item.category = cats[c];
        item.instance = v;
        const std::string file = (dir / (item.id + ".color.png")).string();
        cv::imwrite(file, img);
        item.files["color"] = file;
        item.files["background"] = (dir / "background.png").string();
        idx.items.push_back(item);
      }
  core::write_dataset_index(dir.string(), idx);
  return dir.string();
}

TEST(HangingExperiment, QuickRunOnToyDatasetWritesAllKeysSeed1) {
  const auto root = clothsense::test::fresh_temp_dir("exp");
  std::filesystem::create_directories(root / "data");
  const std::string data = write_toy_hanging_dataset(root / "data", 1);
  ExperimentContext ctx;
  ctx.out_dir = (root / "out").string();
  ctx.quick = true;
  run_hanging_experiment_on(data, ctx);
  const auto j = nlohmann::json::parse(core::read_text_file((root / "out" / "hanging.json").string()));
  EXPECT_EQ(j.at("experiment"), "hanging");
  const auto& r = j.at("results");
  for (const char* k : {"image_loo", "train_test", "multi_view", "article_disjoint_loo"}) {
    ASSERT_TRUE(r.contains(k)) << k;
    // The eight tests of [Diss Table 3.3]; (d) and (c) also hold the learned method, scored leave one article out.
    const bool with_shape = std::string(k) == "multi_view" || std::string(k) == "article_disjoint_loo";
    EXPECT_EQ(r.at(k).size(), with_shape ? 9u : 8u) << k;
    EXPECT_EQ(r.at(k).contains("shape_svm"), with_shape) << k;
    for (const auto& [test, rates] : r.at(k).items()) {
      EXPECT_EQ(rates.size(), 7u) << k << " " << test;  // six categories + mean
      double sum = 0;  // every category has views: the mean is the mean of the six category rates
      for (const auto& [name, rate] : rates.items())
        if (name != "mean") sum += rate.get<double>();
      EXPECT_NEAR(rates.at("mean").get<double>(), sum / 6.0, 1e-12) << k << " " << test;
    }
  }
  // Well-separated shapes: the area alone classifies every protocol perfectly.
  EXPECT_EQ(r.at("image_loo").at("area").at("mean").get<double>(), 1.0);
  EXPECT_EQ(r.at("article_disjoint_loo").at("area").at("mean").get<double>(), 1.0);
  EXPECT_EQ(r.at("multi_view").at("combo_a").at("mean").get<double>(), 1.0);
  EXPECT_EQ(r.at("views_curve").at("views"), nlohmann::json({1, 2, 4, 6}));
  EXPECT_EQ(r.at("shape_svm").at("views_curve").at("views"), nlohmann::json({1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.at("shape_svm").at("folds").get<int>(), 12);  // one per article
  EXPECT_EQ(r.at("presets").at("default"), "shape_svm");
  EXPECT_EQ(r.at("diss").at("combo_a_single_view_mean").get<double>(), 0.6283);
  EXPECT_TRUE(std::filesystem::exists(root / "out" / "hanging_fig_3_21_image_loo.png"));
  EXPECT_TRUE(std::filesystem::exists(root / "out" / "hanging_views_curve.png"));
  EXPECT_TRUE(std::filesystem::exists(root / "out" / "hanging.md"));
}

TEST(HangingExperiment, TheDefaultsTrainedOnOtherArticlesAreScoredOnEveryViewSeeds1And2) {
  // Training set: the toy articles of seed 2; scored: those of seed 1 (other jitters and sizes, same shapes per
  // category), so every view is classified by a model that never saw its article.
  const auto root = clothsense::test::fresh_temp_dir("exp_trained");
  std::filesystem::create_directories(root / "data");
  std::filesystem::create_directories(root / "train");
  const std::string data = write_toy_hanging_dataset(root / "data", 1);
  const std::string train = write_toy_hanging_dataset(root / "train", 2);
  ExperimentContext ctx;
  ctx.out_dir = (root / "out").string();
  ctx.quick = true;
  run_hanging_experiment_on(data, ctx, {}, -1.0, train);
  const auto j = nlohmann::json::parse(core::read_text_file((root / "out" / "hanging.json").string()));
  const auto& t = j.at("results").at("shape_svm_trained");
  EXPECT_EQ(t.at("train_articles").get<int>(), 12);
  EXPECT_EQ(t.at("train_views").get<int>(), 72);
  // Six shapes of distinct aspect: every view and every article is classified right.
  EXPECT_EQ(t.at("single_view").at("mean").get<double>(), 1.0);
  EXPECT_EQ(t.at("multi_view").at("mean").get<double>(), 1.0);
  EXPECT_EQ(t.at("multi_view_5_views").at("mean").get<double>(), 1.0);
  EXPECT_EQ(t.at("views_curve").at("views"), nlohmann::json({1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(std::filesystem::exists(root / "out" / "hanging_confusion_shape_svm_trained.png"));
  const std::string md = core::read_text_file((root / "out" / "hanging.md").string());
  EXPECT_NE(md.find("the defaults trained on other articles"), std::string::npos);
}

TEST(HangingExperiment, TrainingSetOptionsOutOfRangeAreRejected) {
  HangingExperimentOptions o;
  o.train_items = 0;  // no training set
  EXPECT_FALSE(o.validate());
  o.train_items = 1001;
  EXPECT_TRUE(o.validate());
  o.train_items = 40;
  o.train_grasps = 0;
  EXPECT_TRUE(o.validate());
  EXPECT_NE(o.flags().find("--train-grasps 0"), std::string::npos);
}

TEST(HangingExperiment, MissingDatasetIsAnError) {
  ExperimentContext ctx;
  ctx.out_dir = clothsense::test::fresh_temp_dir("none").string();
  EXPECT_THROW(run_hanging_experiment_on(ctx.out_dir + "/nothing", ctx), Error);
}

}  // namespace
}  // namespace clothsense::experiments
