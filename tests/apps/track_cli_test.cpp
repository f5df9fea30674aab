#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../tracking/textured_plane_scene.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace clothsense {
namespace {

TEST(TrackCli, TracksAWrittenPlaneSequenceAndWritesOneMeshPerFrameSeed41) {
  const auto dir = test::fresh_temp_dir("seq");
  const auto out = test::fresh_temp_dir("out");
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(41);
  scene.wall_depth_m = 0;  // nothing behind the sheet
  test::PlanePose pose;
  for (int t = 0; t < 4; ++t) {
    core::write_frame(dir.string(), t, scene.render(pose));
    pose.centre_m.x() += 0.004;
  }
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --quiet", out / "log");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int t = 0; t < 4; ++t) {
    const auto ply = out / (core::frame_stem(t) + ".mesh.ply");
    ASSERT_TRUE(std::filesystem::exists(ply));
    EXPECT_TRUE(std::filesystem::exists(out / (core::frame_stem(t) + ".overlay.png")));
    const core::Mesh m = core::read_ply(ply.string());
    EXPECT_GT(m.vertices.size(), 50u);
    EXPECT_GT(m.faces.size(), 50u);
  }
  const std::string log = test::slurp(out / "track.json");
  EXPECT_NE(log.find("\"lost_frames\": 0"), std::string::npos) << log.substr(0, 400);
}

TEST(TrackCli, BadVariantIsAnErrorWithExit1) {
  const auto dir = test::fresh_temp_dir("seq");
  test::PlaneScene scene;
  core::write_frame(dir.string(), 0, scene.render(test::PlanePose{}));
  const auto out = test::fresh_temp_dir("out");
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --variant S+Q", out / "log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
}

TEST(TrackCli, FlowCorrespondencesFollowASheetInFrontOfAWallSeed42) {
  // A wall 1 m behind the sheet: [Diss]'s image-mean mu_d would lie between the two; the default first mu_d is the
  // depth at the image centre.
  const auto dir = test::fresh_temp_dir("seq");
  const auto out = test::fresh_temp_dir("out");
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(42);
  scene.wall_depth_m = 2.0;
  test::PlanePose pose;
  for (int t = 0; t < 4; ++t) {
    core::write_frame(dir.string(), t, scene.render(pose));
    pose.centre_m.y() += 0.004;
  }
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() +
                                   "' --quiet --no-overlays --correspondences flow",
                               out / "log");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string log = test::slurp(out / "track.json");
  EXPECT_NE(log.find("\"lost_frames\": 0"), std::string::npos) << log.substr(0, 400);
  EXPECT_NE(log.find("\"correspondences\": \"flow\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out / (core::frame_stem(0) + ".overlay.png")));
}

// --preset diss switches every departure off; options given beside it change only themselves.
TEST(TrackCli, PresetDissSwitchesTheDeparturesOffAndGivenOptionsOverrideItSeed45) {
  const auto dir = test::fresh_temp_dir("seq");
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(45);
  test::PlanePose pose;
  for (int t = 0; t < 2; ++t) {
    core::write_frame(dir.string(), t, scene.render(pose));
    pose.centre_m.x() += 0.004;
  }
  auto options = [&](const std::string& flags) {
    const auto out = test::fresh_temp_dir("out");
    const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --quiet --no-overlays " + flags,
                                 out / "log");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(test::slurp(out / "track.json")).at("options") : nlohmann::json();
  };
  const nlohmann::json defaults = options("");
  EXPECT_EQ(defaults.at("preset"), "default");
  EXPECT_EQ(defaults.at("correspondences"), "flow");
  EXPECT_EQ(defaults.at("predict_rigid"), true);
  EXPECT_EQ(defaults.at("track_while_lost"), true);
  const nlohmann::json diss = options("--preset diss");
  EXPECT_EQ(diss.at("correspondences"), "features");
  for (const char* off : {"predict_rigid", "predict_translation", "stable_alpha", "adaptive_sigma_t", "track_while_lost",
                          "recover_on_regrasp", "metric_area"})
    EXPECT_EQ(diss.at(off), false) << off;
  EXPECT_EQ(diss.at("first_frame_refinements"), 0);
  EXPECT_EQ(diss.at("exclude_table"), "never");
  EXPECT_EQ(diss.at("placement"), "axes");
  const nlohmann::json edited = options("--preset diss --correspondences flow --lambda-c 2.5 --first-frame-refinements 2");
  EXPECT_EQ(edited.at("correspondences"), "flow");
  EXPECT_EQ(edited.at("lambda_c"), 2.5);
  EXPECT_EQ(edited.at("first_frame_refinements"), 2);
  EXPECT_EQ(edited.at("placement"), "axes");  // not given: the preset's
  EXPECT_EQ(edited.at("predict_rigid"), false);
  const auto out = test::fresh_temp_dir("out");
  const auto bad = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --preset best", out / "log");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--preset"), std::string::npos) << bad.err;
}

