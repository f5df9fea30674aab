#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/frame_io.hpp"
#include "support/cli_runner.hpp"
#include "support/pile_stereo_scene.hpp"
#include "support/tilted_table_scene.hpp"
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

TEST(IsolateCli, EveryStereoEngineFindsTheTopItemOnTheCalibrationsRangeSeed92) {
  const auto dir = fresh_temp_dir("isolate_engines");
  const std::string in = write_pile(dir, 92);
  for (const std::string engine : {"sad", "bm", "sgbm"}) {
    // The calibration's 24 disparities from 50; OpenCV's matchers search whole groups of 16, so for them the range
    // is widened to 32 (from 42): the scene's 60-66 either way.
    const CliResult r = run_cli("isolate " + in + " --min-clearance 3 --stereo-engine " + engine, dir);
    ASSERT_EQ(r.exit_code, 0) << engine << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_FALSE(j.at("grasp").is_null()) << engine;
    const auto& p = j.at("grasp").at("point_world_m");  // on the top (blue) item at 8 cm, as with the default above
    EXPECT_GT(p[0].get<double>(), -0.20) << engine;
    EXPECT_LT(p[0].get<double>(), 0.05) << engine;
    EXPECT_GT(p[1].get<double>(), 0.0) << engine;
    EXPECT_LT(p[1].get<double>(), 0.20) << engine;
    EXPECT_NEAR(p[2].get<double>(), 0.08, 0.016) << engine;
  }
  const CliResult diss = run_cli("isolate " + in + " --preset diss", dir);  // StereoBM unfiltered
  ASSERT_EQ(diss.exit_code, 0) << diss.err;
  EXPECT_FALSE(nlohmann::json::parse(diss.out).at("top").is_null());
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

/// A tilted table with boxes at 3, 6 and 9 cm, the 9 cm one running off the right border (x 300-399, y 40-149), as
/// a frame folder in `dir`; returns the --frame flag.
std::string write_tilted_boxes(const fs::path& dir, bool with_boxes = true) {
  TiltedTableScene s;
  s.seed = 11;
  if (with_boxes)
    s.boxes = {{cv::Rect(40, 60, 90, 80), 0.03, {40, 40, 190}},
               {cv::Rect(160, 150, 100, 90), 0.06, {40, 170, 40}},
               {cv::Rect(300, 40, 100, 110), 0.09, {180, 60, 30}}};
  core::write_frame(dir.string(), 0, s.render());
  core::write_camera_json((dir / "camera.json").string(), core::CameraInfo{s.camera, 1000.0});
  return "--frame '" + dir.string() + "'";
}

bool on_border_box(const nlohmann::json& j) {
  const auto& p = j.at("grasp").at("pixel");
  return p[0].get<int>() >= 300 && p[1].get<int>() >= 40 && p[1].get<int>() < 150;
}

TEST(IsolateCli, PresetDissDropsTheBorderBoxTheDefaultKeepsItAndExplicitOptionsOverrideThePreset) {
  const auto dir = fresh_temp_dir("isolate_preset");
  const std::string in = write_tilted_boxes(dir);
  const CliResult ours = run_cli("isolate " + in, dir);
  ASSERT_EQ(ours.exit_code, 0) << ours.err;
  nlohmann::json j = nlohmann::json::parse(ours.out);
  EXPECT_EQ(j.at("preset"), "default");
  EXPECT_EQ(j.at("support").at("source"), "fitted");
  ASSERT_FALSE(j.at("grasp").is_null());
  EXPECT_TRUE(on_border_box(j)) << j.at("grasp").dump();
  EXPECT_NEAR(j.at("regions").at(j.at("top").at("index").get<int>()).at("mean_height_m").get<double>(), 0.09, 0.002);
  const CliResult diss = run_cli("isolate " + in + " --preset diss --min-clearance 3", dir);
  ASSERT_EQ(diss.exit_code, 0) << diss.err;
  j = nlohmann::json::parse(diss.out);
  EXPECT_EQ(j.at("preset"), "diss");
  EXPECT_EQ(j.at("support").at("source"), "none");
  ASSERT_FALSE(j.at("grasp").is_null());
  EXPECT_FALSE(on_border_box(j)) << j.at("grasp").dump();
  // The preset with the defaults' settings given explicitly is the default.
  const CliResult over =
      run_cli("isolate " + in + " --preset diss --min-clearance 3 --min-texture 4 --foreground plane", dir);
  ASSERT_EQ(over.exit_code, 0) << over.err;
  j = nlohmann::json::parse(over.out);
  nlohmann::json d = nlohmann::json::parse(ours.out);
  j.erase("preset");
  d.erase("preset");
  EXPECT_EQ(j, d);
}

TEST(IsolateCli, EmptyTableJsonSaysWhyThereIsNoTopItem) {
  const auto dir = fresh_temp_dir("isolate_no_top");
  const CliResult r = run_cli("isolate " + write_tilted_boxes(dir, false), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("top").is_null());
  EXPECT_TRUE(j.at("grasp").is_null());
  EXPECT_EQ(j.at("no_top").at("reason"), "no_foreground");
  EXPECT_FALSE(j.at("no_top").at("message").get<std::string>().empty());
}

TEST(IsolateCli, UnregisteredColourAndDepthNeedARegistration) {
  const auto dir = fresh_temp_dir("isolate_pair");
  TiltedTableScene s;
  s.boxes = {{cv::Rect(300, 40, 100, 110), 0.09, {180, 60, 30}}, {cv::Rect(160, 150, 100, 90), 0.06, {40, 170, 40}}};
  const core::RgbdFrame f = s.render();
  cv::imwrite((dir / "c.png").string(), f.color);
  cv::Mat half;  // depth at half resolution: depth pixel = colour pixel / 2
  cv::resize(f.depth_m, half, cv::Size(200, 150), 0, 0, cv::INTER_NEAREST);
  core::write_depth_png((dir / "d.png").string(), half);
  core::write_camera_json((dir / "cam.json").string(), core::CameraInfo{s.camera, 1000.0});
  const std::string pair = "isolate --color '" + (dir / "c.png").string() + "' --depth '" + (dir / "d.png").string() + "'";
  CliResult r = run_cli(pair + " --registration 0.5,0.5,0,0 --camera '" + (dir / "cam.json").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j.at("grasp").is_null());
  EXPECT_TRUE(on_border_box(j)) << j.at("grasp").dump();
  for (const std::string bad : {std::string(""), std::string(" --registration 0.5,0.5"),
                                std::string(" --registration 0,1,0,0"), std::string(" --camera nope.json --registration kinect-sxga")}) {
    r = run_cli(pair + bad, dir);
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << bad << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << bad;
  }
  r = run_cli(pair, dir);
  EXPECT_NE(r.err.find("--registration"), std::string::npos) << r.err;
  r = run_cli("isolate --color '" + (dir / "c.png").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("go together"), std::string::npos) << r.err;
  r = run_cli(pair + " --preset best", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli(pair + " --registration kinect-sxga --foreground sky", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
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
