// Physical invariants of the cloth world (not appearances).

#include <gtest/gtest.h>

#include <set>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/self_penetration.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
constexpr double kCoarseSpacingM = 0.04;  // few hundred particles: fast tests, same physics

cs::Garment coarse(Category c, std::uint64_t seed, double h = kCoarseSpacingM) {
  cs::GarmentOptions o;
  o.rest_spacing_m = h;
  o.texture_px_per_m = 200;
  return cs::make_garment(c, seed, o);
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3f>& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& q : p) c += q.cast<double>();
  return c / static_cast<double>(p.size());
}
}  // namespace

TEST(ClothWorld, FreeFallMatchesHalfGTSquared_Seed1) {
  cs::ClothOptions o;
  o.damping_per_s = 0;
  cs::ClothWorld w(o);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Beside the table, falling from 0.6 m through z = 0 (positions are floats: their rounding near
  // z = 0 is 4x smaller than at 3 m).
  T.translation() = Eigen::Vector3d(w.table().x_max + 1.0, 0, 0.6);
  w.add_garment(coarse(Category::kCloth, 1), T);
  const double z0 = centroid(w.garment_positions(0)).z();
  const double t = 0.5;
  w.simulate(t);
  const double fallen = z0 - centroid(w.garment_positions(0)).z();
  // Symplectic Euler with substep h runs ahead of the exact g t²/2 by g t h / 2 ≈ 2.6 mm here,
  // plus float rounding of the per-substep displacements.
  constexpr double kTolM = 0.006;
  EXPECT_NEAR(fallen, 0.5 * o.gravity_m_s2 * t * t, kTolM);
  EXPECT_NEAR(w.time_s(), t, 1e-9);
}

TEST(ClothWorld, FlatClothAtRestStaysAtRest_Seed2) {
  for (Category c : {Category::kCloth, Category::kShortSleeveShirt, Category::kPants}) {
    cs::ClothWorld w;
    w.add_garment(coarse(c, 2));
    const auto before = w.garment_positions(0);
    w.simulate(1.0);
    const auto after = w.garment_positions(0);
    double max_move = 0;
    for (std::size_t k = 0; k < before.size(); ++k) max_move = std::max(max_move, static_cast<double>((after[k] - before[k]).norm()));
    constexpr double kRestTolM = 0.002;  // the canonical pose is a rest state: only sag into the table offset
    EXPECT_LT(max_move, kRestTolM) << clothsense::core::category_name(c);
    EXPECT_GE(w.min_height_over_table(), 0.0);
  }
}

TEST(ClothWorld, NoNaNAndNoEnergyBlowUpOverTenSeconds_Seed3) {
  cs::ClothWorld w;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1, 0.0, 0.4);
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  w.add_garment(coarse(Category::kShortSleeveShirt, 3), T);
  const double e0 = w.total_energy();
  double e_max = e0;
  for (int k = 0; k < 20; ++k) {
    w.simulate(0.5);
    ASSERT_FALSE(w.has_non_finite()) << "at t = " << w.time_s();
    e_max = std::max(e_max, w.total_energy());
  }
  // Gravity only takes energy out of a dropped garment; damping and contacts dissipate.
  constexpr double kEnergyTolJ = 1e-3;
  EXPECT_LE(e_max, e0 + kEnergyTolJ);
  EXPECT_LT(w.kinetic_energy_per_particle(), 1e-6);
  EXPECT_GE(w.min_height_over_table(), 0.0);
}

TEST(ClothWorld, GripperClosedFiveCentimetresAboveClothGraspsNothing_Seed4) {
  cs::ClothWorld w;
  w.add_garment(coarse(Category::kCloth, 4));
  w.simulate(0.2);
  double top = 0;
  for (const auto& p : w.garment_positions(0)) top = std::max(top, static_cast<double>(p.z()));
  EXPECT_FALSE(w.grasp(Eigen::Vector3d(0, 0, top + 0.05), 0.02).has_value());
  const auto id = w.grasp(Eigen::Vector3d(0, 0, top), 0.03);
  ASSERT_TRUE(id.has_value());
  EXPECT_GT(w.grasp_size(*id), 0);
  w.move_grasp(*id, Eigen::Vector3d(0, 0, top + 0.3), 0.5);
  double lifted = 0;
  for (const auto& p : w.garment_positions(0)) lifted = std::max(lifted, static_cast<double>(p.z()));
  EXPECT_NEAR(lifted, top + 0.3, 0.03);
  w.release(*id);
  EXPECT_FALSE(w.grasp_active(*id));
}

