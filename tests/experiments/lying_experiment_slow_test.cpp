#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/experiments/lying.hpp"
#include "support/test_paths.hpp"

namespace clothsense::experiments {
namespace {

TEST(LyingExperiment, Seed1QuickRunHasTheIssuesKeysAndRepeatsItself) {
  const auto dir = test::fresh_temp_dir("quick");
  ExperimentContext ctx;
  ctx.out_dir = dir.string();
  ctx.quick = true;
  run_lying_experiment(ctx);
  const nlohmann::json j = nlohmann::json::parse(core::read_text_file((dir / "lying.json").string()));
  const nlohmann::json& r = j.at("results");
  for (const char* m : {"baseline", "L-C-H", "L-C-S-H"})
    for (const char* s : {"3", "4", "7"})
      for (const char* f : {"local", "global", "local+global"}) {
        const double tpr = r.at("summary").at(m).at(s).at(f).get<double>();
        // [Diss] reports this cell (Table 6.1; L-C-H from Tables 3.6 / 3.7, which have no 4-category row).
        if (std::string(m) != "L-C-H") {
          EXPECT_TRUE(r.at("diss_summary").at(m).at(s).contains(f)) << m << " " << s << " " << f;
        } else if (std::string(s) != "4") {
          EXPECT_TRUE(r.at("diss_lch").at(s).contains(f)) << s << " " << f;
        }
        const auto& c = r.at("confusion").at(m).at(s).at(f);
        const auto mat = c.at("matrix").get<std::vector<std::vector<double>>>();
        ASSERT_EQ(mat.size(), c.at("categories").size());
        double diag = 0;
        for (std::size_t w = 0; w < mat.size(); ++w) {
          double row = 0;
          for (double v : mat[w]) row += v;
          EXPECT_NEAR(row, 1.0, 1e-9) << m << " " << s << " " << f;  // every category has test articles
          diag += mat[w][w];
        }
        EXPECT_NEAR(diag / static_cast<double>(mat.size()), tpr, 1e-9);  // mean TPR = mean diagonal
      }
  EXPECT_EQ(r.at("characteristic_accuracy").size(), 27u);
  // Beyond [Diss]: the outline classifier per category set, with its interval around it; the characteristic
  // rates of both settings.
  for (const char* key : {"outline_svm", "outline_svm_trained"})  // the quick run has a training set of 14 articles
    for (const char* s : {"3", "4", "7"}) {
      const double rate = r.at(key).at("summary").at(s).get<double>();
      const auto& iv = r.at(key).at("mean_tpr_interval_95").at(s);
      EXPECT_LE(iv[0].get<double>(), rate) << key << " " << s;
      EXPECT_GE(iv[1].get<double>(), rate) << key << " " << s;
      EXPECT_EQ(r.at(key).at("confusion").at(s).at("categories").size(), std::stoul(s)) << key;
    }
  EXPECT_EQ(j.at("config").at("training_set").at("articles"), 14);
  for (const char* k : {"[Diss]", "*", "outline detectors"}) {
    EXPECT_EQ(r.at("characteristic_rates").at("rates").at(k).size(), 27u) << k;
    const double b = r.at("characteristic_rates").at("mean_balanced_accuracy").at(k).get<double>();
    EXPECT_GE(b, 0.0) << k;
    EXPECT_LE(b, 1.0) << k;
  }
  EXPECT_EQ(r.at("dataset").at("articles"), 21);
  // L-C-S-H on the outline detectors against the outline SVM: the paired difference's interval holds the difference.
  const auto& ol = r.at("outline_lcsh");
  const double diff = ol.at("lcsh_mean_tpr").get<double>() - ol.at("baseline_mean_tpr").get<double>();
  EXPECT_LE(ol.at("difference_interval_95")[0].get<double>(), diff + 1e-12);
  EXPECT_GE(ol.at("difference_interval_95")[1].get<double>(), diff - 1e-12);
  EXPECT_EQ(ol.at("lcsh_beats_baseline").get<bool>(), ol.at("difference_interval_95")[0].get<double>() > 0);
  EXPECT_EQ(ol.at("baseline"), "outline SVM + training set");

  // A second run reuses the cached data and gives the same results.
  run_lying_experiment(ctx);
  const nlohmann::json again = nlohmann::json::parse(core::read_text_file((dir / "lying.json").string()));
  EXPECT_EQ(again.at("results"), r);
}

}  // namespace
}  // namespace clothsense::experiments
