#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

TEST(Cli, HelpAndVersionExitZero) {
  const auto dir = fresh_temp_dir("help");
  CliResult r = run_cli("--help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("convert"), std::string::npos);
  r = run_cli("--version", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("clothsense 0."), std::string::npos);
  r = run_cli("convert --help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--out"), std::string::npos);
}

TEST(Cli, BadFlagIsAUsageErrorExit2) {
  const auto dir = fresh_temp_dir("badflag");
  CliResult r = run_cli("convert --no-such-flag", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  r = run_cli("", dir);
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("frobnicate", dir);
  EXPECT_EQ(r.exit_code, 2);
}

// Issue 22, item 5: CLI11 alone read --seed -1 and --seed 2^64 both as 18446744073709551615.
TEST(Cli, SeedOutsideUint64IsAUsageErrorNotAWrappedNumber) {
  const auto dir = fresh_temp_dir("seed");
  for (const std::string bad : {"-1", "18446744073709551616", "1e3", "0x10", "''"}) {
    const CliResult r = run_cli("simulate scene flat --out '" + (dir / "o").string() + "' --seed " + bad, dir);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("a seed is a whole number"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o")) << bad;
  }
  const std::string out = " --out '" + (dir / "o").string() + "'";
  for (const std::string& cmd : {"demo --quick" + out, "experiment unfolding --quick" + out, std::string("unfold plan --height h.png")}) {
    const CliResult r = run_cli(cmd + " --seed -1", dir);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("a seed is a whole number"), std::string::npos) << cmd << ": " << r.err;
  }
}

TEST(Cli, OptionsThatSizeWorkHaveBoundsNamedAsWritten) {
  // `unfold plan --smooth 1e6` filled 4 GB and `track --max-iterations 2147483647` ran for minutes; CLI11's
  // PositiveNumber printed 1.79e308 (in full) as the bound.
  const auto dir = fresh_temp_dir("bounds");
  const std::string out = " --out '" + (dir / "o").string() + "'";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unfold plan --height h.png --smooth 1e6", "--smooth: must be a number in [0, 50], got '1e6'"},
      {"unfold plan --height h.png --pixel-size -1", "--pixel-size: must be a number in (0, 1], got '-1'"},
      {"unfold plan --height h.png --lift nan", "--lift: must be a number in [0, 5], got 'nan'"},
      {"track seq" + out + " --max-iterations 2147483647", "--max-iterations: must be a number in [1, 10000]"},
      {"isolate --frame f --k 0", "--k: must be a number in (0, 1e+06], got '0'"},
      {"simulate lying --count 100001" + out, "--count: must be a number in [0, 100000]"}};
  for (const auto& [cmd, message] : cases) {
    const CliResult r = run_cli(cmd, dir);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find("179769"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(Cli, MissingInputIsExit1WithOneLineAndNoOutput) {
  const auto dir = fresh_temp_dir("missing");
  const auto out = dir / "out";
  const CliResult r = run_cli("convert --color '" + (dir / "nope.png").string() + "' --depth '" +
                                  (dir / "nope_d.png").string() + "' --out '" + out.string() + "'",
                              dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace clothsense::test