// Two cloths laid one 8 mm above the other (no simulation: the positions are the placements): a gripper sphere of
// 11 mm at the top cloth reaches both; with a pinch depth of 4 mm it holds the top cloth's particles only.
TEST(ClothWorld, APinchingGripperHoldsTheTopLayerOnly_Seed6) {
  auto stacked = [] {
    cs::ClothWorld w;
    w.add_garment(coarse(Category::kCloth, 6));
    Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
    up.translation() = Eigen::Vector3d(0, 0, 0.008);
    w.add_garment(coarse(Category::kCloth, 6), up);
    return w;
  };
  cs::ClothWorld w = stacked();
  const auto top_cloth = w.garment_positions(1);
  const Eigen::Vector3d at = top_cloth[top_cloth.size() / 2].cast<double>();
  auto garments_held = [](const cs::ClothWorld& world, cs::GraspId id) {
    std::set<int> g;
    for (const auto& [garment, particle] : world.grasped_particles(id)) g.insert(garment);
    return g;
  };
  const auto sphere = w.grasp(at, 0.011);
  ASSERT_TRUE(sphere.has_value());
  EXPECT_EQ(garments_held(w, *sphere), (std::set<int>{0, 1}));
  cs::ClothWorld v = stacked();
  const auto pinch = v.grasp(at, 0.011, 0.004);
  ASSERT_TRUE(pinch.has_value());
  EXPECT_EQ(garments_held(v, *pinch), (std::set<int>{1}));
  EXPECT_THROW(v.grasp(at, 0.011, -1.0), clothsense::Error);
}

TEST(ClothWorld, SameCallsGiveIdenticalPositions_Seed5) {
  auto run = [] {
    cs::ClothWorld w;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 0.3);
    T.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    w.add_garment(coarse(Category::kPants, 5), T);
    w.simulate(1.0);
    return w.garment_positions(0);
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "particle " << k;
}

TEST(ClothWorld, ClothSlidesOverTableEdgeAndHangsDown_Seed6) {
  cs::ClothWorld w;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(w.table().x_max, 0, 0.05);  // half the towel beyond the edge
  w.add_garment(coarse(Category::kCloth, 6), T);
  w.simulate(1.5);
  double lowest = 0;
  for (const auto& p : w.garment_positions(0)) {
    lowest = std::min(lowest, static_cast<double>(p.z()));
    if (p.z() < -0.01) {
      EXPECT_GT(p.x(), w.table().x_max - 1e-3);  // only beyond the edge can hang below the top
    }
  }
  EXPECT_LT(lowest, -0.05);
  EXPECT_GE(w.min_height_over_table(), 0.0);
}

TEST(ClothWorld, TowelDroppedOnATowelStaysOnTopWithoutPassingThrough_Seed13) {
  // Garment-garment contact through the pair lists: the top towel falls 8 cm onto a flat one.
  cs::ClothWorld w;
  w.add_garment(coarse(Category::kCloth, 13, 0.03));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.03, 0.02, 0.08);
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  w.add_garment(coarse(Category::kCloth, 14, 0.03), T);
  w.simulate(1.5);
  ASSERT_FALSE(w.has_non_finite());
  const auto bottom = w.garment_positions(0), top = w.garment_positions(1);
  // Both towels as one mesh: a crossing edge is one towel passing through the other (or itself).
  clothsense::core::Mesh both = w.garment_mesh(0);
  const clothsense::core::Mesh upper = w.garment_mesh(1);
  const int off = static_cast<int>(both.vertices.size());
  both.vertices.insert(both.vertices.end(), upper.vertices.begin(), upper.vertices.end());
  for (const auto& f : upper.faces) both.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  const auto p = cs::count_self_penetrations(both);
  constexpr double kMaxPenetratingFraction = 0.01;  // the drop tests' bound
  EXPECT_LE(p.fraction(), kMaxPenetratingFraction) << p.crossing_edges << " of " << p.edges;
  // Where the towels overlap, the top one lies a layer above the bottom one.
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& q : bottom) lo = lo.cwiseMin(q.head<2>()), hi = hi.cwiseMax(q.head<2>());
  double z_top = 0, z_bottom = 0;
  int n_top = 0;
  constexpr float kInsetM = 0.05f;  // away from the bottom towel's border
  for (const auto& q : top)
    if (q.x() > lo.x() + kInsetM && q.x() < hi.x() - kInsetM && q.y() > lo.y() + kInsetM && q.y() < hi.y() - kInsetM) {
      z_top += q.z();
      ++n_top;
    }
  for (const auto& q : bottom) z_bottom += q.z();
  ASSERT_GT(n_top, 0);
  EXPECT_GT(z_top / n_top - z_bottom / static_cast<double>(bottom.size()), 0.5 * w.collision_distance());
}

