// Garment patterns carry the characteristics their labels claim.

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/simulation/garment.hpp"

namespace cs = clothsense::simulation;
namespace core = clothsense::core;
using core::Category;
using core::Characteristic;

namespace {
cs::Garment make(Category c, std::uint64_t seed) {
  cs::GarmentOptions o;
  o.rest_spacing_m = 0.03;
  o.texture_px_per_m = 150;
  return cs::make_garment(c, seed, o);
}
float neck_point_y(const std::vector<Eigen::Vector2f>& outline, float top) {
  // Lowest outline point on the centre line above the body's middle: the front neck point.
  float y = top;
  for (const auto& p : outline)
    if (std::abs(p.x()) < 1e-4f && p.y() > 0) y = std::min(y, p.y());
  return y;
}
}  // namespace

TEST(Garment, EveryCategoryBuildsAConsistentGarment_Seeds1to6) {
  for (Category c : core::all_categories())
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const cs::Garment g = make(c, seed);
      SCOPED_TRACE(core::category_name(c) + " seed " + std::to_string(seed));
      EXPECT_NO_THROW(g.validate());
      EXPECT_EQ(g.category, c);
      EXPECT_GT(g.particle_count(), 20u);
      // Only applicable characteristics, exactly one colour class.
      EXPECT_EQ((g.characteristics & ~cs::applicable_characteristics(c)).count(), 0u);
      const int colours = core::has(g.characteristics, Characteristic::kDarkColored) +
                          core::has(g.characteristics, Characteristic::kColored) +
                          core::has(g.characteristics, Characteristic::kWhiteColored);
      EXPECT_EQ(colours, 1);
      for (const auto& uv : g.uvs) {
        EXPECT_GE(uv.x(), 0.f);
        EXPECT_LE(uv.x(), 1.f);
      }
      for (std::size_t k = 0; k < g.particle_count(); ++k)
        EXPECT_EQ(g.uvs[k].x() < 0.5f, g.panel[k] == cs::Panel::kFront) << "front UVs in the left half";
      const bool single = c == Category::kCloth;
      EXPECT_EQ(g.seams.empty(), single);
      if (!single) {
        bool has_back = false;
        for (auto p : g.panel) has_back |= p == cs::Panel::kBack;
        EXPECT_TRUE(has_back);
      }
    }
}

TEST(Garment, SameSeedSameGarmentAndTexture_Seed42) {
  const cs::Garment a = make(Category::kJacket, 42), b = make(Category::kJacket, 42), c = make(Category::kJacket, 43);
  EXPECT_EQ(a.rest_positions, b.rest_positions);
  EXPECT_EQ(a.characteristics, b.characteristics);
  EXPECT_EQ(cv::norm(a.texture, b.texture, cv::NORM_INF), 0.0);
  EXPECT_TRUE(a.rest_positions != c.rest_positions || a.characteristics != c.characteristics);
}

TEST(Garment, VNeckOutlineHasItsNeckPointBelowTheShoulderLine_Seeds1to40) {
  int v_count = 0, round_count = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const cs::Garment g = make(Category::kShortSleeveShirt, seed);
    float top = -1e9f;
    for (const auto& p : g.front_outline) top = std::max(top, p.y());
    const float shoulder_y = top - 0.03f;  // shoulder points sit 3 cm below the neck base
    const float depth_below_shoulder = shoulder_y - neck_point_y(g.front_outline, top);
    if (core::has(g.characteristics, Characteristic::kVNeck)) {
      ++v_count;
      EXPECT_GT(depth_below_shoulder, 0.1f) << "seed " << seed;
      EXPECT_FALSE(core::has(g.characteristics, Characteristic::kRoundNeck));
    } else if (core::has(g.characteristics, Characteristic::kRoundNeck)) {
      ++round_count;
      EXPECT_LT(depth_below_shoulder, 0.1f) << "seed " << seed;
    }
    // The back neckline is shallow whatever the front.
    EXPECT_LT(shoulder_y - neck_point_y(g.back_outline, top), 0.01f);
  }
  EXPECT_GT(v_count, 0);
  EXPECT_GT(round_count, 0);
}

TEST(Garment, HemsMatchSleeveAndLegLengths_Seeds1to20) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const cs::Garment ls = make(Category::kLongSleeveShirt, seed), ss = make(Category::kShortSleeveShirt, seed);
    EXPECT_TRUE(core::has(ls.characteristics, Characteristic::kWristHem));
    EXPECT_NE(core::has(ss.characteristics, Characteristic::kBicepHem), core::has(ss.characteristics, Characteristic::kShoulderHem));
    EXPECT_GT(ls.width_m, ss.width_m) << "long sleeves reach further out";
    const cs::Garment pants = make(Category::kPants, seed), shorts = make(Category::kShorts, seed);
    EXPECT_TRUE(core::has(pants.characteristics, Characteristic::kInseam));
    EXPECT_TRUE(core::has(shorts.characteristics, Characteristic::kThighHem));
    EXPECT_NE(core::has(pants.characteristics, Characteristic::kAnkleHem), core::has(pants.characteristics, Characteristic::kShinHem));
    EXPECT_GT(pants.height_m, shorts.height_m);
    if (core::has(pants.characteristics, Characteristic::kAnkleHem)) {
      EXPECT_GT(pants.height_m, 0.85);
    }
    // A sock is not a towel.
    EXPECT_LT(make(Category::kSocks, seed).width_m, 0.4);
  }
}

TEST(Garment, InvalidOptionsThrow) {
  cs::GarmentOptions o;
  o.rest_spacing_m = 0;
  EXPECT_THROW(cs::make_garment(Category::kCloth, 1, o), clothsense::Error);
}
