#include "clothsense/core/dataset_index.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "support/test_paths.hpp"

namespace clothsense::core {
namespace {

TEST(Clothing, NamesRoundTripAndTableOrder) {
  for (Category c : all_categories()) EXPECT_EQ(category_from_name(category_name(c)), c);
  EXPECT_FALSE(category_from_name("hat"));
  EXPECT_EQ(characteristic_names()[0], "collar");
  EXPECT_EQ(characteristic_names()[26], "bicep_hem");
  EXPECT_EQ(characteristic_index("denim"), static_cast<int>(Characteristic::kDenim));
  EXPECT_EQ(*lying_category(Category::kLongSleeveShirt), "shirt");
  EXPECT_FALSE(lying_category(Category::kUnderwear));
  int total = 0;
  for (int n : lying_category_article_counts()) total += n;
  EXPECT_EQ(total, 202);  // [Diss Table 3.1]
}

TEST(DatasetIndex, AnotherKindIsRefusedAndNoKindAccepted) {
  DatasetIndex idx;
  idx.kind = "lying";
  EXPECT_NO_THROW(check_dataset_kind(idx, "d", "lying"));
  try {
    check_dataset_kind(idx, "d", "hanging");
    FAIL() << "a lying dataset passed as a hanging one";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("d: is a lying dataset, not a hanging dataset"), std::string::npos) << e.what();
  }
  idx.kind.clear();  // written by hand
  EXPECT_NO_THROW(check_dataset_kind(idx, "d", "hanging"));
}

TEST(DatasetIndex, WriteThenReadRoundTrip) {
  const auto dir = test::fresh_temp_dir("ds");
  write_text_file((dir / "a.png").string(), "x");
  DatasetIndex idx;
  idx.kind = "lying";
  idx.seed = 7;
  DatasetItem item;
  item.id = "a0001_i0";
  item.article = 1;
  item.category = "pants";
  set(item.characteristics, Characteristic::kDenim);
  set(item.characteristics, Characteristic::kBeltLoops);
  item.attributes["pose"] = "flat";
  item.files["color"] = (dir / "a.png").string();
  idx.items.push_back(item);
  write_dataset_index(dir.string(), idx);
  const DatasetIndex back = read_dataset_index(dir.string());
  ASSERT_EQ(back.items.size(), 1u);
  EXPECT_EQ(back.kind, "lying");
  EXPECT_EQ(back.seed, 7u);
  EXPECT_EQ(back.items[0].characteristics, item.characteristics);
  EXPECT_EQ(back.items[0].attributes.at("pose"), "flat");
  EXPECT_EQ(back.items[0].file("color"), (dir / "a.png").lexically_normal().string());
  EXPECT_THROW(back.items[0].file("depth"), Error);
}

TEST(DatasetIndex, ReadThenWriteFromARelativeFolderKeepsPaths) {
  const auto dir = test::fresh_temp_dir("rel");
  write_text_file((dir / "a.png").string(), "x");
  DatasetIndex idx;
  idx.kind = "hanging";
  DatasetItem item;
  item.id = "x";
  item.files["color"] = "a.png";  // relative to the folder
  idx.items.push_back(item);
  write_dataset_index(dir.string(), idx);
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.parent_path());
  const std::string rel = dir.filename().string();
  write_dataset_index(rel, read_dataset_index(rel));  // a generator re-run on a finished dataset
  const DatasetIndex back = read_dataset_index(rel);
  std::filesystem::current_path(cwd);
  EXPECT_EQ(std::filesystem::path(back.items[0].file("color")), (dir / "a.png").lexically_normal());
}

TEST(DatasetIndex, BadEntriesAreNamed) {
  const auto dir = test::fresh_temp_dir("bad");
  write_text_file((dir / "index.json").string(),
                  R"({"kind":"lying","items":[{"id":"x","category":"hat"}]})");
  try {
    read_dataset_index(dir.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown category \"hat\""), std::string::npos) << e.what();
  }
  write_text_file((dir / "index.json").string(),
                  R"({"kind":"lying","items":[{"id":"x","files":{"color":"missing.png"}}]})");
  EXPECT_THROW(read_dataset_index(dir.string()), Error);
  write_text_file((dir / "index.json").string(), R"({"kind":"lying","items":[{"id":"x","characteristics":"01"}]})");
  EXPECT_THROW(read_dataset_index(dir.string()), Error);
}

// Inputs found by fuzz/dataset_index_fuzz.cpp (docs/reliability.md): clothsense::Error, never another exception or UB.
TEST(DatasetIndex, NumberBeyondADoubleIsAnError) {
  const auto dir = test::fresh_temp_dir("overflow");
  // nlohmann's parser throws out_of_range (not parse_error) for -6e308: it escaped the reader.
  write_text_file((dir / "index.json").string(), R"({"format_version": 1, "items": [{"id": "a"}, -6e308]})");
  try {
    read_dataset_index(dir.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
  }
}

TEST(DatasetIndex, IntegerFieldOutsideTheIntRangeIsAnError) {
  const auto dir = test::fresh_temp_dir("int_range");
  for (const char* item : {R"({"id": "a", "article": 1e300})", R"({"id": "a", "instance": 4294967296})",
                           R"({"id": "a", "article": 2.5})"}) {
    write_text_file((dir / "index.json").string(), std::string(R"({"kind": "lying", "items": [)") + item + "]}");
    try {
      read_dataset_index(dir.string());
      ADD_FAILURE() << item;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("must be an integer"), std::string::npos) << e.what();
    }
  }
  write_text_file((dir / "index.json").string(), R"({"kind": "lying", "seed": -1, "items": []})");
  EXPECT_THROW(read_dataset_index(dir.string()), Error);
}

}  // namespace
}  // namespace clothsense::core
