// clothsense simulate <kind>: a quick one-article lying set, bad flags.

#include <gtest/gtest.h>

#include <filesystem>

#include "clothsense/core/dataset_index.hpp"
#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;

TEST(SimulateDatasetCli, QuickLyingWritesAReadableIndex_Seed3) {
  const fs::path scratch = fs::path(CLOTHSENSE_TEST_TMP_DIR) / "cli_simulate_lying";
  fs::remove_all(scratch);
  const auto r = clothsense::test::run_cli(
      "simulate lying --out '" + (scratch / "data").string() + "' --seed 3 --quick --count 1 --quiet", scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("index.json written"), std::string::npos) << r.out;
  const auto index = clothsense::core::read_dataset_index((scratch / "data").string());
  EXPECT_EQ(index.kind, "lying");
  EXPECT_EQ(index.seed, 3u);
  EXPECT_EQ(index.items.size(), 2u);
}

TEST(SimulateDatasetCli, BadShardAndMissingOutFail) {
  const fs::path scratch = fs::path(CLOTHSENSE_TEST_TMP_DIR) / "cli_simulate_bad";
  fs::remove_all(scratch);
  const auto bad = clothsense::test::run_cli("simulate pile --out '" + scratch.string() + "/d' --shard 2/2", scratch);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--shard"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(scratch / "d"));
  const auto missing = clothsense::test::run_cli("simulate track --quick", scratch);
  EXPECT_EQ(missing.exit_code, 2);
  const auto unknown = clothsense::test::run_cli("simulate sofa --out x", scratch);
  EXPECT_EQ(unknown.exit_code, 2);
}
