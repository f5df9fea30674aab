// Scenes, pull and SimRobot: outcomes that follow from physics and construction.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/self_penetration.hpp"
#include "clothsense/simulation/sim_robot.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
cs::Garment coarse(Category c, std::uint64_t seed, double h = 0.04) {
  cs::GarmentOptions o;
  o.rest_spacing_m = h;
  o.texture_px_per_m = 200;
  return cs::make_garment(c, seed, o);
}

/// Fraction of vertical rays through the garment's footprint (on a 1 cm grid) that cross at least
/// `layers` triangles.
double layered_fraction(const clothsense::core::Mesh& m, int layers) {
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  for (const auto& v : m.vertices) {
    x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x()), y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
  }
  int hit = 0, multi = 0;
  for (float x = x0; x <= x1; x += 0.01f)
    for (float y = y0; y <= y1; y += 0.01f) {
      int count = 0;
      for (const auto& f : m.faces) {
        const Eigen::Vector2f a = m.vertices[f[0]].head<2>(), b = m.vertices[f[1]].head<2>(), c = m.vertices[f[2]].head<2>();
        const Eigen::Vector2f p(x, y);
        auto cross = [](const Eigen::Vector2f& u, const Eigen::Vector2f& v) { return u.x() * v.y() - u.y() * v.x(); };
        const float d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
        const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
        if (!(neg && pos)) ++count;
      }
      if (count > 0) ++hit;
      if (count >= layers) ++multi;
    }
  return hit ? static_cast<double>(multi) / hit : 0.0;
}
}  // namespace

TEST(Scenes, CrumpledDropSelfPenetrationAtMostOnePercent_Seeds1to3) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const cs::Garment g = coarse(Category::kShortSleeveShirt, seed, 0.03);
    const cs::Scene s = cs::drop_scene(g, seed);
    const auto p = cs::count_self_penetrations(s.world.garment_mesh(0), g.seams);
    EXPECT_LE(p.fraction(), 0.01) << "seed " << seed << ": " << p.crossing_edges << " of " << p.edges;
    EXPECT_GE(s.world.min_height_over_table(), 0.0);
    EXPECT_FALSE(s.world.has_non_finite());
    EXPECT_TRUE(s.settled);
  }
}

TEST(Scenes, NoParticleBelowTableAfterAnyScene_Seed4) {
  const cs::Garment g = coarse(Category::kPants, 4);
  cs::SceneOptions o;
  o.settle.max_time_s = 2.0;
  for (const cs::Scene& s : {cs::flat_scene(g, 4, o), cs::place_scene(g, 4, o), cs::fold_over_edge_scene(g, 4, o),
                             cs::pile_scene({g, coarse(Category::kShortSleeveShirt, 5), coarse(Category::kSocks, 6)}, 4, o)}) {
    EXPECT_GE(s.world.min_height_over_table(), 0.0) << s.name;
    EXPECT_FALSE(s.world.has_non_finite()) << s.name;
  }
}

TEST(Scenes, DropOntoTableKeepsAFirstDropOnTheTableAndRetakesOneThatFellOff_Seed7) {
  const cs::Garment g = coarse(Category::kDress, 7);
  cs::SceneOptions o;
  o.settle.max_time_s = 1.5;
  // A drop in the middle of the default table stays on it: the first drop is kept as it is.
  const cs::Scene kept = cs::drop_onto_table_scene(g, 7, o);
  EXPECT_GE(cs::share_on_table(kept.world, 0), 0.5);
  EXPECT_EQ(kept.parameters.count("drop_attempt"), 0u);
  EXPECT_EQ(kept.world.garment_positions(0), cs::drop_scene(g, 7, o).world.garment_positions(0));
  // On a table of 10 cm × 10 cm no drop of a dress stays on: every attempt is made, and the last is kept.
  o.table.x_min = o.table.y_min = -0.05;
  o.table.x_max = o.table.y_max = 0.05;
  const cs::Scene off = cs::drop_onto_table_scene(g, 7, o);
  EXPECT_LT(cs::share_on_table(off.world, 0), 0.5);
  EXPECT_EQ(off.parameters.at("drop_attempt"), 7.0);
  // The share itself, by construction: laid flat over the table, then moved 3 m aside onto the floor.
  cs::ClothWorld world;
  world.add_garment(coarse(Category::kShortSleeveShirt, 3));
  world.simulate(0.05);
  EXPECT_DOUBLE_EQ(cs::share_on_table(world, 0), 1.0);
  auto x = world.garment_positions(0);
  for (auto& q : x) q.x() += 3.0f;
  world.set_garment_positions(0, x);
  EXPECT_DOUBLE_EQ(cs::share_on_table(world, 0), 0.0);
}

