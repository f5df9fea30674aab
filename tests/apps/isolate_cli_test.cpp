#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "support/cli_runner.hpp"
#include "support/pile_stereo_scene.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

/// Writes the toy pile's pair and calibration into `dir`; returns the flags for `isolate`.
std::string write_pile(const fs::path& dir, std::uint64_t seed) {
  PileStereoScene s = PileStereoScene::standard(seed);
  s.layers = {{-0.30, -0.25, 0.05, 0.10, 0.02, {40, 40, 170}},
              {-0.10, -0.05, 0.25, 0.30, 0.05, {40, 160, 40}},
              {-0.20, 0.00, 0.05, 0.20, 0.08, {170, 50, 30}}};
  const auto r = s.render(1.2, 1.0);
  cv::imwrite((dir / "left.png").string(), r.left);
  cv::imwrite((dir / "right.png").string(), r.right);
  // docs/formats.md, "Stereo calibration": the camera looks straight down from 1 m (image y = world -y).
  core::write_text_file((dir / "stereo.json").string(), R"({"version": 1, "fx": 300, "fy": 300, "cx": 199.5,
    "cy": 149.5, "width": 400, "height": 300, "baseline_m": 0.2, "min_disparity": 50, "num_disparities": 24,
    "T_world_camera": [1, 0, 0, 0,  0, -1, 0, 0,  0, 0, -1, 1,  0, 0, 0, 1]})");
  return "--left '" + (dir / "left.png").string() + "' --right '" + (dir / "right.png").string() +
         "' --stereo-calib '" + (dir / "stereo.json").string() + "'";
}

TEST(IsolateCli, StereoPairGivesTopRegionAndGraspPointJsonSeed91) {
  const auto dir = fresh_temp_dir("isolate");
  const std::string in = write_pile(dir, 91);
  const CliResult r = run_cli("isolate " + in + " --min-clearance 3 --overlay '" + (dir / "o.png").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("path"), "stereo");
  ASSERT_FALSE(j.at("top").is_null());
  ASSERT_FALSE(j.at("grasp").is_null());
  const auto& p = j.at("grasp").at("point_world_m");
  // The top (blue) item spans x in [-0.20, 0.05], y in [0, 0.20] at 8 cm.
  EXPECT_GT(p[0].get<double>(), -0.20);
  EXPECT_LT(p[0].get<double>(), 0.05);
  EXPECT_GT(p[1].get<double>(), 0.0);
  EXPECT_LT(p[1].get<double>(), 0.20);
  EXPECT_NEAR(p[2].get<double>(), 0.08, 0.016);  // one disparity step is ~1.5 cm here
  EXPECT_NEAR(j.at("stereo").at("gain").get<double>(), 1 / 1.2, 0.03);
  EXPECT_GT(j.at("regions").size(), 2u);
  const cv::Mat overlay = cv::imread((dir / "o.png").string());
  EXPECT_EQ(overlay.cols, 400);
}

TEST(IsolateCli, EveryStereoEngineFindsTheTopItemAndOpenCvsLimitsAreOneLineSeed92) {
  const auto dir = fresh_temp_dir("isolate_engines");
  const std::string in = write_pile(dir, 92);
  for (const std::string engine : {"sad", "bm", "sgbm"}) {
    // OpenCV's matchers search whole groups of 16 disparities: 32 from 50 cover the scene's 60-66.
    const CliResult r =
        run_cli("isolate " + in + " --min-clearance 3 --num-disparities 32 --stereo-engine " + engine, dir);
    ASSERT_EQ(r.exit_code, 0) << engine << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_FALSE(j.at("grasp").is_null()) << engine;
    const auto& p = j.at("grasp").at("point_world_m");  // on the top (blue) item at 8 cm, as with sad above
    EXPECT_GT(p[0].get<double>(), -0.20) << engine;
    EXPECT_LT(p[0].get<double>(), 0.05) << engine;
    EXPECT_GT(p[1].get<double>(), 0.0) << engine;
    EXPECT_LT(p[1].get<double>(), 0.20) << engine;
    EXPECT_NEAR(p[2].get<double>(), 0.08, 0.016) << engine;
  }
  const CliResult odd = run_cli("isolate " + in + " --stereo-engine bm", dir);  // the calibration's 24 disparities
  EXPECT_EQ(odd.exit_code, 1) << odd.err;
  EXPECT_NE(odd.err.find("multiple of 16"), std::string::npos) << odd.err;
  EXPECT_EQ(line_count(odd.err), 1) << odd.err;
  EXPECT_TRUE(odd.out.empty());
  const CliResult unknown = run_cli("isolate " + in + " --stereo-engine census", dir);
  EXPECT_EQ(unknown.exit_code, 2) << unknown.err;
}

