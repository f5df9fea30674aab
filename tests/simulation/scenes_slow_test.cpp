// Heaped piles at a fine particle spacing (slow: tens of seconds).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/self_penetration.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
/// Six garments of seeded categories at the isolation experiment's size (0.6 of adult size), 1.5 cm spacing: cloth
/// one spacing thick, so thin enough to heap.
std::vector<cs::Garment> six_garments(std::uint64_t seed) {
  const Category cats[] = {Category::kShortSleeveShirt, Category::kPants, Category::kSocks, Category::kDress,
                           Category::kLongSleeveShirt, Category::kShorts, Category::kCloth, Category::kUnderwear};
  cs::GarmentOptions o;
  o.rest_spacing_m = 0.015;
  o.size_scale = 0.6;
  o.texture_px_per_m = 100;
  std::vector<cs::Garment> g;
  for (std::uint64_t k = 0; k < 6; ++k) g.push_back(cs::make_garment(cats[(seed + 3 * k) % 8], 100 * seed + k, o));
  return g;
}
}  // namespace

TEST(ScenesSlow, HeapedPileOfSixCoversAtMostHalfItsFlatAreaAndStacksThree_Seeds1to3) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    cs::SceneOptions o;
    o.settle.max_time_s = 3.0;
    o.pile_style = cs::PileStyle::kHeap;
    const cs::Scene heap = cs::pile_scene(six_garments(seed), seed, o);
    const cs::PileFootprint h = cs::pile_footprint(heap.world);
    double worst = 0;
    for (int g = 0; g < heap.world.garment_count(); ++g)
      worst = std::max(worst, cs::count_self_penetrations(heap.world.garment_mesh(g), heap.world.garment(g).seams)
                                  .fraction());
    std::printf("seed %d: covers %.2f of %.3f m2, %d stacked, worst self-penetration %.3f\n", static_cast<int>(seed),
                h.covered_fraction(), h.flat_m2, h.max_stacked, worst);
    EXPECT_LE(h.covered_fraction(), 0.5) << "seed " << seed;
    EXPECT_GE(h.max_stacked, 3) << "seed " << seed;
    EXPECT_GE(heap.world.min_height_over_table(), 0.0) << "seed " << seed;
    EXPECT_FALSE(heap.world.has_non_finite()) << "seed " << seed;
    EXPECT_FALSE(heap.world.basket().has_value()) << "seed " << seed;
    EXPECT_LE(worst, 0.03) << "seed " << seed;
  }
}
