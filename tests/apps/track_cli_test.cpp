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
  scene.wall_depth_m = 0;  // nothing behind the sheet: [Diss]'s image-mean mu_d works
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

}  // namespace
}  // namespace clothsense
