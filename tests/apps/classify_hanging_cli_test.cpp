// clothsense classify hanging train | eval | predict, end to end on a toy dataset folder.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/dataset_index.hpp"
#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense {
namespace {

// Two categories of clearly different shape (tall bar, wide ellipse), 2 articles × 3 views each.
void write_toy_dataset(const std::filesystem::path& dir) {
  core::DatasetIndex idx;
  idx.kind = "hanging";
  for (int article = 0; article < 4; ++article)
    for (int v = 0; v < 3; ++v) {
      cv::Mat img(200, 160, CV_8UC3, cv::Scalar(235, 235, 235));
      const cv::Point c(80 + v, 100 - v);
      if (article % 2 == 0) cv::rectangle(img, cv::Rect(c.x - 12, c.y - 80 + article, 24, 160 - 2 * article), cv::Scalar(50, 50, 150), cv::FILLED);
      else cv::ellipse(img, c, cv::Size(70 - article, 35), 0, 0, 360, cv::Scalar(150, 60, 40), cv::FILLED);
      core::DatasetItem item;
      item.id = "a" + std::to_string(article) + "_v" + std::to_string(v);
      item.article = article;
      item.category = article % 2 == 0 ? "pants" : "underwear";
      item.instance = v;
      const auto file = dir / (item.id + ".color.png");
      cv::imwrite(file.string(), img);
      item.files["color"] = file.string();
      idx.items.push_back(item);
    }
  core::write_dataset_index(dir.string(), idx);
}

TEST(ClassifyHangingCli, TrainEvalPredict) {
  const auto dir = test::fresh_temp_dir("cli");
  write_toy_dataset(dir);
  const auto model = dir / "hanging.model";
  const test::CliResult train =
      test::run_cli("classify hanging train --quiet --test combo_b --data '" + dir.string() + "' --model '" + model.string() + "'", dir / "t");
  ASSERT_EQ(train.exit_code, 0) << train.err;
  EXPECT_EQ(nlohmann::json::parse(train.out).at("references"), 12);
  ASSERT_TRUE(std::filesystem::exists(model));

  const test::CliResult predict = test::run_cli(
      "classify hanging predict --model '" + model.string() + "' '" + (dir / "a1_v0.color.png").string() + "' '" +
          (dir / "a1_v2.color.png").string() + "'",
      dir / "p");
  ASSERT_EQ(predict.exit_code, 0) << predict.err;
  const auto p = nlohmann::json::parse(predict.out);
  EXPECT_EQ(p.at("category"), "underwear");
  EXPECT_EQ(p.at("views").size(), 2u);
  EXPECT_TRUE(p.at("category_distances").contains("pants"));

  const test::CliResult eval = test::run_cli(
      "classify hanging eval --quiet --data '" + dir.string() + "' --model '" + model.string() + "'", dir / "e");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(nlohmann::json::parse(eval.out).at("multi_view").at("mean"), 1.0);  // its own training data

  const test::CliResult bad = test::run_cli("classify hanging predict --model '" + (dir / "a0_v0.color.png").string() +
                                                "' '" + (dir / "a0_v0.color.png").string() + "'",
                                            dir / "b");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(test::line_count(bad.err), 1) << bad.err;
  EXPECT_EQ(test::run_cli("classify hanging train --data x", dir / "u").exit_code, 2);
}

// --preset picks the test (the defaults' shape SVM, [Diss]'s Combo A); --test given beside it wins.
TEST(ClassifyHangingCli, PresetChoosesTheTestAndAnExplicitTestWins) {
  const auto dir = test::fresh_temp_dir("cli");
  write_toy_dataset(dir);
  auto trained_test = [&](const std::string& flags, const std::string& name) {
    const auto model = dir / (name + ".model");
    const test::CliResult r = test::run_cli("classify hanging train --quiet " + flags + " --data '" + dir.string() +
                                                "' --model '" + model.string() + "'",
                                            dir / name);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out).at("test").get<std::string>() : std::string();
  };
  EXPECT_EQ(trained_test("", "d"), "shape_svm");
  EXPECT_EQ(trained_test("--test binary_edges", "b"), "binary_edges");
  EXPECT_EQ(trained_test("--preset diss", "p"), "combo_a");
  EXPECT_EQ(trained_test("--preset diss --test canny_edges", "o"), "canny_edges");
  const test::CliResult bad = test::run_cli("classify hanging train --preset dis --data '" + dir.string() +
                                                "' --model '" + (dir / "x.model").string() + "'",
                                            dir / "b");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--preset"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.model"));
}

}  // namespace
}  // namespace clothsense
