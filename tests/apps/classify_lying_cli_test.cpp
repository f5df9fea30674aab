#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"
#include "support/toy_lying_dataset.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

TEST(ClassifyLyingCli, Seed61TrainEvalPredictOnAToyDataset) {
  const auto dir = fresh_temp_dir("lying");
  const auto data = dir / "data";
  write_toy_lying_dataset(data, 3, 61);
  const auto model = dir / "m.json";
  CliResult r = run_cli("classify lying train --quiet --features global --data '" + data.string() + "' --model '" +
                            model.string() + "' --cache '" + (dir / "cache").string() + "'",
                        dir / "train");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(model));
  EXPECT_NE(r.out.find("trained on 6 articles of 2 categories"), std::string::npos) << r.out;

  r = run_cli("classify lying predict --model '" + model.string() + "' '" + (data / "a0_i0").string() + "'", dir / "p1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json one = nlohmann::json::parse(r.out);
  EXPECT_TRUE(one["category"].is_string());
  EXPECT_EQ(one["instances"], 1);
  EXPECT_EQ(one["characteristic_probabilities"].size(), 27u);

  r = run_cli("classify lying predict --model '" + model.string() + "' '" + data.string() + "'", dir / "p2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).size(), 6u);

  r = run_cli("classify lying eval --quiet --model '" + model.string() + "' --data '" + data.string() + "' --cache '" +
                  (dir / "cache").string() + "'",
              dir / "e");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json ev = nlohmann::json::parse(r.out);
  EXPECT_EQ(ev["articles"], 6);
  EXPECT_EQ(ev["L-C-S-H"]["categories"].size(), 2u);
}

TEST(ClassifyLyingCli, BadInputExitsOneWithOneLine) {
  const auto dir = fresh_temp_dir("bad");
  CliResult r = run_cli("classify lying predict --model '" + (dir / "none.json").string() + "' '" + dir.string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  r = run_cli("classify lying train --data x", dir);  // --model missing
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace clothsense::test
