// `experiment all` (run_all_experiments) on stand-in experiments: what it gathers and how a failure is reported.

#include "clothsense/experiments/registry.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace clothsense::experiments {
namespace {

void writes_a_report(const ExperimentContext& ctx) {
  report::Report r("good", run_info(ctx, nlohmann::json::object(), ""));
  r.results["value"] = 42;
  r.add_markdown("## Section of good\n\nbody of good");
  r.write();
}

void fails(const ExperimentContext&) {
  throw Error("experiment bad", "the stand-in fails on purpose");
}

TEST(Registry, TheFiveExperimentsOfDissInOrder) {
  std::vector<std::string> names;
  for (const auto& e : experiment_registry()) {
    names.push_back(e.name);
    EXPECT_NE(e.run, nullptr) << e.name;
    EXPECT_FALSE(e.summary.empty()) << e.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"isolation", "hanging", "lying", "unfolding", "pose"}));
}

TEST(Registry, AllRunsEveryEntryNamesTheFailedOneAndGathersTheReports) {
  const auto dir = test::fresh_temp_dir("all");
  ExperimentContext ctx;
  ctx.out_dir = dir.string();
  ctx.seed = 3;
  const std::vector<ExperimentEntry> entries = {{"bad", "fails", fails, ""},
                                                {"good", "writes a report", writes_a_report, ""}};
  try {
    run_all_experiments(ctx, entries);
    FAIL() << "a failed experiment must make run_all_experiments throw";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("failed: bad"), std::string::npos) << what;
    EXPECT_EQ(what.find("good"), std::string::npos) << what;  // only the failed one is named
  }
  // The experiment after the failed one still ran.
  ASSERT_TRUE(std::filesystem::exists(dir / "good.json"));
  const std::string index = core::read_text_file((dir / "index.md").string());
  EXPECT_NE(index.find("Seed 3"), std::string::npos) << index;
  EXPECT_NE(index.find("| bad | fails | FAILED: experiment bad: the stand-in fails on purpose |"), std::string::npos)
      << index;
  EXPECT_NE(index.find("| good | writes a report | ok |"), std::string::npos) << index;
  // The good report is gathered with its headings one level down.
  EXPECT_NE(index.find("\n## Experiment: good\n"), std::string::npos) << index;
  EXPECT_NE(index.find("\n### Section of good\n\nbody of good"), std::string::npos) << index;
}

TEST(Registry, AllWithoutFailuresDoesNotThrow) {
  const auto dir = test::fresh_temp_dir("all_ok");
  ExperimentContext ctx;
  ctx.out_dir = dir.string();
  EXPECT_NO_THROW(run_all_experiments(ctx, {{"good", "writes a report", writes_a_report, ""}}));
  EXPECT_TRUE(std::filesystem::exists(dir / "index.md"));
}

}  // namespace
}  // namespace clothsense::experiments
