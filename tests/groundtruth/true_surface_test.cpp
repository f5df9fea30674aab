#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/groundtruth/true_surface.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::groundtruth {
namespace {

// A crumpled grid of 20 x 20 vertices (random heights, a few centimetres apart).
TrueSurface crumpled_grid(std::uint64_t seed) {
  core::Rng rng(seed);
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  const int n = 20;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) v.emplace_back(0.03 * x, 0.03 * y, 1.0 + rng.uniform(-0.02, 0.02));
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int i = y * n + x;
      f.push_back({i, i + 1, i + n});
      f.push_back({i + 1, i + n + 1, i + n});
    }
  return TrueSurface(std::move(v), std::move(f), "test grid");
}

TEST(TrueSurface, NearestPointEqualsTheBruteForceOneSeed71) {
  const TrueSurface s = crumpled_grid(71);
  core::Rng rng(72);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p(rng.uniform(-0.1, 0.7), rng.uniform(-0.1, 0.7), rng.uniform(0.8, 1.2));
    double best = 1e300;
    for (const auto& t : s.f) {
      const Eigen::Vector3d beta = closest_barycentric(p, s.v[t[0]], s.v[t[1]], s.v[t[2]]);
      best = std::min(best, (beta[0] * s.v[t[0]] + beta[1] * s.v[t[1]] + beta[2] * s.v[t[2]] - p).norm());
    }
    const SurfacePoint q = nearest_on_surface(p, s);
    constexpr double kTolM = 1e-9;
    EXPECT_NEAR((q.point - p).norm(), best, kTolM) << "query " << k;
    EXPECT_NEAR(q.beta.sum(), 1.0, 1e-12);
    EXPECT_LT((position(q, s) - q.point).norm(), kTolM);
  }
}

TEST(TrueSurface, RmsOfTheVerticesThemselvesIsZeroAndBadFacesAreRejected) {
  const TrueSurface s = crumpled_grid(73);
  Eigen::Matrix3Xd V(3, static_cast<Eigen::Index>(s.v.size()));
  for (std::size_t i = 0; i < s.v.size(); ++i) V.col(static_cast<Eigen::Index>(i)) = s.v[i];
  EXPECT_LT(surface_rms_m(V, s), 1e-12);
  EXPECT_NEAR(surface_rms_m(V.colwise() + Eigen::Vector3d(0, 0, -0.5), s), 0.5, 0.03);  // ~0.5 m in front
  EXPECT_TRUE(std::isnan(surface_rms_m(Eigen::Matrix3Xd(3, 0), s)));
  EXPECT_THROW(TrueSurface({Eigen::Vector3d::Zero()}, {{0, 1, 2}}, "bad"), Error);
}

}  // namespace
}  // namespace clothsense::groundtruth
