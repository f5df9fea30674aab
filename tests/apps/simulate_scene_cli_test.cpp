// clothsense simulate scene: files written, usage errors.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>

#include "clothsense/core/ply.hpp"
#include "support/cli_runner.hpp"
#include "support/cli_spawn.hpp"
#include "support/test_paths.hpp"

namespace fs = std::filesystem;
using clothsense::test::run_cli;
using clothsense::test::slurp;

TEST(SimulateSceneCli, FlatSocksWritesMeshTextureAndLabels_Seed3) {
  const fs::path dir = fs::path(CLOTHSENSE_TEST_TMP_DIR) / "simulate_scene_flat";
  fs::remove_all(dir);
  const auto r = run_cli("simulate scene flat --category socks --seed 3 --spacing 0.03 --quiet --out '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "out" / "garment_0.ply"));
  ASSERT_TRUE(fs::exists(dir / "out" / "garment_0.texture.png"));
  const std::string labels = slurp(dir / "out" / "labels.json");
  EXPECT_NE(labels.find("\"category\": \"socks\""), std::string::npos);
  EXPECT_NE(labels.find("\"elastic_band\""), std::string::npos);  // every sock has its cuff
  const clothsense::core::Mesh m = clothsense::core::read_ply((dir / "out" / "garment_0.ply").string());
  EXPECT_EQ(m.uvs.size(), m.vertices.size());
  EXPECT_FALSE(m.faces.empty());
}

TEST(SimulateSceneCli, UnknownSceneOrCategoryFails) {
  const fs::path dir = fs::path(CLOTHSENSE_TEST_TMP_DIR) / "simulate_scene_bad";
  EXPECT_EQ(run_cli("simulate scene spin --out '" + (dir / "o").string() + "'", dir).exit_code, 2);
  EXPECT_EQ(run_cli("simulate scene flat --category robe --out '" + (dir / "o").string() + "'", dir).exit_code, 1);
}

TEST(SimulateSceneCli, FailedOrInterruptedRunLeavesNoFolder) {
  const fs::path tmp = clothsense::test::fresh_temp_dir("t");
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(tmp))
      if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    return n;
  };
  // Interrupted while the pile settles: neither OUT nor the temporary folder beside it is left.
  const fs::path out = tmp / "pile";
  clothsense::test::SpawnedCli child({"simulate", "scene", "pile", "--category", "cloth", "--spacing", "0.03",
                                      "--quiet", "--out", out.string()},
                                     tmp / "run");
  ASSERT_TRUE(child.started());
  ASSERT_TRUE(child.wait_until([&] { return temporaries() > 0; }, std::chrono::seconds(30)));
  ASSERT_TRUE(child.running()) << "the pile settled before it could be interrupted";
  child.signal(SIGINT);
  const int status = child.wait();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(temporaries(), 0);
}
