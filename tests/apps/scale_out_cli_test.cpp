// Scale-out from the command line: `--shard`, `--threads`, `simulate merge` and `experiment merge` (README,
// "Scaling out"). The byte-for-byte equality of merged shards is tested in the library (datasets_test.cpp).

#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

TEST(ScaleOutCli, ShardsInFoldersOfTheirOwnMergeIntoOneDataset) {
  const auto dir = fresh_temp_dir("merge");
  for (const char* shard : {"0", "1"}) {
    const auto r = run_cli("simulate lying --quick --count 1 --seed 4 --quiet --threads 2 --shard " + std::string(shard) +
                               "/2 --out '" + (dir / ("s" + std::string(shard))).string() + "'",
                           dir / ("run" + std::string(shard)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("index.json not written yet"), std::string::npos) << r.out;
  }
  // One shard is not the whole dataset: refused in one line, nothing written.
  const auto lone = run_cli("simulate merge --out '" + (dir / "lone").string() + "' '" + (dir / "s0").string() + "'",
                            dir / "lone_run");
  EXPECT_EQ(lone.exit_code, 1) << lone.err;
  EXPECT_EQ(line_count(lone.err), 1) << lone.err;
  EXPECT_NE(lone.err.find("1 of 2 lying units"), std::string::npos) << lone.err;
  EXPECT_FALSE(fs::exists(dir / "lone"));
  const auto r = run_cli("simulate merge --out '" + (dir / "all").string() + "' '" + (dir / "s0").string() + "' '" +
                             (dir / "s1").string() + "'",
                         dir / "merge_run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 items from 2 shard folders"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "all" / "index.json"));
}

TEST(ScaleOutCli, BadShardOrThreadsFailInOneLineAndWriteNothing) {
  const auto dir = fresh_temp_dir("bad");
  const auto shard = run_cli("experiment hanging --quick --quiet --shard 2/2 --out '" + (dir / "a").string() + "'",
                             dir / "run_a");
  EXPECT_EQ(shard.exit_code, 1) << shard.err;
  EXPECT_EQ(line_count(shard.err), 1) << shard.err;
  EXPECT_NE(shard.err.find("--shard"), std::string::npos) << shard.err;
  EXPECT_FALSE(fs::exists(dir / "a"));
  const auto threads =
      run_cli("simulate lying --quick --quiet --threads 0 --out '" + (dir / "b").string() + "'", dir / "run_b");
  EXPECT_EQ(threads.exit_code, 2) << threads.err;  // a usage error
  EXPECT_NE(threads.err.find("--threads"), std::string::npos) << threads.err;
  EXPECT_FALSE(fs::exists(dir / "b"));
  const auto merge = run_cli("experiment merge --out '" + (dir / "c").string() + "' '" + dir.string() + "'", dir / "run_c");
  EXPECT_EQ(merge.exit_code, 1) << merge.err;
  EXPECT_NE(merge.err.find("not an experiment output folder"), std::string::npos) << merge.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
}

}  // namespace
}  // namespace clothsense::test
