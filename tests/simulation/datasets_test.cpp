// Dataset generators: layout read back through core::read_dataset_index, determinism, resume, shards.

#include "clothsense/simulation/datasets.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/task_pool.hpp"
#include "support/test_paths.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::path(CLOTHSENSE_TEST_TMP_DIR) / name;
  fs::remove_all(d);
  return d.string();
}

sim::DatasetOptions quick_lying(const std::string& dir, std::uint64_t seed) {
  sim::DatasetOptions o;
  o.out_dir = dir;
  o.seed = seed;
  o.quick = true;
  o.count = 1;  // one article: a flat and a dropped instance
  return o;
}

}  // namespace

TEST(Datasets, QuickLyingReadsBackWithLabelsMasksAndMeshes_Seed2) {
  const std::string dir = fresh_dir("lying_seed2");
  const cs::core::DatasetIndex made = sim::generate_lying_dataset(quick_lying(dir, 2));
  const cs::core::DatasetIndex index = cs::core::read_dataset_index(dir);
  ASSERT_EQ(index.items.size(), 2u);
  EXPECT_EQ(made.items.size(), 2u);
  EXPECT_EQ(index.kind, "lying");
  EXPECT_TRUE(index.quick);
  EXPECT_EQ(index.items[0].attributes.at("pose"), "flat");
  EXPECT_EQ(index.items[1].attributes.at("pose"), "drop");
  EXPECT_EQ(index.items[0].article, index.items[1].article);
  EXPECT_EQ(index.items[0].characteristics, index.items[1].characteristics);
  EXPECT_EQ(index.items[0].attributes.at("lying_category"), "shirt");  // Table 3.1's largest class first
  for (const auto& item : index.items) {
    const cs::core::RgbdFrame f = cs::core::read_frame_pair(item.file("color"), item.file("depth"),
                                                            cs::core::read_camera_json(item.file("camera")).camera);
    f.validate(item.id);
    const cv::Mat mask = cv::imread(item.file("mask"), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8U);
    EXPECT_GT(cv::countNonZero(mask == sim::garment_mask_id(0)), 2000) << item.id;
    const cs::core::Mesh m = cs::core::read_ply(item.file("vertices"));
    EXPECT_GT(m.vertices.size(), 100u);
    EXPECT_FALSE(m.faces.empty());
    EXPECT_TRUE(fs::exists(item.file("labels")));
  }
}

TEST(Datasets, SameSeedSameBytesAndResumeSkipsFinishedUnits_Seed5) {
  const std::string a = fresh_dir("lying_seed5_a"), b = fresh_dir("lying_seed5_b");
  sim::generate_lying_dataset(quick_lying(a, 5));
  // b is made in two shards, the second first: same items, same bytes.
  sim::DatasetOptions ob = quick_lying(b, 5);
  ob.shard_count = 2;
  ob.shard_index = 1;
  const auto partial = sim::generate_lying_dataset(ob);
  EXPECT_EQ(partial.items.size(), 1u);
  EXPECT_FALSE(fs::exists(fs::path(b) / "index.json"));
  ob.shard_index = 0;
  EXPECT_EQ(sim::generate_lying_dataset(ob).items.size(), 2u);
  ASSERT_TRUE(fs::exists(fs::path(b) / "index.json"));
  for (const char* f : {"a0000_i0/000000.color.png", "a0000_i0/000000.depth.png", "a0000_i1/000000.mask.png",
                        "a0000_i1/000000.vertices.ply", "a0000_i1/labels.json", "index.json"})
    EXPECT_EQ(cs::core::read_text_file((fs::path(a) / f).string()), cs::core::read_text_file((fs::path(b) / f).string()))
        << f;
  // Resume: a finished unit is not made again (its files keep their time stamps).
  const fs::path probe = fs::path(a) / "a0000_i1" / "000000.color.png";
  const auto before = fs::last_write_time(probe);
  int calls = 0;
  sim::DatasetOptions again = quick_lying(a, 5);
  again.progress = [&](const cs::core::Progress&) { ++calls; };
  EXPECT_EQ(sim::generate_lying_dataset(again).items.size(), 2u);
  EXPECT_EQ(fs::last_write_time(probe), before);
  EXPECT_EQ(calls, 2);  // one "done" report per unit, no "started" reports
  // A removed unit marker is made again.
  fs::remove(fs::path(a) / "a0000_i1" / "index.json");
  sim::generate_lying_dataset(quick_lying(a, 5));
  EXPECT_TRUE(fs::exists(fs::path(a) / "a0000_i1" / "index.json"));
}

TEST(Datasets, RefusesAFolderMadeWithOtherSettings) {
  const std::string dir = fresh_dir("lying_mixed");
  sim::generate_lying_dataset(quick_lying(dir, 3));
  EXPECT_THROW(sim::generate_lying_dataset(quick_lying(dir, 4)), cs::Error);
  sim::DatasetOptions bad = quick_lying(dir, 3);
  bad.shard_index = 2;
  bad.shard_count = 2;
  EXPECT_THROW(sim::generate_lying_dataset(bad), cs::Error);
  EXPECT_THROW(sim::generate_dataset("sofa", quick_lying(dir, 3)), cs::Error);
}