TEST(Scenes, DropIsDeterministic_Seed7) {
  const cs::Garment g = coarse(Category::kDress, 7);
  const auto a = cs::drop_scene(g, 7).world.garment_positions(0);
  const auto b = cs::drop_scene(g, 7).world.garment_positions(0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]);
  const auto c = cs::drop_scene(g, 8).world.garment_positions(0);
  EXPECT_NE(a, c);
}

TEST(Scenes, HangSettlesWithGraspedParticleHighest_Seed8) {
  for (Category c : {Category::kShortSleeveShirt, Category::kSocks}) {
    const cs::Garment g = coarse(c, 8);
    const cs::HangResult h = cs::hang_scene(g, 8);
    for (const cs::Scene* s : {&h.first, &h.rotated}) {
      const auto pos = s->world.garment_positions(0);
      float top = -1e9f;
      for (const auto& p : pos) top = std::max(top, p.z());
      EXPECT_NEAR(pos[static_cast<std::size_t>(h.grasp_particle)].z(), top, 0.03) << s->name;  // within a layer of the top
      float lowest = 1e9f;
      for (const auto& p : pos) lowest = std::min(lowest, p.z());
      EXPECT_GT(lowest, -s->world.table().height_m + 0.01) << "hangs clear of the floor";
    }
    EXPECT_TRUE(h.first.settled);
  }
}

TEST(Scenes, HangRotatedViewIsTurnedAQuarterAboutTheGripper_Seed2) {
  // [Diss §3.3.1]: the second image is taken after a 90° turn about the vertical axis. The rotated
  // pose must be (close to) the first pose turned by 90° about the gripper, not the first pose again.
  const cs::Garment g = coarse(Category::kShorts, 2);
  const cs::HangResult h = cs::hang_scene(g, 2);
  const auto a = h.first.world.garment_positions(0), b = h.rotated.world.garment_positions(0);
  const Eigen::Vector3f pivot = h.grasp_point_m.cast<float>();
  const Eigen::Matrix3f Rz = Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  double turned = 0, unturned = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Vector3f q = pivot + Rz * (a[k] - pivot);
    turned += (b[k] - q).head<2>().norm();
    unturned += (b[k] - a[k]).head<2>().norm();
  }
  EXPECT_LT(turned, 0.5 * unturned) << "mean horizontal offsets: turned " << turned / a.size() << " m, unturned "
                                    << unturned / a.size() << " m";
}

TEST(Scenes, FoldOverEdgeYieldsTwoOverlappingLayers_Seed9) {
  const cs::Garment g = coarse(Category::kCloth, 9, 0.03);  // a towel is one layer, so two layers = folded
  const cs::Scene flat = cs::flat_scene(g, 9);
  const cs::Scene fold = cs::fold_over_edge_scene(g, 9);
  EXPECT_LT(layered_fraction(flat.world.garment_mesh(0), 2), 0.05);
  EXPECT_GT(layered_fraction(fold.world.garment_mesh(0), 2), 0.25);
}

