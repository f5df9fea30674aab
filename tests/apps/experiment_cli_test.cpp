// `clothsense experiment <name>`: the experiments' own flags reach their typed options; bad values fail with one
// line before anything is written.

#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

TEST(ExperimentCli, OutOfRangeValueFailsWithOneLineNamingTheFlagAndWritesNothing) {
  const auto dir = fresh_temp_dir("range");
  const auto r = run_cli("experiment isolation --quiet --piles 0 --out '" + (dir / "out").string() + "'", dir / "run");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--piles must be a whole number in [1, 1000], got 0"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(ExperimentCli, AMissingDataFolderFailsWithOneLineAndWritesNothing) {
  const auto dir = fresh_temp_dir("data");
  const auto r = run_cli("experiment hanging --quiet --data '" + (dir / "no_such_dataset").string() + "' --out '" +
                             (dir / "out").string() + "'",
                         dir / "run");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no_such_dataset"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(ExperimentCli, NonNumberIsAUsageError) {
  const auto dir = fresh_temp_dir("usage");
  const auto r =
      run_cli("experiment unfolding --quiet --max-pulls many --out '" + (dir / "out").string() + "'", dir / "run");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(ExperimentCli, HelpNamesEveryExperimentsOwnFlags) {
  const auto dir = fresh_temp_dir("help");
  const auto h = run_cli("experiment hanging --help", dir / "hanging");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* flag : {"--data", "--items", "--grasps", "--out", "--seed", "--quick"})
    EXPECT_NE(h.out.find(flag), std::string::npos) << flag;
  const auto p = run_cli("experiment pose --help", dir / "pose");
  for (const char* flag : {"--articles", "--motion", "--frame-log"})
    EXPECT_NE(p.out.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace clothsense::test
