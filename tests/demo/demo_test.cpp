// `clothsense demo` (demo/demo.hpp): options, the embedded pile's make-up, and the CLI contract at the quick
// size — determinism with timings removed, an unusable output folder, an interrupted run.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/demo/demo.hpp"
#include "demo_stages.hpp"
#include "support/cli_runner.hpp"
#include "support/cli_spawn.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;
using clothsense::demo::DemoOptions;
using nlohmann::json;

namespace {

bool cli_exists() { return fs::exists(CLOTHSENSE_CLI_PATH); }

#define REQUIRE_CLI() \
  ASSERT_TRUE(cli_exists()) << "build the clothsense target first (" << CLOTHSENSE_CLI_PATH << " is missing)"

std::size_t count_files(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

}  // namespace

TEST(DemoOptions, DefaultsAndQuickAreValidAndBadValuesAreRejected) {
  EXPECT_FALSE(DemoOptions().validate());
  EXPECT_FALSE(DemoOptions::quick().validate());
  EXPECT_EQ(DemoOptions().out_dir, "clothsense-demo");
  EXPECT_GE(DemoOptions().garments, 5);  // "about six garments"
  DemoOptions o;
  o.garments = 0;
  EXPECT_TRUE(o.validate());
  o = DemoOptions();
  o.training_articles = 0;
  EXPECT_TRUE(o.validate());
  o = DemoOptions();
  o.hold_keyframe_dt_s = 2 * o.hold_phase_s;
  EXPECT_TRUE(o.validate());
  o = DemoOptions();
  o.out_dir.clear();
  EXPECT_TRUE(o.validate());
}

TEST(DemoPile, HoldsAWashclothAndMixedCategoriesTheClassifiersKnow) {
  namespace demo = clothsense::demo;
  const auto& cats = demo::demo_categories();
  ASSERT_EQ(cats.front(), clothsense::core::Category::kCloth);  // the pile's first garment is the washcloth
  EXPECT_EQ(std::set<clothsense::core::Category>(cats.begin(), cats.end()).size(), cats.size());
  // Every category has a lying category (the L-C-S-H model must know what the pile holds).
  for (auto c : cats) EXPECT_TRUE(clothsense::core::lying_category(c)) << clothsense::core::category_name(c);
  const auto g = demo::make_demo_garment(clothsense::core::Category::kCloth, 42, DemoOptions());
  EXPECT_GE(g.width_m, 0.25);  // a washcloth of [Diss ch. 4]: 25–35 cm sides
  EXPECT_LE(g.width_m, 0.35);
  EXPECT_EQ(g.seed, 42u);
  EXPECT_TRUE(demo::is_cloth_type(g.category));
  EXPECT_FALSE(demo::is_cloth_type(clothsense::core::Category::kShortSleeveShirt));
}

TEST(DemoCli, OutputBelowARegularFileFailsWithOneLineAndWritesNothing) {
  REQUIRE_CLI();
  const fs::path tmp = clothsense::test::fresh_temp_dir("unwritable");
  const fs::path file = tmp / "a_file";
  clothsense::core::write_text_file(file.string(), "not a folder\n");
  // Tests run as root, so permissions do not stop writes: a path below a regular file cannot be created by anyone.
  const auto r = clothsense::test::run_cli("demo --quick --seed 5 --out '" + (file / "out").string() + "'", tmp / "run");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(clothsense::test::line_count(r.err), 1) << r.err;
  EXPECT_EQ(clothsense::core::read_text_file(file.string()), "not a folder\n");
  EXPECT_EQ(count_files(tmp), 3u);  // a_file, run/stdout.txt, run/stderr.txt: nothing else
}

TEST(DemoCli, LibraryRefusesAnUnusableFolderBeforeAnyWork) {
  const fs::path tmp = clothsense::test::fresh_temp_dir("lib_unwritable");
  clothsense::core::write_text_file((tmp / "f").string(), "x\n");
  DemoOptions o = DemoOptions::quick();
  o.out_dir = (tmp / "f" / "out").string();
  EXPECT_THROW(clothsense::demo::run_demo(o), clothsense::Error);
  EXPECT_EQ(count_files(tmp), 1u);  // nothing below tmp besides f
  EXPECT_EQ(clothsense::core::read_text_file((tmp / "f").string()), "x\n");
}

TEST(DemoCli, InterruptedRunLeavesNothingAndExitsBySignal) {
  REQUIRE_CLI();
  const fs::path tmp = clothsense::test::fresh_temp_dir("sigint");
  const fs::path out = tmp / "out";
  clothsense::test::SpawnedCli child({"demo", "--quick", "--seed", "3", "--out", out.string()}, tmp / "run");
  ASSERT_TRUE(child.started());
  // The temporary folder beside OUT is made (and checked) before the first stage starts: interrupt the run as soon
  // as it exists (its files move into OUT only after the last stage, many seconds later).
  auto temporary = [&] {
    for (const auto& e : fs::directory_iterator(tmp))
      if (e.path().filename().string().rfind(".out.tmp-", 0) == 0) return true;
    return false;
  };
  ASSERT_TRUE(child.wait_until(temporary, std::chrono::seconds(60)));
  ASSERT_TRUE(child.running()) << "the quick demo finished before it could be interrupted";
  child.signal(SIGINT);
  const int status = child.wait();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(temporary()) << "the temporary folder is removed on the interrupt";
}

TEST(DemoCli, QuickSeed7TwiceGivesTheSameReportWithoutTimingsAndAPageWithItsImages) {
  REQUIRE_CLI();
  const fs::path tmp = clothsense::test::fresh_temp_dir("determinism");
  json reports[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path out = tmp / ("out" + std::to_string(k));
    const auto r = clothsense::test::run_cli("demo --quick --quiet --seed 7 --out '" + out.string() + "'",
                                             tmp / ("run" + std::to_string(k)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(out / "index.html"));
    reports[k] = json::parse(clothsense::core::read_text_file((out / "report.json").string()));
    ASSERT_TRUE(reports[k].contains("timing_s"));
    for (const char* stage : {"training", "pile", "isolation", "hanging", "lying", "unfolding", "tracking", "total"})
      EXPECT_TRUE(reports[k]["timing_s"].contains(stage)) << stage;
    reports[k].erase("timing_s");
    if (k == 0) {
      const json& j = reports[0];
      EXPECT_EQ(j.at("seed").get<int>(), 7);
      EXPECT_EQ(j.at("items").size(), 2u);
      EXPECT_FALSE(j.at("training").at("shares_a_seed_with_the_pile").get<bool>());
      // The training articles' seeds and the pile's are disjoint (the demo asserts it too).
      std::set<std::uint64_t> train;
      for (const auto& s : j.at("training").at("garment_seeds")) train.insert(s.get<std::uint64_t>());
      for (const auto& it : j.at("items")) EXPECT_FALSE(train.count(it.at("garment_seed").get<std::uint64_t>()));
      // Every isolated item carries both predictions, right or wrong; seed 7's quick pile (washcloth and shirt)
      // has isolated items, so the loop checks something, and the summary counts them.
      int isolated = 0;
      for (const auto& it : j.at("items"))
        if (it.at("isolated").get<bool>()) {
          ++isolated;
          EXPECT_TRUE(it.at("hanging").contains("predicted"));
          EXPECT_TRUE(it.at("lying").contains("predicted_lcsh"));
        }
      EXPECT_GT(isolated, 0);
      EXPECT_EQ(j.at("summary").at("isolated").get<int>(), isolated);
      EXPECT_EQ(j.at("summary").at("hanging_classified").get<int>(), isolated);
      const std::string page = clothsense::core::read_text_file((out / "index.html").string());
      EXPECT_NE(page.find("<img"), std::string::npos);
      EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
      EXPECT_EQ(page.find("src=\"http"), std::string::npos);  // self-contained
    }
  }
  EXPECT_EQ(reports[0].dump(1), reports[1].dump(1));
}