/// A towel of at least 60 x 40 cm at a 2 cm spacing (the unfolding experiment's): the first cloth of the seeds from
/// `seed` on that large (a fold of a smaller, coarser cloth springs open under the skip-one bending constraints).
cs::Garment towel_from(std::uint64_t seed) {
  for (;; ++seed) {
    cs::Garment g = coarse(Category::kCloth, seed, 0.02);
    if (std::max(g.width_m, g.height_m) >= 0.6 && std::min(g.width_m, g.height_m) >= 0.4) return g;
  }
}

TEST(Scenes, FoldTwiceCoversAtMostTwoThirdsInTwoLayersAndIsReproducible_Seed13) {
  const cs::Garment g = towel_from(13);  // one layer: two layers = folded
  const cs::Scene fold = cs::fold_twice_scene(g, 13);
  const double flat_cov = cs::pile_footprint(cs::flat_scene(g, 13).world).covered_m2;
  // Two folds near the middles leave about a quarter to a half of the flat footprint (the creases take some back).
  EXPECT_LT(cs::pile_footprint(fold.world).covered_m2, 0.67 * flat_cov);
  EXPECT_GT(layered_fraction(fold.world.garment_mesh(0), 2), 0.5);
  EXPECT_GE(fold.world.min_height_over_table(), 0.0);
  EXPECT_FALSE(fold.world.has_non_finite());
  EXPECT_EQ(cs::fold_twice_scene(g, 13).world.garment_positions(0), fold.world.garment_positions(0));
  EXPECT_NE(cs::fold_twice_scene(g, 14).world.garment_positions(0), fold.world.garment_positions(0));
}

TEST(Scenes, CrumpleGathersTheClothAndTheSameSeedGivesTheSameBytes_Seed15) {
  const cs::Garment g = towel_from(15);
  const double flat_cov = cs::pile_footprint(cs::flat_scene(g, 15).world).covered_m2;
  const cs::Scene a = cs::crumple_scene(g, 15);
  // Gathered: at most 3/4 of the flat footprint covered, much of it under two layers or more.
  const double cov = cs::pile_footprint(a.world).covered_m2;
  EXPECT_LT(cov, 0.75 * flat_cov) << cov << " of " << flat_cov << " m2";
  EXPECT_GT(layered_fraction(a.world.garment_mesh(0), 2), 0.3);
  EXPECT_FALSE(a.world.has_non_finite());
  EXPECT_GE(a.world.min_height_over_table(), 0.0);
  const cs::Scene b = cs::crumple_scene(g, 15);
  EXPECT_EQ(a.world.garment_positions(0), b.world.garment_positions(0));
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_NE(cs::crumple_scene(g, 16).world.garment_positions(0), a.world.garment_positions(0));
}

TEST(Scenes, HoldRecordsKeyframesWithTwoHandsAndARegrasp_Seed10) {
  const cs::Garment g = coarse(Category::kShortSleeveShirt, 10);
  cs::HoldOptions ho;
  ho.phase_s = 0.6;
  ho.keyframe_dt_s = 0.1;
  const cs::HoldResult r = cs::hold_scene(g, 10, {}, ho);
  ASSERT_GE(r.keyframes.size(), 25u);
  bool saw_release = false;
  for (const auto& k : r.keyframes) {
    ASSERT_EQ(k.positions.size(), g.particle_count());
    if (!k.hands[1].holding) saw_release = true;
    EXPECT_TRUE(k.hands[0].holding);
    if (k.hands[0].holding) {
      const Eigen::Vector3d held = k.positions[static_cast<std::size_t>(r.corner_particles[0])].cast<double>();
      EXPECT_LT((held - k.hands[0].T_world_hand.translation()).norm(), 0.02) << k.phase;
    }
  }
  EXPECT_TRUE(saw_release);
  EXPECT_TRUE(r.keyframes.back().hands[1].holding);
  EXPECT_FALSE(r.scene.world.has_non_finite());
}