TEST(Datasets, BalancedLyingSetHasEveryCategoryOnceAndIsItsOwnSetting) {
  const std::string dir = fresh_dir("lying_balanced");
  sim::DatasetOptions o = quick_lying(dir, 3);
  o.count = 14;
  o.instances = 1;
  o.balanced_categories = true;
  const cs::core::DatasetIndex index = sim::generate_lying_dataset(o);
  std::map<std::string, int> per_category;
  for (const auto& item : index.items) ++per_category[item.attributes.at("lying_category")];
  // Table 3.1's proportions would give 14 articles as 6 shirts and 1 jacket; balanced, 2 of each category.
  ASSERT_EQ(per_category.size(), cs::core::lying_categories().size());
  for (const auto& [category, n] : per_category) EXPECT_EQ(n, 2) << category;
  sim::DatasetOptions unbalanced = o;
  unbalanced.balanced_categories = false;
  EXPECT_THROW(sim::generate_lying_dataset(unbalanced), cs::Error);  // the folder holds the balanced set
  EXPECT_EQ(sim::generate_lying_dataset(o).items.size(), 14u);        // and is reused with its own settings
}

TEST(Datasets, UnitCountsFollowTheDissertation) {
  sim::DatasetOptions o;
  o.out_dir = "unused";
  EXPECT_EQ(sim::dataset_unit_count("lying", o), 202 * 5);       // Table 3.1 articles × 5 instances
  EXPECT_EQ(sim::dataset_unit_count("hanging", o), 6 * 5 * 10);  // 300 hangs → 600 views
  EXPECT_EQ(sim::dataset_unit_count("unfold", o), 3 * 10);
  EXPECT_EQ(sim::dataset_unit_count("track", o), 12);            // 7 shirts, 1 pants, 2 shorts, 2 posters
  o.count = 30;
  EXPECT_EQ(sim::dataset_unit_count("lying", o), 30 * 5);
}

TEST(Datasets, RelativeOutputFolderGivesTheSameIndex_Seed2) {
  // A relative --out must give paths relative to the folder in index.json, resumed or not.
  const std::string abs_dir = fresh_dir("lying_relative");
  const std::string rel_dir = fs::relative(abs_dir, fs::current_path()).string();
  ASSERT_FALSE(fs::path(rel_dir).is_absolute());
  sim::generate_lying_dataset(quick_lying(rel_dir, 2));
  sim::generate_lying_dataset(quick_lying(rel_dir, 2));  // resumed: every unit read back
  const auto index = cs::core::read_dataset_index(abs_dir);
  ASSERT_EQ(index.items.size(), 2u);
  for (const auto& item : index.items) EXPECT_TRUE(fs::exists(item.file("color"))) << item.file("color");
  const std::string text = cs::core::read_text_file((fs::path(abs_dir) / "index.json").string());
  EXPECT_NE(text.find("\"a0000_i0/000000.color.png\""), std::string::npos) << text.substr(0, 400);
}

namespace {
void expect_same_tree(const fs::path& a, const fs::path& b) {
  const auto ta = cs::test::tree_bytes(a), tb = cs::test::tree_bytes(b);
  ASSERT_EQ(ta.size(), tb.size()) << a << " and " << b << " hold different numbers of files";
  for (const auto& [name, bytes] : ta) {
    const auto it = tb.find(name);
    ASSERT_NE(it, tb.end()) << name << " missing in " << b;
    EXPECT_TRUE(it->second == bytes) << name << " differs between " << a << " and " << b;
  }
}
}  // namespace

// Scale-out: the same dataset made on one thread, on a pool of three, and as two shards in folders of their own
// merged afterwards — the same bytes, every file.
TEST(Datasets, PoolAndMergedShardsGiveTheBytesOfOneSerialRun_Seed6) {
  sim::DatasetOptions serial = quick_lying(fresh_dir("lying_seed6_serial"), 6);
  sim::generate_lying_dataset(serial);

  cs::core::TaskPool pool(3);
  sim::DatasetOptions pooled = quick_lying(fresh_dir("lying_seed6_pool"), 6);
  pooled.pool = &pool;
  sim::generate_lying_dataset(pooled);
  expect_same_tree(serial.out_dir, pooled.out_dir);

  std::vector<std::string> shards;
  for (int i = 0; i < 2; ++i) {
    sim::DatasetOptions o = quick_lying(fresh_dir("lying_seed6_shard" + std::to_string(i)), 6);
    o.shard_index = i;
    o.shard_count = 2;
    EXPECT_EQ(sim::generate_lying_dataset(o).items.size(), 1u);
    EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "index.json"));
    shards.push_back(o.out_dir);
  }
  // One shard alone is refused before anything is written.
  const std::string merged = fresh_dir("lying_seed6_merged");
  EXPECT_THROW(sim::merge_dataset_shards({shards[0]}, merged), cs::Error);
  EXPECT_FALSE(fs::exists(merged));
  const cs::core::DatasetIndex index = sim::merge_dataset_shards(shards, merged);
  EXPECT_EQ(index.items.size(), 2u);
  expect_same_tree(serial.out_dir, merged);
  // Merging into one of the shard folders gives the same bytes too.
  sim::merge_dataset_shards(shards, shards[1]);
  expect_same_tree(serial.out_dir, shards[1]);
}

TEST(Datasets, MergeRefusesShardsOfOtherSettings) {
  sim::DatasetOptions a = quick_lying(fresh_dir("lying_merge_a"), 7);
  a.shard_count = 2;
  sim::generate_lying_dataset(a);
  sim::DatasetOptions b = quick_lying(fresh_dir("lying_merge_b"), 8);  // another seed
  b.shard_count = 2;
  b.shard_index = 1;
  sim::generate_lying_dataset(b);
  const std::string merged = fresh_dir("lying_merge_out");
  try {
    sim::merge_dataset_shards({a.out_dir, b.out_dir}, merged);
    FAIL() << "no error";
  } catch (const cs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("other settings"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(merged));
  EXPECT_THROW(sim::merge_dataset_shards({fresh_dir("not_a_dataset")}, merged), cs::Error);
}
