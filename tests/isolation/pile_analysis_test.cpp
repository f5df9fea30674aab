#include "clothsense/isolation/pile_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "support/pile_stereo_scene.hpp"

namespace clothsense::isolation {
namespace {

/// Three overlapping items on the table, the highest (blue) at 8 cm; with `border_item`, also a 12 cm item that runs
/// off the right border.
test::PileStereoScene pile(std::uint64_t seed, bool border_item = false) {
  test::PileStereoScene s = test::PileStereoScene::standard(seed);
  s.layers = {
      {-0.30, -0.25, 0.05, 0.10, 0.02, {40, 40, 170}},   // red-ish, lowest
      {-0.10, -0.05, 0.25, 0.30, 0.05, {40, 160, 40}},   // green
      {-0.20, 0.00, 0.05, 0.20, 0.08, {170, 50, 30}},    // blue, top of the pile
  };
  if (border_item) s.layers.push_back({0.40, -0.30, 0.90, 0.10, 0.12, {30, 170, 190}});  // yellow
  return s;
}

constexpr int kTopLayer = 3;  // instance id (layer index + 1) of the blue item

/// Fraction of the region's pixels that belong to instance `id`.
double overlap(const cv::Mat& labels, int label, const cv::Mat& instance, int id) {
  int in = 0, n = 0;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (labels.at<int>(y, x) == label) {
        ++n;
        in += instance.at<int>(y, x) == id;
      }
  return n ? static_cast<double>(in) / n : 0.0;
}

void expect_blue_item_on_top(const PileAnalysis& a, const test::PileStereoScene& s, const cv::Mat& instance) {
  ASSERT_TRUE(a.top.has_value());
  const RankedRegion& top = *a.top_region();
  EXPECT_GT(overlap(a.segmentation.labels, top.region.label, instance, kTopLayer), 0.9);
  ASSERT_TRUE(a.grasp.has_value());
  EXPECT_EQ(instance.at<int>(a.grasp->pixel), kTopLayer);
  ASSERT_TRUE(a.grasp->point_world_m.has_value());
  const Eigen::Vector3d& p = *a.grasp->point_world_m;
  const test::PileLayer& L = s.layers[kTopLayer - 1];
  EXPECT_GT(p.x(), L.x0_m);
  EXPECT_LT(p.x(), L.x1_m);
  EXPECT_GT(p.y(), L.y0_m);
  EXPECT_LT(p.y(), L.y1_m);
  // Integer disparities near 66 px: one disparity step is ~1.5 cm of depth here.
  constexpr double kHeightTolM = 0.016;
  EXPECT_NEAR(p.z(), L.height_m, kHeightTolM);
  for (const RankedRegion& r : a.regions) EXPECT_FALSE(r.region.touches_border);
}

TEST(PileAnalysis, RegionWithTheLargestDisparityIsTopSeed71) {
  const test::PileStereoScene s = pile(71);
  const auto img = s.render(1.0, 1.0);
  const PileAnalysis a = analyze_stereo_pile(img.left, img.right, s.calibration);
  expect_blue_item_on_top(a, s, img.instance);
  // The disparity of the top region is the one pasted for it: d = f B / (H - h) = 60 / 0.92.
  EXPECT_NEAR(a.top_region()->mean_disparity_px, 60.0 / 0.92, 0.6);
  EXPECT_NEAR(*a.top_region()->mean_height_m, 0.08, 0.01);
  EXPECT_GT(a.largest_region_fraction, 0.005);
}

TEST(PileAnalysis, DefaultsAndDissMatchOnStereoBmWithAndWithoutItsFiltersSeed74) {
  const PileAnalysisOptions ours, diss = PileAnalysisOptions::diss();
  EXPECT_EQ(ours.stereo.engine, stereo::StereoEngine::bm);
  EXPECT_EQ(diss.stereo.engine, stereo::StereoEngine::bm);
  EXPECT_EQ(diss.stereo.block_size, 11);  // [Diss §3.2.2]
  EXPECT_EQ(ours.stereo.block_size, 11);
  EXPECT_EQ(diss.stereo.left_right_max_diff, 1);
  EXPECT_TRUE(diss.stereo.match_gain && diss.stereo.left_right_check);
  EXPECT_EQ(diss.stereo.uniqueness_ratio, 0);
  EXPECT_EQ(diss.stereo.speckle_window_px, 0);
  EXPECT_EQ(diss.stereo.min_texture, 0.0);
  EXPECT_EQ(ours.stereo.uniqueness_ratio, 15);
  EXPECT_EQ(ours.stereo.speckle_window_px, 100);
  EXPECT_EQ(ours.stereo.min_texture, 0.0);
  // Both find the top item; both disparity maps come from StereoBM (1/16 px steps, the SAD reference gives integers);
  // the filters remove disparities: the preset keeps nearly every one the defaults keep (StereoBM's left-right check
  // runs after its uniqueness test, so a few it removed for a filtered rival come back), with the same value.
  const test::PileStereoScene s = pile(74);
  const auto img = s.render(1.0, 2.0);
  const PileAnalysis a_ours = analyze_stereo_pile(img.left, img.right, s.calibration, ours);
  const PileAnalysis a_diss = analyze_stereo_pile(img.left, img.right, s.calibration, diss);
  expect_blue_item_on_top(a_ours, s, img.instance);
  expect_blue_item_on_top(a_diss, s, img.instance);
  int fractional = 0, kept = 0, kept_by_both = 0;
  for (int y = 0; y < img.left.rows; ++y)
    for (int x = 0; x < img.left.cols; ++x) {
      const float d = a_diss.disparity.disparity_px.at<float>(y, x);
      if (a_diss.disparity.valid.at<uchar>(y, x)) fractional += d != std::round(d);
      if (!a_ours.disparity.valid.at<uchar>(y, x)) continue;
      ++kept;
      if (!a_diss.disparity.valid.at<uchar>(y, x)) continue;
      ++kept_by_both;
      EXPECT_EQ(a_ours.disparity.disparity_px.at<float>(y, x), d) << "at (" << x << ", " << y << ")";
    }
  EXPECT_GT(fractional, 1000);
  EXPECT_GT(kept_by_both, 0.998 * kept);
  EXPECT_LT(a_ours.disparity.density(), a_diss.disparity.density());
}

TEST(PileAnalysis, ItemTouchingTheBorderIsNeverForegroundSeed76) {
  const test::PileStereoScene s = pile(76, true);
  const auto img = s.render(1.0, 1.0);
  constexpr int kBorderItem = 4;
  const int border_item_px = cv::countNonZero(img.instance == kBorderItem);
  const PileAnalysis a = analyze_stereo_pile(img.left, img.right, s.calibration);
  for (const RankedRegion& r : a.regions) {
    EXPECT_FALSE(r.region.touches_border);
    // Texture blobs and edge strips inside the border item may be foreground; the item's own segment may not.
    EXPECT_LT(overlap(a.segmentation.labels, r.region.label, img.instance, kBorderItem) * r.region.area_px,
              0.05 * border_item_px)
        << "a foreground region covers much of the border item";
  }
}

TEST(PileAnalysis, ClearanceGuardLeavesThinStripsOutSeed76) {
  // The segmentation leaves strips of blended colour one or two pixels wide along edges; the guard (beyond [Diss])
  // does not rank them.
  const test::PileStereoScene s = pile(76, true);
  const auto img = s.render(1.0, 1.0);
  PileAnalysisOptions o = PileAnalysisOptions::diss();
  const PileAnalysis diss = analyze_stereo_pile(img.left, img.right, s.calibration, o);
  o.min_clearance_px = 3;
  const PileAnalysis guarded = analyze_stereo_pile(img.left, img.right, s.calibration, o);
  ASSERT_EQ(diss.regions.size(), guarded.regions.size());
  int left_out = 0;
  for (std::size_t i = 0; i < guarded.regions.size(); ++i) {
    const RankedRegion& g = guarded.regions[i];
    if (g.eligible) {
      EXPECT_GE(g.clearance_px, 3.0);
    }
    left_out += diss.regions[i].eligible && !g.eligible;
  }
  EXPECT_GT(left_out, 0) << "the scene has strips above the size minimum";
  ASSERT_TRUE(guarded.top.has_value());
  EXPECT_GE(guarded.top_region()->clearance_px, 3.0);
}

TEST(PileAnalysis, GainDifferenceBetweenTheCamerasIsHandledSeed72Gain1p6) {
  const test::PileStereoScene s = pile(72);
  const auto img = s.render(1.6, 2.0);
  const PileAnalysis a = analyze_stereo_pile(img.left, img.right, s.calibration);
  EXPECT_NEAR(a.disparity.gain, 1 / 1.6, 0.03);
  expect_blue_item_on_top(a, s, img.instance);
}

TEST(PileAnalysis, RgbdPathRanksByHeightSeed73) {
  const test::PileStereoScene s = pile(73);
  const auto img = s.render();
  core::RgbdFrame f;
  f.color = img.left;
  f.camera = s.calibration.camera;
  f.depth_m = cv::Mat(img.disparity_px.size(), CV_32F);
  for (int y = 0; y < f.depth_m.rows; ++y)
    for (int x = 0; x < f.depth_m.cols; ++x)
      f.depth_m.at<float>(y, x) = static_cast<float>(s.calibration.depth_from_disparity(img.disparity_px.at<float>(y, x)));
  const PileAnalysis a = analyze_rgbd_pile(f, s.calibration.T_world_camera);
  expect_blue_item_on_top(a, s, img.instance);
  EXPECT_NEAR(a.grasp->point_world_m->z(), 0.08, 1e-4);  // depth is exact here
  // Without the pose, minus the depth ranks the same way; the grasp point is then in the camera frame only.
  const PileAnalysis b = analyze_rgbd_pile(f, std::nullopt);
  ASSERT_TRUE(b.top.has_value());
  EXPECT_EQ(b.top_region()->region.label, a.top_region()->region.label);
  EXPECT_FALSE(b.grasp->point_world_m.has_value());
  EXPECT_NEAR(b.grasp->point_camera_m.z(), 0.92, 1e-4);
}

TEST(PileAnalysis, EmptyTableHasNoTopAndTinyRegionsAreNotRanked) {
  test::PileStereoScene s = test::PileStereoScene::standard(74);
  s.table_texture_amplitude = 0;  // a plain table is one segment, and it touches the border
  // One 1x1 cm item: about 10 px, with the strip of blended colour around it about 30 px = 0.025 % of the image,
  // below the 0.04 % minimum [Diss §3.2.2].
  s.layers = {{0.0, 0.0, 0.01, 0.01, 0.05, {40, 40, 200}}};
  const auto img = s.render();
  const PileAnalysis a = analyze_stereo_pile(img.left, img.right, s.calibration, PileAnalysisOptions::diss());
  EXPECT_FALSE(a.top.has_value());
  EXPECT_FALSE(a.grasp.has_value());
  EXPECT_EQ(a.no_top, NoTopReason::kTooSmall) << a.no_top_message;
  EXPECT_NE(a.no_top_message.find("0.04 %"), std::string::npos) << a.no_top_message;
  EXPECT_LT(a.largest_region_fraction, 0.005);  // the extraction loop would call this pile cleared
  PileAnalysisOptions o = PileAnalysisOptions::diss();
  o.min_region_fraction = 0.00005;  // 6 px
  const PileAnalysis b = analyze_stereo_pile(img.left, img.right, s.calibration, o);
  EXPECT_TRUE(b.top.has_value());
}

TEST(PileAnalysis, OverlayAndBadInput) {
  const test::PileStereoScene s = pile(75);
  const auto img = s.render();
  const PileAnalysis a = analyze_stereo_pile(img.left, img.right, s.calibration);
  const cv::Mat overlay = draw_pile_analysis(img.left, a);
  EXPECT_EQ(overlay.size(), img.left.size());
  const cv::Vec3b dot = overlay.at<cv::Vec3b>(a.grasp->pixel);
  EXPECT_EQ(dot, cv::Vec3b(0, 0, 255));  // the red grasp point
  EXPECT_THROW(analyze_stereo_pile(img.left, img.right(cv::Rect(0, 0, 100, 100)), s.calibration), Error);
  EXPECT_THROW(analyze_stereo_pile(cv::Mat(), img.right, s.calibration), Error);
  PileAnalysisOptions o;
  o.min_region_fraction = 2;
  EXPECT_THROW(analyze_stereo_pile(img.left, img.right, s.calibration, o), Error);
}

}  // namespace
}  // namespace clothsense::isolation