TEST(Scenes, PullMovesTheClothAlongTheDirection_Seed11) {
  cs::Scene s = cs::flat_scene(coarse(Category::kCloth, 11), 11);
  auto pos = s.world.garment_positions(0);
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (const auto& p : pos) c0 += p.cast<double>();
  c0 /= static_cast<double>(pos.size());
  // Pull a corner outward, away from the centroid: the whole towel follows.
  const Eigen::Vector2d out = (pos[0].cast<double>() - c0).head<2>().normalized();
  const cs::PullResult r = cs::pull(s.world, pos[0].cast<double>(), out, 0.15, 0.1);
  ASSERT_TRUE(r.grasped);
  pos = s.world.garment_positions(0);
  Eigen::Vector3d c1 = Eigen::Vector3d::Zero();
  for (const auto& p : pos) c1 += p.cast<double>();
  c1 /= static_cast<double>(pos.size());
  EXPECT_GT((c1 - c0).head<2>().dot(out), 0.02);
  // A pull whose grasp point is above the cloth grasps nothing and moves nothing.
  const cs::PullResult miss = cs::pull(s.world, Eigen::Vector3d(c1.x(), c1.y(), 0.08), Eigen::Vector2d(0, 1), 0.2, 0.1);
  EXPECT_FALSE(miss.grasped);
}

TEST(SimRobot, GraspLiftRotateReleaseThroughTheRobotInterface_Seed12) {
  cs::Scene s = cs::flat_scene(coarse(Category::kShortSleeveShirt, 12), 12);
  cs::SimRobot robot(s.world);
  clothsense::core::Robot& r = robot;
  EXPECT_FALSE(r.grasp(Eigen::Vector3d(0, 0, 0.2)));  // above the cloth
  EXPECT_FALSE(r.holding());
  const auto pos = s.world.garment_positions(0);
  ASSERT_TRUE(r.grasp(pos[pos.size() / 2].cast<double>()));
  EXPECT_TRUE(r.holding());
  r.lift(0.8);
  r.rotate_held(M_PI / 2);
  float top = 0;
  for (const auto& p : s.world.garment_positions(0)) top = std::max(top, p.z());
  EXPECT_NEAR(top, 0.8, 0.03);
  r.move_to(Eigen::Vector3d(0.1, 0.1, 0.3));
  r.release();
  EXPECT_FALSE(r.holding());
  EXPECT_GE(s.world.min_height_over_table(), 0.0);
  r.home();
  EXPECT_EQ(robot.gripper_position(), cs::SimRobotOptions{}.home_m);
}

TEST(Scenes, PileFootprintOfFlatGarmentsSideBySideIsTheirFlatAreaAndOfAStackTheirCount) {
  cs::GarmentOptions o;
  o.rest_spacing_m = 0.04;
  o.texture_px_per_m = 100;
  const cs::Garment towel = cs::make_garment(Category::kCloth, 3, o);
  cs::ClothWorld apart, stacked;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 3; ++k) {
    T.translation() = Eigen::Vector3d(k * (towel.width_m + 0.1), 0, 0.01);
    apart.add_garment(towel, T);
    T.translation() = Eigen::Vector3d(0, 0, 0.01 + 0.05 * k);
    stacked.add_garment(towel, T);
  }
  const cs::PileFootprint a = cs::pile_footprint(apart), s = cs::pile_footprint(stacked);
  EXPECT_NEAR(a.covered_fraction(), 1.0, 1e-9);
  EXPECT_EQ(a.max_stacked, 1);
  double area = 0;  // the towel's own area: one layer, its triangles laid flat
  for (const auto& f : towel.faces) {
    const Eigen::Vector3f u = towel.rest_positions[f[1]] - towel.rest_positions[f[0]];
    const Eigen::Vector3f v = towel.rest_positions[f[2]] - towel.rest_positions[f[0]];
    area += 0.5 * std::abs(u.x() * v.y() - u.y() * v.x());
  }
  EXPECT_NEAR(a.flat_m2, 3 * area, 0.1 * a.flat_m2);
  EXPECT_NEAR(s.covered_fraction(), 1.0 / 3, 1e-9);
  EXPECT_EQ(s.max_stacked, 3);
}

