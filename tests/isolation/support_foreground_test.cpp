// The support-plane foreground of RGB-D pile analysis (beyond [Diss]) against [Diss]'s border rule, on a tilted
// table with raised boxes whose heights are known by construction.

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "clothsense/isolation/pile_analysis_json.hpp"
#include "support/tilted_table_scene.hpp"

namespace clothsense::isolation {
namespace {

constexpr int kLow = 1, kMid = 2, kBorder = 3;  // instance ids of the boxes below

/// Three boxes on a table pitched 20 degrees: 3 cm, 6 cm, and a 9 cm one that runs off the right border.
test::TiltedTableScene three_boxes(std::uint64_t seed) {
  test::TiltedTableScene s;
  s.seed = seed;
  s.boxes = {{cv::Rect(40, 60, 90, 80), 0.03, {40, 40, 190}},
             {cv::Rect(160, 150, 100, 90), 0.06, {40, 170, 40}},
             {cv::Rect(300, 40, 100, 110), 0.09, {180, 60, 30}}};
  return s;
}

/// Fraction of the top region's pixels on box `id`.
double top_on(const PileAnalysis& a, const cv::Mat& instance, int id) {
  const cv::Mat top = a.segmentation.labels == a.top_region()->region.label;
  return static_cast<double>(cv::countNonZero(top & (instance == id))) / cv::countNonZero(top);
}

TEST(SupportForeground, FittedPlaneRanksBoxesByHeightAndKeepsTheBorderBoxSeed1Pitch20) {
  const test::TiltedTableScene s = three_boxes(1);
  cv::Mat instance;
  const core::RgbdFrame f = s.render(&instance);
  const PileAnalysis a = analyze_rgbd_pile(f, std::nullopt);  // defaults: the plane is fitted
  ASSERT_EQ(a.support_source, SupportSource::kFitted);
  ASSERT_TRUE(a.support_plane_camera.has_value());
  // Exact depth: the fitted plane is the table's (the boxes hold ~20 % of the pixels, far from it).
  constexpr double kAngleTolRad = 1e-3, kOffsetTolM = 1e-3;
  EXPECT_LT(std::acos(std::min(1.0, a.support_plane_camera->normal.dot(s.normal()))), kAngleTolRad);
  EXPECT_NEAR(a.support_plane_camera->offset, s.distance_m, kOffsetTolM);
  // Every box is foreground (the border one too), the table is not: three large regions (the rest are the strips of
  // blended colour the segmentation leaves along the boxes' edges, also above the plane).
  int large = 0;
  for (const RankedRegion& r : a.regions) large += r.region.area_px > 2000;
  EXPECT_EQ(large, 3);
  ASSERT_TRUE(a.top.has_value());
  EXPECT_GT(top_on(a, instance, kBorder), 0.95);
  EXPECT_TRUE(a.top_region()->region.touches_border);
  EXPECT_NEAR(*a.top_region()->mean_height_m, 0.09, kOffsetTolM);
  ASSERT_TRUE(a.grasp.has_value());
  EXPECT_EQ(instance.at<int>(a.grasp->pixel), kBorder);
  EXPECT_FALSE(a.grasp->point_world_m.has_value());  // no pose: the fitted plane has no world frame
}

TEST(SupportForeground, DissPresetDropsTheBorderBoxAndKnownPoseGivesTheSameHeightsSeed2Pitch20) {
  const test::TiltedTableScene s = three_boxes(2);
  cv::Mat instance;
  const core::RgbdFrame f = s.render(&instance);
  // [Diss]'s border rule: the 9 cm box and the table touch the border; the 6 cm box is on top. With the pose, heights
  // above the table rank. (The clearance guard keeps the edge strips of the 9 cm box, which do not touch the border
  // and inherit part of its height, out of the ranking, as in the stereo tests.)
  PileAnalysisOptions border_rule = PileAnalysisOptions::diss();
  border_rule.min_clearance_px = 3;
  const PileAnalysis diss = analyze_rgbd_pile(f, s.T_world_camera(), border_rule);
  ASSERT_TRUE(diss.top.has_value());
  EXPECT_GT(top_on(diss, instance, kMid), 0.95);
  for (const RankedRegion& r : diss.regions) EXPECT_FALSE(r.region.touches_border);
  EXPECT_NEAR(diss.grasp->point_world_m->z(), 0.06, 1e-3);
  // The defaults with the same pose: the plane comes from the pose, the border box is back on top.
  const PileAnalysis ours = analyze_rgbd_pile(f, s.T_world_camera());
  EXPECT_EQ(ours.support_source, SupportSource::kPose);
  ASSERT_TRUE(ours.top.has_value());
  EXPECT_GT(top_on(ours, instance, kBorder), 0.95);
  EXPECT_NEAR(ours.grasp->point_world_m->z(), 0.09, 1e-3);
  int low_seen = 0;
  for (const RankedRegion& r : ours.regions) {
    const cv::Point c(static_cast<int>(r.region.centroid_px.x), static_cast<int>(r.region.centroid_px.y));
    if (r.region.area_px > 2000 && instance.at<int>(c) == kLow) {
      ++low_seen;
      EXPECT_NEAR(*r.mean_height_m, 0.03, 1e-3);
      EXPECT_NEAR(*r.above_fraction, 1.0, 1e-9);
    }
  }
  EXPECT_EQ(low_seen, 1);
}

TEST(SupportForeground, EmptyTableSaysWhyThereIsNoTopSeed3) {
  test::TiltedTableScene s;
  s.seed = 3;
  const core::RgbdFrame f = s.render();
  const PileAnalysis a = analyze_rgbd_pile(f, std::nullopt);
  EXPECT_FALSE(a.top.has_value());
  EXPECT_EQ(a.no_top, NoTopReason::kNoForeground);
  EXPECT_EQ(a.largest_region_fraction, 0.0);  // the extraction loop would call the table cleared
  const nlohmann::json j = pile_analysis_json(a);
  EXPECT_TRUE(j.at("top").is_null());
  EXPECT_EQ(j.at("no_top").at("reason"), "no_foreground");
  EXPECT_NE(j.at("no_top").at("message").get<std::string>().find("support plane"), std::string::npos);
  EXPECT_EQ(j.at("support").at("source"), "fitted");
  // A box smaller than the plane rule's minimum size (0.2 % of 400x300 = 240 px) is foreground, not ranked.
  s.boxes = {{cv::Rect(150, 100, 12, 12), 0.05, {40, 40, 190}}};
  const PileAnalysis small = analyze_rgbd_pile(s.render(), std::nullopt);
  EXPECT_FALSE(small.top.has_value());
  EXPECT_EQ(small.no_top, NoTopReason::kTooSmall);
  EXPECT_EQ(pile_analysis_json(small).at("no_top").at("reason"), "too_small");
}

TEST(SupportForeground, WithoutASupportPlaneEverySegmentIsForegroundAndTheNearestIsTopSeed5) {
  // Eight strips side by side over the whole image (12.5 % of it each) at heights going up and down; a tilted
  // plane catches three of them (~34 % of the depth), so a support plane here must hold half of the depth.
  test::TiltedTableScene s;
  s.seed = 5;
  s.pitch_deg = 0;
  const cv::Vec3b colors[] = {{40, 40, 190}, {40, 170, 40}, {180, 60, 30}, {30, 170, 190},
                              {170, 40, 170}, {200, 200, 200}, {20, 90, 140}, {140, 120, 20}};
  const double heights[] = {0.04, 0.13, 0.01, 0.22, 0.07, 0.16, 0.10, 0.19};  // the 22 cm strip (x 150-199) is nearest
  for (int k = 0; k < 8; ++k) s.boxes.push_back({cv::Rect(k * 50, 0, 50, 300), heights[k], colors[k]});
  cv::Mat instance;
  const core::RgbdFrame f = s.render(&instance);
  PileAnalysisOptions o;
  o.support.min_inlier_fraction = 0.5;
  const PileAnalysis a = analyze_rgbd_pile(f, std::nullopt, o);
  EXPECT_EQ(a.support_source, SupportSource::kNone);
  ASSERT_TRUE(a.top.has_value()) << a.no_top_message;
  EXPECT_GT(top_on(a, instance, 4), 0.95);
  EXPECT_NEAR(a.top_region()->mean_depth_m, s.distance_m - 0.22, 1e-3);  // pitch 0: depth = distance - height
  EXPECT_GT(a.largest_region_fraction, 0.1);  // the strips are foreground: the loop would not call this cleared
  // [Diss]'s border rule: every strip touches the border, so none of them is foreground.
  const PileAnalysis diss = analyze_rgbd_pile(f, std::nullopt, PileAnalysisOptions::diss());
  EXPECT_LT(diss.largest_region_fraction, 0.005);
}

TEST(SupportForeground, OptionsAreValidatedAndDissDiffersOnlyWhereItSays) {
  PileAnalysisOptions o;
  o.support.min_above_fraction = 0;
  EXPECT_TRUE(o.validate().has_value());
  o = PileAnalysisOptions{};
  o.support.iterations = 0;
  EXPECT_THROW(analyze_rgbd_pile(three_boxes(4).render(), std::nullopt, o), Error);
  const PileAnalysisOptions ours, diss = PileAnalysisOptions::diss();
  EXPECT_EQ(ours.min_clearance_px, 3.0);
  EXPECT_TRUE(ours.support.enabled);
  EXPECT_EQ(diss.min_clearance_px, 0.0);
  EXPECT_FALSE(diss.support.enabled);
  EXPECT_EQ(diss.min_region_fraction, ours.min_region_fraction);
  EXPECT_EQ(diss.stereo.block_size, 11);
  EXPECT_EQ(diss.segmentation.k_reference, 500.0);
}

}  // namespace
}  // namespace clothsense::isolation
