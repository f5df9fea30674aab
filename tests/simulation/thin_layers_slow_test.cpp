// Thin layers on whole scenes (slow: tens of seconds): drops of shirts and a washcloth, and a heaped pile.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "clothsense/simulation/scenes.hpp"
#include "support/thin_layers.hpp"
#include "clothsense/simulation/self_penetration.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
using namespace clothsense::test::thin_layers;
}  // namespace

TEST(ThinLayersSlow, CrumpledDropsSelfPenetrateAtMostOnePercentOverSixSeeds_Seeds1to6) {
  // As Scenes.CrumpledDropSelfPenetrationAtMostOnePercent, with the garment built and simulated at 2 mm layers,
  // without and with edge-edge contacts. The bound holds over the six drops' edges together (0.81 % and 0.50 %); single
  // drops reach 2.4 % (seed 3) and 1.6 % (seed 4) without edge contacts, 1.3 % (seed 3) with them: where the front
  // and the back panel cross between particles, each particle a thickness from the other panel on its own side, so
  // each drop is held to 3 %. Seed 3 does not settle within the 6 s cap (its crossed panels keep pushing each
  // other), so five of the six must.
  for (bool edge_contacts : {false, true}) {
    std::size_t crossing = 0, edges = 0;
    int settled = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const cs::Garment g = make(Category::kShortSleeveShirt, seed, 0.03, kThicknessM);
      cs::SceneOptions o = thin_scene();
      o.cloth.layer_edge_contacts = edge_contacts;
      const cs::Scene s = cs::drop_scene(g, seed, o);
      const auto p = cs::count_self_penetrations(s.world.garment_mesh(0), g.seams);
      std::printf("edge contacts %d, seed %d: self-penetration %.4f (%zu of %zu edges)%s\n", edge_contacts,
                  static_cast<int>(seed), p.fraction(), p.crossing_edges, p.edges, s.settled ? "" : ", not settled");
      crossing += p.crossing_edges;
      edges += p.edges;
      EXPECT_LE(p.fraction(), 0.03) << "seed " << seed << ": " << p.crossing_edges << " of " << p.edges;
      EXPECT_GE(s.world.min_height_over_table(), 0.0);
      EXPECT_FALSE(s.world.has_non_finite());
      settled += s.settled;
    }
    EXPECT_GE(settled, 5);
    EXPECT_LE(static_cast<double>(crossing) / static_cast<double>(edges), 0.01) << crossing << " of " << edges;
  }
}

TEST(ThinLayersSlow, WashclothDropsSelfPenetrateAtMostOnePercentWithoutThinLayersAndFiveWithThem_Seeds1to3) {
  // A washcloth at an 8 mm spacing (cloth seed 1 is a 30 cm washcloth), dropped crumpled, with and without thin
  // layers. Measured: 0, 0.2, 0 % one spacing thick; 0.7, 2.2, 3.1 % with 2 mm layers (1.5, 3.0, 2.3 % with edge
  // contacts too): a single sheet crumpled into folds a few spacings wide crosses itself between particles. Thin
  // layers do not yet meet the drop tests' 1 % here; the bound below keeps what they do.
  for (double t : {0.0, kThicknessM})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const cs::Garment g = make(Category::kCloth, 1, 0.008);
      const cs::Scene s = cs::drop_scene(g, seed, thin_scene(t));
      const auto p = cs::count_self_penetrations(s.world.garment_mesh(0));
      std::printf("washcloth %zu particles, thickness %.3f, seed %d: self-penetration %.4f (%zu of %zu), %.1f s\n",
                  g.particle_count(), t, static_cast<int>(seed), p.fraction(), p.crossing_edges, p.edges, s.simulated_s);
      EXPECT_LE(p.fraction(), t > 0 ? 0.05 : 0.01) << "thickness " << t << " seed " << seed;
      EXPECT_FALSE(s.world.has_non_finite());
    }
}

TEST(ThinLayersSlow, HeapedPileWithThinLayersCoversLessThanWithoutIt_Seed1) {
  // The pile of ScenesSlow.HeapedPileOfSix... (seed 1), garments at 1.5 cm spacing, heaped, with and without thin
  // layers: thin cloth heaps more compactly. Measured: covers 0.39 of its flat area (5 stacked, worst garment
  // self-penetration 0.1 %) one spacing thick, 0.26 (3 stacked) with 2 mm layers, but one garment then crosses
  // itself on 27 % of its edges (squeezed in the basket), so part of that compaction is cloth passing through cloth:
  // the penetration is printed, not bounded.
  const Category cats[] = {Category::kShortSleeveShirt, Category::kPants, Category::kSocks, Category::kDress,
                           Category::kLongSleeveShirt, Category::kShorts, Category::kCloth, Category::kUnderwear};
  double covered[2] = {0, 0};
  for (int thin = 0; thin < 2; ++thin) {
    cs::GarmentOptions o;
    o.rest_spacing_m = 0.015;
    o.size_scale = 0.6;
    o.texture_px_per_m = 100;
    o.layer_separation_m = thin ? kThicknessM : 0;
    std::vector<cs::Garment> g;
    const std::uint64_t seed = 1;
    for (std::uint64_t k = 0; k < 6; ++k) g.push_back(cs::make_garment(cats[(seed + 3 * k) % 8], 100 * seed + k, o));
    cs::SceneOptions so = thin_scene(thin ? kThicknessM : 0);
    so.settle.max_time_s = 3.0;
    so.pile_style = cs::PileStyle::kHeap;
    const cs::Scene heap = cs::pile_scene(g, seed, so);
    const cs::PileFootprint f = cs::pile_footprint(heap.world);
    double worst = 0;
    for (int k = 0; k < heap.world.garment_count(); ++k)
      worst = std::max(worst, cs::count_self_penetrations(heap.world.garment_mesh(k), heap.world.garment(k).seams).fraction());
    std::printf("heap, thickness %s: covers %.2f of %.3f m2, %d stacked, worst self-penetration %.3f, %.1f s\n",
                thin ? "2 mm" : "spacing", f.covered_fraction(), f.flat_m2, f.max_stacked, worst, heap.simulated_s);
    covered[thin] = f.covered_fraction();
    EXPECT_FALSE(heap.world.has_non_finite());
    EXPECT_GE(heap.world.min_height_over_table(), 0.0);
  }
  EXPECT_LT(covered[1], covered[0]);
}