TEST(IsolateCli, BadInputIsExit1OneLineAndUsageExit2) {
  const auto dir = fresh_temp_dir("isolate_bad");
  CliResult r = run_cli("isolate --left '" + (dir / "nope.png").string() + "' --right x.png --stereo-calib c.json", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  r = run_cli("isolate --left a.png", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("go together"), std::string::npos) << r.err;
  r = run_cli("isolate --k -3", dir);
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("isolate --help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--stereo-calib"), std::string::npos);
}

// Issue 22, item 8: --pose refused the nested 4 x 4 T_world_camera of a simulated dataset's labels.json.
TEST(IsolateCli, PoseFromALabelsFileWithANested4x4GivesAWorldGraspPoint) {
  const auto dir = fresh_temp_dir("isolate_pose");
  cv::Mat color(240, 320, CV_8UC3, cv::Scalar(90, 90, 90)), depth(240, 320, CV_16U, cv::Scalar(1000));
  color(cv::Rect(100, 70, 120, 100)).setTo(cv::Scalar(30, 30, 200));
  depth(cv::Rect(100, 70, 120, 100)).setTo(cv::Scalar(950));
  cv::imwrite((dir / "000000.color.png").string(), color);
  cv::imwrite((dir / "000000.depth.png").string(), depth);
  core::write_text_file((dir / "camera.json").string(),
                        R"({"fx": 525, "fy": 525, "cx": 159.5, "cy": 119.5, "width": 320, "height": 240})");
  // The camera 1 m above the table looking straight down (image y = world -y).
  core::write_text_file((dir / "labels.json").string(),
                        R"({"T_world_camera": [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 1], [0, 0, 0, 1]]})");
  const CliResult r = run_cli("isolate --min-clearance 5 --frame '" + dir.string() + "' --pose '" + (dir / "labels.json").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j.at("grasp").is_null());
  const auto p = j.at("grasp").at("point_world_m");
  ASSERT_TRUE(p.is_array()) << r.out;
  EXPECT_NEAR(p[2].get<double>(), 0.05, 0.003);  // the box's top, 5 cm above the table
}

// Issue 22, item 1: an int overflow in the disparity range crashed the matcher (SIGSEGV).
TEST(IsolateCli, HugeDisparityRangesAreOneLineErrorsNotCrashes) {
  const auto dir = fresh_temp_dir("isolate_disparity");
  const std::string in = write_pile(dir, 5);
  for (const std::string flags : {"--num-disparities 2147483647", "--min-disparity 2147483647",
                                  "--min-disparity 2147483000 --num-disparities 1000", "--min-disparity 8000 --num-disparities 1000"}) {
    const CliResult r = run_cli("isolate " + in + " " + flags, dir);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << flags << ": exit " << r.exit_code;
    EXPECT_EQ(line_count(r.err), 1) << flags << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << flags;
  }
  std::string calib = core::read_text_file((dir / "stereo.json").string());
  calib.replace(calib.find("\"num_disparities\": 24"), 21, "\"num_disparities\": 2147483647");
  core::write_text_file((dir / "stereo.json").string(), calib);
  const CliResult r = run_cli("isolate " + in, dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("num_disparities"), std::string::npos) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
}

}  // namespace
}  // namespace clothsense::test