TEST(TrackCli, MaskFilesAreUsedFromTheFirstFrameOnSeed43) {
  // The sheet's label 7 in NNNNNN.mask.png, hands (255) beside it: --mask-files tracks on exactly those masks, the
  // first frame included (the start-up takes it instead of segmenting).
  const auto dir = test::fresh_temp_dir("seq");
  const auto out = test::fresh_temp_dir("out");
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(43);
  test::PlanePose pose;
  std::vector<cv::Mat> truth;
  for (int t = 0; t < 3; ++t) {
    const core::RgbdFrame f = scene.render(pose);
    core::write_frame(dir.string(), t, f);
    cv::Mat labels = cv::Mat::zeros(f.depth_m.size(), CV_8U);
    labels.setTo(7, f.depth_m < 1.5f);                             // the sheet (the wall is at 2 m)
    labels(cv::Rect(0, 0, 30, 30)).setTo(255);                      // a "hand"
    labels(cv::Rect(300, 200, 40, 40)) &= cv::Mat(40, 40, CV_8U, cv::Scalar(0));  // a hole in the sheet's mask
    cv::imwrite((dir / (core::frame_stem(t) + ".mask.png")).string(), labels);
    truth.push_back((labels > 0) & (labels < 255));
    pose.centre_m.x() += 0.004;
  }
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --mask-files --masks --quiet",
                               out / "log");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int t = 0; t < 3; ++t) {
    const cv::Mat used = cv::imread((out / (core::frame_stem(t) + ".mask.png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(used.empty()) << "frame " << t;
    cv::Mat d;
    cv::bitwise_xor(used, truth[static_cast<std::size_t>(t)], d);
    EXPECT_EQ(cv::countNonZero(d), 0) << "frame " << t;
  }
  EXPECT_NE(test::slurp(out / "track.json").find("\"mask_files\": true"), std::string::npos);
}

TEST(TrackCli, TheBuiltinSkinModelKeepsTheHandsOutOfTheFirstMaskAndNoneKeepsThemIn) {
  // Two hands (the world's skin colour, at the sheet's depth) hold the sheet's top corners. By default the built-in
  // skin detector drops them from the garment mask; --skin-model none does not.
  const auto dir = test::fresh_temp_dir("seq");
  test::PlaneScene scene;
  const cv::Rect hands[] = {cv::Rect(218, 164, 36, 36), cv::Rect(386, 164, 36, 36)};  // the sheet: x 215-425, y 161-319
  for (int t = 0; t < 2; ++t) {
    core::RgbdFrame f = scene.render(test::PlanePose{});
    for (const cv::Rect& h : hands) {
      ASSERT_LT(cv::countNonZero(f.depth_m(h) > 1.5f), 1) << "the hand is not on the sheet";
      f.color(h).setTo(cv::Scalar(120, 150, 205));
    }
    core::write_frame(dir.string(), t, f);
  }
  auto hand_share = [&](const std::string& skin) {
    const auto out = test::fresh_temp_dir("out");
    const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --masks --quiet" + skin,
                                 out / "log");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const cv::Mat used = cv::imread((out / (core::frame_stem(0) + ".mask.png")).string(), cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(used.empty());
    if (used.empty()) return -1.0;
    int in = 0;
    for (const cv::Rect& h : hands) in += cv::countNonZero(used(h));
    return in / (2.0 * 36 * 36);
  };
  const double builtin = hand_share(""), none = hand_share(" --skin-model none");
  EXPECT_LE(builtin, 0.05);
  EXPECT_GE(none, 0.5);
}

TEST(TrackCli, ABadFrameInTheMiddleFailsWithOneLineAndLeavesNoEarlierFrameSeed44) {
  const auto dir = test::fresh_temp_dir("seq");
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(44);
  test::PlanePose pose;
  for (int t = 0; t < 4; ++t) {
    core::write_frame(dir.string(), t, scene.render(pose));
    pose.centre_m.x() += 0.004;
  }
  const auto depth2 = dir / (core::frame_stem(2) + ".depth.png");
  const std::string bytes = test::slurp(depth2);
  {
    std::ofstream cut(depth2, std::ios::binary | std::ios::trunc);
    cut << bytes.substr(0, bytes.size() / 2);  // a truncated PNG
  }
  const auto tmp = test::fresh_temp_dir("out");
  const auto out = tmp / "tracked";
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --quiet", tmp / "log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("000002.depth.png"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "frames 0 and 1 were tracked, but nothing is left of them";
  for (const auto& e : std::filesystem::directory_iterator(tmp))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(TrackCli, NoGarmentInTheFirstFrameIsAnErrorAndWritesNothing) {
  const auto dir = test::fresh_temp_dir("seq");
  test::PlaneScene scene;
  scene.wall_depth_m = 0;  // no reading anywhere but on the sheet, which is out of view
  test::PlanePose pose;
  pose.centre_m = Eigen::Vector3d(5.0, 0, 1.0);
  core::write_frame(dir.string(), 0, scene.render(pose));
  const auto tmp = test::fresh_temp_dir("out");
  const auto out = tmp / "tracked";
  const auto r = test::run_cli("track '" + dir.string() + "' --out '" + out.string() + "' --quiet", tmp / "log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace clothsense
