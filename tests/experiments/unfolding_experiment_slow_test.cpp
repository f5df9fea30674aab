#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/experiments/context.hpp"
#include "clothsense/experiments/unfolding.hpp"
#include "support/sharded_runs.hpp"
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
  // Phase 1 only pulls outward from the first flat state it reaches: it never ends less flat than it started.
  for (const char* t : {"dropped", "folded", "placed"})
    EXPECT_GE(r.at("phase1").at(t).at("final").get<double>(), r.at("phase1").at(t).at("initial").get<double>()) << t;
  EXPECT_GE(r.at("curve").size(), 9u);  // the start and at least the eight phase-1 pulls
  EXPECT_EQ(r.at("episodes").size(), 6u);  // quick: 2 starts x 3 types
  for (const auto& e : r.at("episodes")) {
    EXPECT_TRUE(e.contains("type") && e.contains("seed") && e.contains("pulls") && e.contains("final_pc_flat") &&
                e.contains("final_nc"));
    EXPECT_LE(e.at("pulls").get<int>(), 10);
  }
  for (const char* k : {"median_final_pc_flat", "success_rate_95", "median_pulls_to_95", "median_final_nc", "diss"})
    EXPECT_TRUE(r.contains(k)) << k;
  // The statistics from the episodes they summarise (oracle: recomputed here).
  std::vector<double> finals;
  int reached = 0;
  for (const auto& e : r.at("episodes")) {
    finals.push_back(e.at("final_pc_flat").get<double>());
    reached += e.at("pulls_to_95").is_null() ? 0 : 1;  // reached 95 % at some pull
  }
  std::sort(finals.begin(), finals.end());
  EXPECT_DOUBLE_EQ(r.at("median_final_pc_flat").get<double>(), 0.5 * (finals[2] + finals[3]));  // 6 episodes
  EXPECT_DOUBLE_EQ(r.at("success_rate_95").get<double>(), reached / 6.0);
  EXPECT_EQ(r.at("episodes_reaching_95").get<int>(), reached);
  // The Wilson interval holds the rate and stays in [0, 1].
  const auto iv = r.at("success_rate_95_interval_95");
  EXPECT_LE(0.0, iv.at(0).get<double>());
  EXPECT_LE(iv.at(0).get<double>(), reached / 6.0);
  EXPECT_LE(reached / 6.0, iv.at(1).get<double>());
  EXPECT_LE(iv.at(1).get<double>(), 1.0);
  // Seed 1, quick: the dropped start's PC_flat, pinned so that a change of the world or the driver shows
  // (the value of commit 556d1b3: the faster cloth's pair lists and sweep order and the renderer's noise streams
  // moved it from 0.6668717790939158).
  EXPECT_NEAR(r.at("phase1").at("dropped").at("initial").get<double>(), 0.61085468725131309, 1e-12);
  for (const char* f : {"unfolding.md", "unfolding_directions.png", "unfolding_phase1.png", "unfolding_flatness_curves.png",
                        "unfolding_folded_run.png", "unfolding_directions_difference.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // A second run reuses the cached starts and episodes and gives the same results.
  experiments::run_unfolding_experiment(ctx);
  const auto j2 = nlohmann::json::parse(core::read_text_file((dir / "unfolding.json").string()));
  EXPECT_EQ(j2.at("results"), j.at("results"));
}


// Beyond [Diss] (issue 19): --cloths towel adds the towel from the four start types beside the protocol, which stays
// as it was (same episodes, same pooled numbers as a run without it); a second run gives the same results.
TEST(UnfoldingExperiment, QuickTowelRunAddsItsFourStartsAndLeavesTheProtocolAsItWas_Seed3) {
  experiments::UnfoldingExperimentOptions o;
  o.starts = 1;
  o.max_pulls = 3;
  experiments::ExperimentContext plain;
  plain.out_dir = fresh_temp_dir("plain").string();
  plain.seed = 3;
  plain.quick = true;
  experiments::run_unfolding_experiment(plain, o);
  experiments::ExperimentContext ext = plain;
  ext.out_dir = fresh_temp_dir("towel").string();
  o.cloths = "towel";
  experiments::run_unfolding_experiment(ext, o);
  const auto a = nlohmann::json::parse(core::read_text_file(plain.out_dir + "/unfolding.json")).at("results");
  const auto j = nlohmann::json::parse(core::read_text_file(ext.out_dir + "/unfolding.json"));
  const auto& r = j.at("results");
  EXPECT_EQ(r.at("episodes"), a.at("episodes"));
  EXPECT_EQ(r.at("pooled"), a.at("pooled"));
  EXPECT_EQ(r.at("protocol_best"), a.at("best"));
  for (const char* m : {"diss", "flap"}) {
    EXPECT_EQ(r.at("methods").at(m).at("washcloth"), a.at("methods").at(m).at("washcloth")) << m;
    for (const char* t : {"dropped", "folded", "two_folds", "crumpled"}) {
      const auto& st = r.at("methods").at(m).at("towel").at(t);
      EXPECT_EQ(st.at("episodes"), 1) << m << " " << t;
      for (const char* k : {"median_final_nc", "median_final_pc_flat", "success_rate_95", "median_pulls_to_95"})
        EXPECT_TRUE(st.contains(k)) << m << " " << t << " " << k;
    }
  }
  EXPECT_TRUE(r.at("best") == "diss" || r.at("best") == "flap");
  EXPECT_EQ(r.at("best_pooled").at("episodes"), 4);  // the towel's four starts
  EXPECT_EQ(r.at("best_pooled_over").size(), 4u);
  EXPECT_GT(r.at("flat_references").at("towel").at("pc_flat").get<double>(), 0.95);  // its own flat spread is flat
  for (const char* f : {"unfolding_coverage_towel.png", "unfolding_strip_dropped.png", "unfolding_strip_crumpled.png"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(ext.out_dir) / f)) << f;
  experiments::run_unfolding_experiment(ext, o);
  EXPECT_EQ(nlohmann::json::parse(core::read_text_file(ext.out_dir + "/unfolding.json")).at("results"), r);
}

// Scale-out of an experiment: two shards (each on a pool of two threads) into folders of their own, merged, then
// one unsharded run there: the same results and the same cached data as one serial run.
TEST(UnfoldingExperiment, TwoShardsMergedGiveTheResultsOfOneSerialRun) {
  experiments::UnfoldingExperimentOptions o;
  o.starts = 1;
  o.max_pulls = 3;
  experiments::ExperimentContext serial;
  serial.out_dir = fresh_temp_dir("serial").string();
  serial.seed = 2;
  serial.quick = true;
  experiments::run_unfolding_experiment(serial, o);

  core::TaskPool pool(2);
  const experiments::ExperimentContext merged =
      shard_and_merge(serial, 2, pool, "unfolding.json",
                      [&](const experiments::ExperimentContext& c) { experiments::run_unfolding_experiment(c, o); });
  const auto episodes = tree_bytes(std::filesystem::path(merged.out_dir) / "data" / "unfolding-episodes-quick");
  EXPECT_EQ(episodes, tree_bytes(std::filesystem::path(serial.out_dir) / "data" / "unfolding-episodes-quick"));
  experiments::run_unfolding_experiment(merged, o);
  const auto a = nlohmann::json::parse(core::read_text_file(serial.out_dir + "/unfolding.json"));
  const auto b = nlohmann::json::parse(core::read_text_file(merged.out_dir + "/unfolding.json"));
  EXPECT_EQ(a.at("results"), b.at("results"));
  // The merged episodes were used as they were: the unsharded run made none of them again.
  EXPECT_EQ(episodes, tree_bytes(std::filesystem::path(merged.out_dir) / "data" / "unfolding-episodes-quick"));
}

}  // namespace
}  // namespace clothsense::test
