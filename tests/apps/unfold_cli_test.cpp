#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

// The folded-corner square of the unfolding tests, written as a height PNG (0.1 mm units):
// one layer 6 mm, the flap 12 mm.
std::string write_flap_png(const std::filesystem::path& dir) {
  cv::Mat raw = cv::Mat::zeros(280, 320, CV_16U);
  std::vector<cv::Point> pent{{60, 40}, {260, 40}, {260, 120}, {140, 240}, {60, 240}};
  cv::Mat base = cv::Mat::zeros(280, 320, CV_8U), flap = base.clone();
  cv::fillPoly(base, std::vector<std::vector<cv::Point>>{pent}, 255);
  cv::fillPoly(flap, std::vector<std::vector<cv::Point>>{{{260, 120}, {140, 240}, {140, 120}}}, 255);
  raw.setTo(60, base);
  raw.setTo(120, base & flap);
  const std::string path = (dir / "flap.png").string();
  cv::imwrite(path, raw);
  return path;
}

TEST(UnfoldCli, PlanPrintsThePullAsJsonAndWritesTheOverlay) {
  const auto dir = fresh_temp_dir("plan");
  const std::string h = write_flap_png(dir);
  const auto overlay = dir / "overlay.png";
  const CliResult r =
      run_cli("unfold plan --preset diss --height '" + h + "' --pixel-size 0.0015 --overlay '" + overlay.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("planner"), "diss");
  ASSERT_TRUE(j.at("pull").is_object());
  EXPECT_TRUE(j["pull"]["toward_centroid"].get<bool>());  // the folded corner: a fold, pull toward
  EXPECT_EQ(j["corners"].get<int>(), 5);
  EXPECT_EQ(j["peak_corners"].get<int>(), 2);
  EXPECT_NEAR(j["peak_ridge"]["peak_height_m"].get<double>(), 0.012, 1e-9);
  const cv::Mat o = cv::imread(overlay.string());
  EXPECT_EQ(o.cols, 320);
  EXPECT_EQ(o.rows, 280);
  // Phase 1, direction 2 (90°, image right): the pull goes along +x in the world.
  const CliResult r1 = run_cli("unfold plan --height '" + h + "' --phase 1 --direction 2", dir);
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto j1 = nlohmann::json::parse(r1.out);
  EXPECT_NEAR(j1["pull"]["direction_deg"].get<double>(), 90.0, 1e-9);
  EXPECT_NEAR(j1["pull"]["direction_world"][0].get<double>(), 1.0, 1e-9);
  EXPECT_FALSE(j1["pull"]["toward_centroid"].get<bool>());
}

// [Diss]'s planner is also today's default: the same plan; an option given beside the preset changes the pull.
TEST(UnfoldCli, PresetDissPlansAsTheDefaultsAndGivenOptionsOverrideIt) {
  const auto dir = fresh_temp_dir("plan");
  const std::string h = write_flap_png(dir);
  auto plan = [&](const std::string& flags) {
    const CliResult r = run_cli("unfold plan --height '" + h + "' --phase 1 --direction 2 " + flags, dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  };
  EXPECT_EQ(plan("--preset diss"), plan(""));  // phase 1 is [Diss]'s in both
  EXPECT_NEAR(plan("--preset diss --away-distance 0.12").at("pull").at("distance_m").get<double>(), 0.12, 1e-9);
  // Phase 2: the default flap planner puts the flap's free corner (140, 120) down across the fold line x + y = 380;
  // --planner diss beside the default preset gives [Diss]'s pull toward the centroid.
  const CliResult f = run_cli("unfold plan --height '" + h + "' --pixel-size 0.0015", dir);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto jf = nlohmann::json::parse(f.out);
  EXPECT_EQ(jf.at("planner"), "flap");
  EXPECT_NEAR(jf["pull"]["grasp_px"][0].get<double>(), 146, 3);
  EXPECT_NEAR(jf["pull"]["grasp_px"][1].get<double>(), 126, 3);
  const CliResult d = run_cli("unfold plan --planner diss --height '" + h + "' --pixel-size 0.0015", dir);
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_TRUE(nlohmann::json::parse(d.out)["pull"]["toward_centroid"].get<bool>());
  EXPECT_EQ(run_cli("unfold plan --height '" + h + "' --preset new", dir).exit_code, 2);
}

TEST(UnfoldCli, BadInputIsOneLineExit1AndUsageErrorsExit2) {
  const auto dir = fresh_temp_dir("bad");
  const auto overlay = dir / "overlay.png";
  CliResult r = run_cli("unfold plan --height '" + (dir / "none.png").string() + "' --overlay '" + overlay.string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("none.png"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(overlay));
  cv::imwrite((dir / "eight.png").string(), cv::Mat::zeros(8, 8, CV_8U));
  r = run_cli("unfold plan --height '" + (dir / "eight.png").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("16-bit"), std::string::npos) << r.err;
  r = run_cli("unfold plan", dir);  // neither --height nor --depth
  EXPECT_EQ(r.exit_code, 1);
  r = run_cli("unfold plan --height x.png --phase 3", dir);
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("unfold plan --help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--overlay"), std::string::npos);
}

}  // namespace
}  // namespace clothsense::test
