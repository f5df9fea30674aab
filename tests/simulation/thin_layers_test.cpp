// Thin layers (ClothOptions::layer_thickness_m): cloth-cloth contact at a thickness that does not depend on the
// particle spacing. Ground truth by construction: a towel folded in half has two layers, one thickness apart.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "support/thin_layers.hpp"
#include "clothsense/simulation/self_penetration.hpp"
#include "clothsense/simulation/sensor_rig.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
using namespace clothsense::test::thin_layers;

/// Medians of the noiseless overhead Kinect height at the pixels of the folded towel's flat double layer (the
/// particles fold_layer_gap measures, the flap's top) and of its single layer (particles of the lower half at least
/// 3 cm from its outline with no flap particle within 5 cm in x, y).
std::pair<double, double> single_and_double_layer_heights(const cs::ClothWorld& world) {
  cs::WorldCameraOptions co;
  co.kinect.noise = false;
  const cs::WorldCameras cams(co);
  clothsense::core::Rng rng(1);
  const cs::OverheadCapture c = cams.capture_overhead(world, rng);
  const Eigen::Isometry3d T_camera_world = c.T_world_rgbd.inverse();
  const clothsense::core::Camera& cam = c.rgbd.frame.camera;
  auto height_at = [&](const Eigen::Vector3f& p) -> double {
    const Eigen::Vector3d q = T_camera_world * p.cast<double>();
    const int u = static_cast<int>(std::lround(cam.fx * q.x() / q.z() + cam.cx));
    const int v = static_cast<int>(std::lround(cam.fy * q.y() / q.z() + cam.cy));
    if (u < 0 || v < 0 || u >= c.measured_height_m.cols || v >= c.measured_height_m.rows) return -1;
    return c.measured_height_m.at<float>(v, u);
  };
  const cs::Garment& g = world.garment(0);
  const auto x = world.garment_positions(0);
  float x0 = 1e9f;
  for (const auto& q : g.pattern_xy)
    if (std::abs(q.x()) < std::abs(x0)) x0 = q.x();
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& q : g.pattern_xy) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  constexpr float kInsideM = 0.03f, kClearM = 0.05f, kCreaseMarginM = 0.2f;
  std::vector<double> single, twice;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Eigen::Vector2f q = g.pattern_xy[k];
    if (q.x() < lo.x() + kInsideM || q.x() > hi.x() - kInsideM || q.y() < lo.y() + kInsideM || q.y() > hi.y() - kInsideM) continue;
    if (q.x() > x0 + kCreaseMarginM) {
      twice.push_back(height_at(x[k]));
    } else if (q.x() < x0) {
      bool clear = true;
      for (std::size_t j = 0; j < x.size() && clear; ++j)
        clear = !(g.pattern_xy[j].x() > x0 && (x[j] - x[k]).head<2>().norm() < kClearM);
      if (clear) single.push_back(height_at(x[k]));
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return -1.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::printf("Kinect pixels: %zu single layer, %zu double layer\n", single.size(), twice.size());
  return {median(single), median(twice)};
}
}  // namespace

TEST(ThinLayers, OptionsAreValidated) {
  cs::ClothOptions o;
  EXPECT_FALSE(o.validate().has_value());
  o.layer_thickness_m = -0.001;
  EXPECT_TRUE(o.validate().has_value());
  o.layer_thickness_m = 0.2;
  EXPECT_TRUE(o.validate().has_value());
  o.layer_thickness_m = std::nan("");
  EXPECT_TRUE(o.validate().has_value());
  o.layer_thickness_m = kThicknessM;
  EXPECT_FALSE(o.validate().has_value());
  o.collision_distance_m = 0.01;  // two ways of saying how far cloth keeps from cloth
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(cs::ClothWorld{o}, clothsense::Error);
  cs::GarmentOptions g;
  g.layer_separation_m = -0.001;
  EXPECT_TRUE(g.validate().has_value());
}

TEST(ThinLayers, GarmentBuiltAtTheThicknessIsAtRestWithSeamsOfThatLength_Seed2) {
  for (Category c : {Category::kShortSleeveShirt, Category::kPants}) {
    const cs::Garment g = make(c, 2, 0.04, kThicknessM);
    float front = 0, back = 0;  // the panels' heights in the canonical pose
    for (std::size_t k = 0; k < g.particle_count(); ++k)
      (g.panel[k] == cs::Panel::kFront ? front : back) = g.rest_positions[k].z();
    EXPECT_NEAR(front - back, kThicknessM, 1e-6);
    cs::ClothOptions o;
    o.layer_thickness_m = kThicknessM;
    cs::ClothWorld w(o);
    EXPECT_DOUBLE_EQ(w.collision_distance(), kThicknessM);
    w.add_garment(g);
    const auto before = w.garment_positions(0);
    w.simulate(1.0);
    const auto after = w.garment_positions(0);
    double max_move = 0;
    for (std::size_t k = 0; k < before.size(); ++k) max_move = std::max(max_move, static_cast<double>((after[k] - before[k]).norm()));
    EXPECT_LT(max_move, 0.002) << clothsense::core::category_name(c);  // as ClothWorld.FlatClothAtRestStaysAtRest
    EXPECT_GE(w.min_height_over_table(), 0.0);
  }
}

