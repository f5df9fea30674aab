#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/experiments/context.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "support/sharded_runs.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {
namespace {

namespace fs = std::filesystem;

// Scale-out of the isolation experiment: two shards (each on a pool of two threads) into folders of their own,
// merged, then one unsharded run there give the results, the figures and the cached pile results of one serial run;
// the unsharded run clears no pile again.
TEST(IsolationExperiment, TwoShardsMergedGiveTheResultsAndFiguresOfOneSerialRun_Seed3) {
  experiments::IsolationExperimentOptions o;
  o.piles = 2;
  experiments::ExperimentContext serial;
  serial.out_dir = fresh_temp_dir("serial").string();
  serial.seed = 3;
  serial.quick = true;
  experiments::run_isolation_experiment(serial, o);

  core::TaskPool pool(2);
  const experiments::ExperimentContext merged =
      shard_and_merge(serial, 2, pool, "isolation.json",
                      [&](const experiments::ExperimentContext& c) { experiments::run_isolation_experiment(c, o); });
  const fs::path cache = fs::path(merged.out_dir) / "data" / "isolation_results";
  const auto cached = tree_bytes(cache);
  EXPECT_TRUE(cached == tree_bytes(fs::path(serial.out_dir) / "data" / "isolation_results"));  // (bytes: no dump)
  EXPECT_GE(cached.size(), 4u);  // two piles × two variants, and the figure pile's pictures
  experiments::run_isolation_experiment(merged, o);
  const auto a = nlohmann::json::parse(core::read_text_file(serial.out_dir + "/isolation.json"));
  const auto b = nlohmann::json::parse(core::read_text_file(merged.out_dir + "/isolation.json"));
  EXPECT_EQ(a.at("results"), b.at("results"));
  // The matchers compared on the [Diss] loop's pairs: unfiltered StereoBM with the skill's own settings is the diss
  // preset's stereo (oracle: the same counts), and every rate is a share.
  const auto& engines = a.at("results").at("stereo_engines");
  const auto& diss = a.at("results").at("variants").at("diss");
  EXPECT_EQ(engines.at("bm").at("stereo_bad_pixel_rate"), diss.at("stereo_bad_pixel_rate"));
  EXPECT_EQ(engines.at("bm").at("stereo_density"), diss.at("stereo_density"));
  for (const char* k : {"sad", "sad_texture", "bm_filtered", "sgbm", "sgbm_filtered"}) {
    for (const char* rate : {"stereo_bad_pixel_rate", "stereo_density"}) {
      const double r = engines.at(k).at(rate).get<double>();
      EXPECT_TRUE(r >= 0 && r <= 1) << k << " " << rate << " " << r;
    }
  }
  // A filter only removes disparities: never denser than the same matcher without it.
  EXPECT_LE(engines.at("bm_filtered").at("stereo_density").get<double>(), engines.at("bm").at("stereo_density").get<double>());
  EXPECT_LE(engines.at("sad_texture").at("stereo_density").get<double>(), engines.at("sad").at("stereo_density").get<double>());
  for (const auto& [name, v] : a.at("results").at("variants").items()) {  // the count, its share, its interval
    const int piles = v.at("piles").get<int>(), cleared = v.at("piles_cleared").get<int>();
    EXPECT_DOUBLE_EQ(v.at("cleared_fraction").get<double>(), double(cleared) / piles) << name;
    EXPECT_LE(v.at("piles_cleared_interval_95").at(0).get<double>(), double(cleared) / piles) << name;
    EXPECT_GE(v.at("piles_cleared_interval_95").at(1).get<double>(), double(cleared) / piles) << name;
  }
  for (const auto& e : fs::directory_iterator(serial.out_dir)) {
    if (e.path().extension() != ".png") continue;
    EXPECT_TRUE(core::read_text_file(e.path().string()) ==
                core::read_text_file((fs::path(merged.out_dir) / e.path().filename()).string()))
        << e.path().filename() << " differs";
  }
  EXPECT_TRUE(cached == tree_bytes(cache));  // used as it was: nothing cleared again
}

}  // namespace
}  // namespace clothsense::test
