#include <gtest/gtest.h>

#include <filesystem>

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
