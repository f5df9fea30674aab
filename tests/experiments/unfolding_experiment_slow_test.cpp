#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/experiments/unfolding.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

// The quick unfolding experiment in the simulated world (about a minute on this machine).
TEST(UnfoldingExperiment, QuickRunSeed1WritesEveryKeyOfTheIssue) {
  const auto dir = fresh_temp_dir("quick");
  experiments::ExperimentContext ctx;
  ctx.out_dir = dir.string();
  ctx.seed = 1;
  ctx.quick = true;
  experiments::run_unfolding_experiment(ctx);
  const auto j = nlohmann::json::parse(core::read_text_file((dir / "unfolding.json").string()));
  EXPECT_EQ(j.at("experiment"), "unfolding");
  const auto& r = j.at("results");
  ASSERT_EQ(r.at("directions_difference").size(), 8u);
  for (const char* t : {"dropped", "folded", "placed"}) {
    const double a = r.at("phase1").at(t).at("initial"), b = r.at("phase1").at(t).at("final");
    EXPECT_GE(a, 0.0);
    EXPECT_LE(a, 1.0);
    EXPECT_GE(b, 0.0);
    EXPECT_LE(b, 1.0);
  }
  EXPECT_GE(r.at("curve").size(), 9u);  // the start and at least the eight phase-1 pulls
  EXPECT_EQ(r.at("episodes").size(), 6u);  // quick: 2 starts x 3 types
  for (const auto& e : r.at("episodes")) {
    EXPECT_TRUE(e.contains("type") && e.contains("seed") && e.contains("pulls") && e.contains("final_pc_flat") &&
                e.contains("final_nc"));
    EXPECT_LE(e.at("pulls").get<int>(), 10);
  }
  for (const char* k : {"median_final_pc_flat", "success_rate_95", "median_pulls_to_95", "median_final_nc", "diss"})
    EXPECT_TRUE(r.contains(k)) << k;
  EXPECT_DOUBLE_EQ(r.at("diss").at("both_phases_final_pc_flat").get<double>(), 0.9557);
  for (const char* f : {"unfolding.md", "unfolding_directions.png", "unfolding_phase1.png", "unfolding_flatness_curves.png",
                        "unfolding_folded_run.png", "unfolding_directions_difference.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // A second run reuses the cached starts and episodes and gives the same results.
  experiments::run_unfolding_experiment(ctx);
  const auto j2 = nlohmann::json::parse(core::read_text_file((dir / "unfolding.json").string()));
  EXPECT_EQ(j2.at("results"), j.at("results"));
}

}  // namespace
}  // namespace clothsense::test
