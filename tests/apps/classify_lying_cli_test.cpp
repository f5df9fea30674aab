#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"
#include "support/toy_lying_dataset.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

TEST(ClassifyLyingCli, Seed61TrainEvalPredictOnAToyDataset) {
  const auto dir = fresh_temp_dir("lying");
  const auto data = dir / "data";
  write_toy_lying_dataset(data, 3, 61);
  const auto model = dir / "m.json";
  CliResult r = run_cli("classify lying train --quiet --features global --data '" + data.string() + "' --model '" +
                            model.string() + "' --cache '" + (dir / "cache").string() + "'",
                        dir / "train");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(model));
  EXPECT_NE(r.out.find("trained on 6 articles of 2 categories"), std::string::npos) << r.out;

  r = run_cli("classify lying predict --model '" + model.string() + "' '" + (data / "a0_i0").string() + "'", dir / "p1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json one = nlohmann::json::parse(r.out);
  EXPECT_TRUE(one["category"].is_string());
  EXPECT_EQ(one["instances"], 1);
  EXPECT_EQ(one["characteristic_probabilities"].size(), 27u);

  r = run_cli("classify lying predict --model '" + model.string() + "' '" + data.string() + "'", dir / "p2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).size(), 6u);

  r = run_cli("classify lying eval --quiet --model '" + model.string() + "' --data '" + data.string() + "' --cache '" +
                  (dir / "cache").string() + "'",
              dir / "e");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev["articles"], 6);
  EXPECT_EQ(ev["L-C-S-H"]["categories"].size(), 2u);
}

// --method outline: the outline SVM trained, saved, loaded by eval and predict (which tell the model kinds apart
// by the file's format), and cross-validated; a model file that is not JSON is refused with one line.
TEST(ClassifyLyingCli, Seed64OutlineMethodTrainsEvaluatesAndPredicts) {
  const auto dir = fresh_temp_dir("lying");
  const auto data = dir / "data";
  write_toy_lying_dataset(data, 3, 64);
  const auto model = dir / "outline.json";
  CliResult r = run_cli("classify lying train --quiet --method outline --data '" + data.string() + "' --model '" +
                            model.string() + "'",
                        dir / "train");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("trained the outline SVM on 6 articles of 2 categories"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(model)).at("format"), "clothsense.lying_outline_model");

  r = run_cli("classify lying predict --model '" + model.string() + "' '" + (data / "a0_i0").string() + "'", dir / "p1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json one = nlohmann::json::parse(r.out);
  EXPECT_EQ(one["method"], "outline");
  EXPECT_EQ(one["instances"], 1);
  EXPECT_EQ(one["log_probability_sums"].size(), 2u);

  r = run_cli("classify lying eval --quiet --model '" + model.string() + "' --data '" + data.string() + "'", dir / "e");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev["articles"], 6);
  EXPECT_EQ(ev["outline"]["categories"].size(), 2u);

  r = run_cli("classify lying eval --quiet --method outline --folds 3 --data '" + data.string() + "'", dir / "cv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["articles"], 6);

  const auto junk = dir / "junk.json";
  std::ofstream(junk) << "not json";
  r = run_cli("classify lying predict --model '" + junk.string() + "' '" + data.string() + "'", dir / "bad");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not JSON"), std::string::npos) << r.err;
}

// The model file records the SVM settings: ours by default, libsvm's with --preset diss [Diss §3.6.1].
TEST(ClassifyLyingCli, Seed63PresetDissTrainsWithLibsvmDefaults) {
  const auto dir = fresh_temp_dir("lying");
  const auto data = dir / "data";
  write_toy_lying_dataset(data, 3, 63);
  auto svm_of = [&](const std::string& flags, const std::string& name) {
    const auto model = dir / (name + ".json");
    const CliResult r = run_cli("classify lying train --quiet --features global " + flags + " --data '" + data.string() +
                                    "' --model '" + model.string() + "' --cache '" + (dir / "cache").string() + "'",
                                dir / name);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(slurp(model)).at("options").at("baseline_svm") : nlohmann::json();
  };
  const nlohmann::json ours = svm_of("", "d"), diss = svm_of("--preset diss", "p");
  EXPECT_EQ(ours.at("gamma_rule"), "inverse_variance");
  EXPECT_EQ(ours.at("balance_classes"), true);
  EXPECT_EQ(diss.at("gamma_rule"), "inverse_dimension");
  EXPECT_EQ(diss.at("balance_classes"), false);
  EXPECT_EQ(diss.at("C"), 1.0);
}

TEST(ClassifyLyingCli, Seed62AnEmptyMaskOrADatasetOfTheOtherKindIsRefused) {
  const auto dir = fresh_temp_dir("refused");
  const auto data = dir / "data";
  write_toy_lying_dataset(data, 2, 62);
  const auto model = dir / "m.json";
  CliResult r = run_cli("classify lying train --quiet --features global --data '" + data.string() + "' --model '" +
                            model.string() + "'",
                        dir / "train");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // An all-zero mask predicted "shirt": there is no article to classify.
  const auto article = dir / "article";
  fs::create_directories(article);
  for (const auto& e : fs::directory_iterator(data / "a0_i0"))
    if (e.path().filename() != "index.json") fs::copy_file(e.path(), article / e.path().filename());
  const cv::Mat ids = cv::imread((article / "000000.mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(ids.empty());
  cv::imwrite((article / "000000.mask.png").string(), cv::Mat::zeros(ids.size(), CV_8U));
  r = run_cli("classify lying predict --model '" + model.string() + "' '" + article.string() + "'", dir / "p");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("000000.mask.png: the mask holds no article pixel"), std::string::npos) << r.err;
  // The hanging classifier refuses the lying dataset and writes no model.
  r = run_cli("classify hanging train --quiet --data '" + data.string() + "' --model '" + (dir / "h.cbor").string() + "'",
              dir / "h");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a lying dataset, not a hanging dataset"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "h.cbor"));
  // A model path that is a folder, read or written: one line naming it.
  r = run_cli("classify lying predict --model '" + dir.string() + "' '" + article.string() + "'", dir / "f");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a folder, not a file"), std::string::npos) << r.err;
  r = run_cli("classify lying train --quiet --features global --data '" + data.string() + "' --model '" +
                  article.string() + "'",
              dir / "w");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a folder (give a file name)"), std::string::npos) << r.err;
}

TEST(ClassifyLyingCli, BadInputExitsOneWithOneLine) {
  const auto dir = fresh_temp_dir("bad");
  CliResult r = run_cli("classify lying predict --model '" + (dir / "none.json").string() + "' '" + dir.string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  r = run_cli("classify lying train --data x", dir);  // --model missing
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace clothsense::test
