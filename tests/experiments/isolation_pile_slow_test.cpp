#include <gtest/gtest.h>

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

}  // namespace
}  // namespace clothsense::experiments
