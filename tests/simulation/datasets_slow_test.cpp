// The quick pile, hanging, unfold and track datasets end to end (slow: tens of seconds each).

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "support/test_paths.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;
namespace fs = std::filesystem;

namespace {

cs::core::DatasetIndex make(const std::string& kind, std::uint64_t seed, int count = 0) {
  const fs::path d = fs::path(CLOTHSENSE_TEST_TMP_DIR) / ("slow_" + kind);
  fs::remove_all(d);
  sim::DatasetOptions o;
  o.out_dir = d.string();
  o.seed = seed;
  o.quick = true;
  o.count = count;
  sim::generate_dataset(kind, o);
  return cs::core::read_dataset_index(o.out_dir);
}

nlohmann::json labels(const cs::core::DatasetItem& item) {
  return nlohmann::json::parse(cs::core::read_text_file(item.file("labels")));
}

}  // namespace

TEST(DatasetsSlow, QuickPileHasStereoTruthAndATopItem_Seed1) {
  const auto index = make("pile", 1);
  ASSERT_EQ(index.items.size(), 1u);
  const auto& item = index.items[0];
  const auto j = labels(item);
  EXPECT_EQ(j["garments"].size(), 5u);
  const int top = j["top_item"].get<int>();
  EXPECT_GE(top, 1);
  EXPECT_LE(top, 5);
  const cv::Mat mask = cv::imread(item.file("mask"), cv::IMREAD_UNCHANGED);
  EXPECT_GT(cv::countNonZero(mask == top), 0);
  // Disparity PNG (px × 256) against the overhead geometry: table pixels at z = 1.1 m.
  const auto stereo = nlohmann::json::parse(cs::core::read_text_file(item.file("stereo")));
  const cv::Mat disp = cv::imread(item.file("disparity"), cv::IMREAD_UNCHANGED);
  const cv::Mat lmask = cv::imread(item.file("left_mask"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(disp.type(), CV_16U);
  const double fB = stereo["fx"].get<double>() * stereo["baseline_m"].get<double>();
  int n = 0;
  for (int y = 0; y < disp.rows; y += 9)
    for (int x = 0; x < disp.cols; x += 9)
      if (lmask.at<std::uint8_t>(y, x) == sim::kMaskTable) {
        EXPECT_NEAR(disp.at<std::uint16_t>(y, x) / 256.0, fB / 1.1, 1.0 / 256);
        ++n;
      }
  EXPECT_GT(n, 10);
}

TEST(DatasetsSlow, QuickHangingHasFrontAndSideSilhouettes_Seed1) {
  const auto index = make("hanging", 1, 1);
  ASSERT_EQ(index.items.size(), 6u * 1 * 2 * 2);
  for (const auto& item : index.items) {
    const cv::Mat sil = cv::imread(item.file("silhouette"), cv::IMREAD_UNCHANGED);
    EXPECT_GT(cv::countNonZero(sil), 500) << item.id;
    EXPECT_TRUE(item.attributes.at("view") == "front" || item.attributes.at("view") == "side");
  }
}

TEST(DatasetsSlow, QuickUnfoldHasThreeStartsWithHeightImages_Seed1) {
  const auto index = make("unfold", 1);
  ASSERT_EQ(index.items.size(), 3u);
  std::set<std::string> configs;
  for (const auto& item : index.items) {
    configs.insert(item.attributes.at("configuration"));
    const cv::Mat h = cs::core::read_depth_png(item.file("height"), 10000.0);  // 0.1 mm units
    const cv::Mat mask = cv::imread(item.file("mask"), cv::IMREAD_UNCHANGED);
    double hmax = 0;
    cv::minMaxLoc(h, nullptr, &hmax, nullptr, nullptr, mask == sim::garment_mask_id(0));
    EXPECT_GT(hmax, 0.0) << item.id;
    EXPECT_LT(hmax, 0.3) << item.id;  // a washcloth on the table
  }
  EXPECT_EQ(configs, (std::set<std::string>{"dropped", "folded", "placed"}));
}

TEST(DatasetsSlow, QuickTrackSequencesShowHandsAndKeepVertexCorrespondence_Seed1) {
  const auto index = make("track", 1, 1);
  ASSERT_EQ(index.items.size(), 10u);  // 5 motions × textured/textureless
  for (const auto& item : index.items) {
    const cs::core::FrameSequence seq(item.file("sequence"));
    ASSERT_GT(seq.size(), 1u) << item.id;
    std::size_t nv = 0;
    for (std::size_t f = 0; f < seq.size(); ++f) {
      const std::string stem = (fs::path(item.file("sequence")) / cs::core::frame_stem(static_cast<int>(f))).string();
      const cv::Mat mask = cv::imread(stem + ".mask.png", cv::IMREAD_UNCHANGED);
      EXPECT_GT(cv::countNonZero(mask == sim::kMaskSkin), 100) << item.id << " frame " << f;
      const auto m = cs::core::read_ply(stem + ".vertices.ply");
      if (f == 0) nv = m.vertices.size();
      EXPECT_EQ(m.vertices.size(), nv);
    }
  }
}
