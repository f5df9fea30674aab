#include <gtest/gtest.h>

#include "clothsense/core/rng.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "support/test_paths.hpp"

namespace clothsense::experiments {
namespace {

// One quick simulated pile cleared end to end (issue 5): three coarse garments dropped on the table of the
// simulated cell, cleared by the isolation skill driving SimRobot through core::Robot, scored by the world.
TEST(IsolationExperiment, QuickPileOfThreeIsClearedEndToEndSeed5) {
  IsolationPileOptions o = isolation_pile_defaults(/*quick=*/true);
  o.garments = 3;
  o.keep_figures = true;
  const IsolationPileResult r = run_isolation_pile(5, o);
  EXPECT_EQ(r.items, 3);
  EXPECT_TRUE(r.cleared) << r.left_on_table << " left, loop stopped: " << r.stop_reason;
  EXPECT_EQ(r.extracted, 3);
  EXPECT_EQ(r.stop_reason, "cleared");
  ASSERT_FALSE(r.attempts_per_item.empty());
  for (int a : r.attempts_per_item) EXPECT_GE(a, 1);
  EXPECT_EQ(r.figure_columns.size(), r.attempts_per_item.size());
  // The stereo saw most of the garments.
  ASSERT_GT(r.fg_px, 0);
  EXPECT_GT(static_cast<double>(r.fg_valid_px) / r.fg_px, 0.3);
}

// Same seed, same output whether the pile was just dropped or read back from the cache: the first run of an empty
// folder and every later one clear it the same way. The experiment's first quick pile of seed 1 differed before
// (the dropped world kept its contact lists and their schedule): 1.0 against 1.4 attempts per item.
TEST(IsolationExperiment, APileJustDroppedAndOneReadFromTheCacheAreClearedTheSameWayExperimentSeed1) {
  IsolationPileOptions o = isolation_pile_defaults(/*quick=*/true);
  o.garments = 3;
  o.cache_dir = test::fresh_temp_dir("isolation_pile_cache").string();
  const std::uint64_t pile_seed = core::derive_seed(1, 500);  // the experiment's pile 0 of seed 1
  const IsolationPileResult dropped = run_isolation_pile(pile_seed, o);
  const IsolationPileResult cached = run_isolation_pile(pile_seed, o);  // the pile from the cache
  EXPECT_EQ(dropped.attempts_per_item, cached.attempts_per_item);
  EXPECT_EQ(dropped.grasp_height_error_m, cached.grasp_height_error_m);
  EXPECT_EQ(dropped.fg_px, cached.fg_px);
  EXPECT_EQ(dropped.fg_valid_px, cached.fg_valid_px);
  EXPECT_EQ(dropped.fg_bad_px, cached.fg_bad_px);
  EXPECT_EQ(dropped.extracted, cached.extracted);
  EXPECT_EQ(dropped.stop_reason, cached.stop_reason);
}

}  // namespace
}  // namespace clothsense::experiments