TEST(ThinLayers, TowelDroppedOnATowelLiesAThicknessAboveItWithoutPassingThrough_Seed13) {
  // As ClothWorld.TowelDroppedOnATowelStaysOnTopWithoutPassingThrough, with thin layers: the top towel falls 8 cm
  // onto a flat one; where they overlap it lies one thickness (not one 3 cm spacing) above; with and without
  // edge-edge contacts.
  for (bool edge_contacts : {false, true}) {
  cs::ClothOptions o;
  o.layer_thickness_m = kThicknessM;
  o.layer_edge_contacts = edge_contacts;
  cs::ClothWorld w(o);
  w.add_garment(make(Category::kCloth, 13, 0.03));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.03, 0.02, 0.08);
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  w.add_garment(make(Category::kCloth, 14, 0.03), T);
  w.simulate(1.5);
  ASSERT_FALSE(w.has_non_finite());
  clothsense::core::Mesh both = w.garment_mesh(0);
  const clothsense::core::Mesh upper = w.garment_mesh(1);
  const int off = static_cast<int>(both.vertices.size());
  both.vertices.insert(both.vertices.end(), upper.vertices.begin(), upper.vertices.end());
  for (const auto& f : upper.faces) both.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  const auto p = cs::count_self_penetrations(both);
  EXPECT_LE(p.fraction(), 0.01) << p.crossing_edges << " of " << p.edges;
  const auto bottom = w.garment_positions(0), top = w.garment_positions(1);
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& q : bottom) lo = lo.cwiseMin(q.head<2>()), hi = hi.cwiseMax(q.head<2>());
  std::vector<float> dz;
  constexpr float kInsetM = 0.05f;
  double z_bottom = 0;
  for (const auto& q : bottom) z_bottom += q.z();
  z_bottom /= static_cast<double>(bottom.size());
  for (const auto& q : top)
    if (q.x() > lo.x() + kInsetM && q.x() < hi.x() - kInsetM && q.y() > lo.y() + kInsetM && q.y() < hi.y() - kInsetM)
      dz.push_back(static_cast<float>(q.z() - z_bottom));
  ASSERT_FALSE(dz.empty());
  std::sort(dz.begin(), dz.end());
  const double median = dz[dz.size() / 2];
  std::printf("edge contacts %d: top towel above the bottom one: median %.2f mm over %zu particles\n", edge_contacts,
              1e3 * median, dz.size());
  EXPECT_GT(median, 0.5 * kThicknessM);
  EXPECT_LT(median, 3 * kThicknessM);
  }
}

TEST(ThinLayers, FoldHalfTowelLayersLieTwoMillimetresApartOnTheMeshAndInDepth_Seed4) {
  // A 74 cm x 32 cm towel folded in half: the flap beyond the crease lies one thickness above the lower half.
  const cs::Garment towel = make(Category::kCloth, 4, 0.02);
  ASSERT_GT(towel.width_m, 0.7);
  const cs::Scene fold = cs::fold_half_scene(towel, 4, thin_scene());
  ASSERT_FALSE(fold.world.has_non_finite());
  EXPECT_TRUE(fold.settled);
  const cs::LayerGap gap = cs::fold_layer_gap(fold.world);
  const auto p = cs::count_self_penetrations(fold.world.garment_mesh(0));
  std::printf("fold_half, 2 mm layers: gap median %.2f mm, p95 %.2f mm, min %.2f mm (%d particles), penetration %.4f\n",
              1e3 * gap.median_m, 1e3 * gap.p95_m, 1e3 * gap.min_m, gap.samples, p.fraction());
  ASSERT_GT(gap.samples, 30);
  // The contact keeps a particle a thickness from the triangle planes; measured vertically under it, the gap reads
  // the thickness to float precision (1.98 mm).
  EXPECT_GE(gap.median_m, 0.9 * kThicknessM);
  EXPECT_LE(gap.median_m, 2 * kThicknessM);
  EXPECT_LE(gap.p95_m, 2 * kThicknessM);
  EXPECT_GT(gap.min_m, 0.0);  // no particle of the flap went through the lower half
  EXPECT_LE(p.fraction(), 0.01);
  // In the noiseless Kinect depth (1 mm steps) the double layer reads at most ~6 mm above the single layer.
  const auto [single, twice] = single_and_double_layer_heights(fold.world);
  std::printf("Kinect height (noiseless): single layer %.1f mm, double layer %.1f mm\n", 1e3 * single, 1e3 * twice);
  ASSERT_GE(single, 0.0);
  EXPECT_GT(twice - single, 0.0005);
  EXPECT_LE(twice - single, 0.006);
}

TEST(ThinLayers, FoldHalfWithoutThinLayersKeepsTheLayersASpacingApart_Seed4) {
  // The old behaviour the option is against: cloth one particle spacing (2 cm) thick.
  const cs::Garment towel = make(Category::kCloth, 4, 0.02);
  const cs::Scene fold = cs::fold_half_scene(towel, 4, thin_scene(0));
  const cs::LayerGap gap = cs::fold_layer_gap(fold.world);
  std::printf("fold_half, particle-particle: gap median %.2f mm, p95 %.2f mm (%d particles)\n", 1e3 * gap.median_m,
              1e3 * gap.p95_m, gap.samples);
  const auto [single, twice] = single_and_double_layer_heights(fold.world);
  std::printf("Kinect height (noiseless): single layer %.1f mm, double layer %.1f mm\n", 1e3 * single, 1e3 * twice);
  ASSERT_GT(gap.samples, 30);
  EXPECT_GT(gap.median_m, 0.015);
  EXPECT_GT(twice - single, 0.012);
}

TEST(ThinLayers, SameCallsGiveIdenticalPositions_Seed5) {
  const cs::Garment g = make(Category::kShortSleeveShirt, 5, 0.04, kThicknessM);
  const cs::Scene a = cs::drop_scene(g, 5, thin_scene()), b = cs::drop_scene(g, 5, thin_scene());
  EXPECT_EQ(a.world.garment_positions(0), b.world.garment_positions(0));
}