TEST(ClothWorld, ASettlesOwnDampingEndsTheSwingSoonerAtTheSameRestPose_Seed8) {
  // A towel held at one corner beside the table, let go flat: it swings down and comes to rest hanging along its
  // diagonal. Settled at the cloth's own damping (2/s) and at 6/s: the same pose at rest, sooner at 6/s, and the
  // world's damping is its own again after the settle.
  const cs::Garment g = coarse(Category::kCloth, 8);
  auto hang = [&](double damping_per_s, cs::SettleResult& r) {
    cs::ClothWorld w;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(w.table().x_max + 0.6, 0, 1.2);
    const int gi = w.add_garment(g, T);
    int corner = 0;
    for (std::size_t k = 0; k < g.particle_count(); ++k)
      if (g.rest_positions[k].x() + g.rest_positions[k].y() <
          g.rest_positions[static_cast<std::size_t>(corner)].x() + g.rest_positions[static_cast<std::size_t>(corner)].y())
        corner = static_cast<int>(k);
    w.grasp_particles(gi, {corner}, (T * g.rest_positions[static_cast<std::size_t>(corner)].cast<double>()));
    w.simulate(0.5);
    cs::SettleOptions s;
    s.damping_per_s = damping_per_s;
    r = w.settle(s);
    EXPECT_DOUBLE_EQ(w.options().damping_per_s, cs::ClothOptions().damping_per_s);
    return w.garment_positions(0);
  };
  cs::SettleResult own, damped;
  const auto a = hang(-1, own), b = hang(6.0, damped);
  ASSERT_TRUE(own.settled);
  ASSERT_TRUE(damped.settled);
  EXPECT_LT(damped.simulated_s, 0.7 * own.simulated_s);
  EXPECT_LT((centroid(a) - centroid(b)).norm(), 0.02) << "centroids at rest [m]";
  float lowest_a = 1e9f, lowest_b = 1e9f;
  for (const auto& q : a) lowest_a = std::min(lowest_a, q.z());
  for (const auto& q : b) lowest_b = std::min(lowest_b, q.z());
  EXPECT_NEAR(lowest_a, lowest_b, 0.02);
}

TEST(ClothWorld, MeshHasUnitNormalsAndUvsPerParticle_Seed7) {
  cs::ClothWorld w;
  w.add_garment(coarse(Category::kJacket, 7));
  const clothsense::core::Mesh m = w.garment_mesh(0);
  EXPECT_NO_THROW(m.validate("garment mesh"));
  ASSERT_EQ(m.normals.size(), m.vertices.size());
  ASSERT_EQ(m.uvs.size(), m.vertices.size());
  for (const auto& n : m.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
  EXPECT_EQ(w.garment_texture(0).type(), CV_8UC3);
}

TEST(ClothWorld, InvalidInputThrows) {
  cs::ClothOptions o;
  o.substeps = 0;
  EXPECT_THROW(cs::ClothWorld{o}, clothsense::Error);
  cs::ClothWorld w;
  EXPECT_THROW(w.garment(0), clothsense::Error);
  cs::Garment g = coarse(Category::kSocks, 1);
  EXPECT_THROW(w.add_garment(g, std::vector<Eigen::Vector3f>(3)), clothsense::Error);
}

TEST(SelfPenetration, CountsCrossingEdgeAndNotAFlatSheet) {
  clothsense::core::Mesh m;
  // Triangle in z = 0 and a separate edge (as a degenerate-free triangle) piercing it.
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2f, 0.2f, -0.5f}, {0.2f, 0.2f, 0.5f}, {2, 2, 0.5f}};
  m.faces = {{0, 1, 2}, {3, 4, 5}};
  const auto p = cs::count_self_penetrations(m);
  EXPECT_EQ(p.edges, 6u);
  EXPECT_EQ(p.crossing_edges, 2u);  // edge 3-4 pierces the first triangle, edge 1-2 the second
  const cs::Garment g = coarse(Category::kCloth, 1);
  clothsense::core::Mesh flat;
  flat.vertices = g.rest_positions;
  flat.faces = g.faces;
  EXPECT_EQ(cs::count_self_penetrations(flat).crossing_edges, 0u);
}
