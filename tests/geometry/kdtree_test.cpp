#include "clothsense/geometry/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::geometry {
namespace {

std::vector<Eigen::Vector3f> random_points(std::uint64_t seed, int n) {
  core::Rng rng(seed);
  std::vector<Eigen::Vector3f> p(static_cast<std::size_t>(n));
  for (auto& q : p) q = Eigen::Vector3f(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 0.2));
  return p;
}

// Brute-force oracle: indices sorted by (squared distance, index).
std::vector<std::uint32_t> brute_sorted(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& q) {
  std::vector<std::uint32_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::sort(idx.begin(), idx.end(), [&](std::uint32_t a, std::uint32_t b) {
    const float da = (pts[a] - q).squaredNorm(), db = (pts[b] - q).squaredNorm();
    return da < db || (da == db && a < b);
  });
  return idx;
}

TEST(KdTree3, KnnMatchesBruteForceSeed7) {
  const auto pts = random_points(7, 2000);
  const KdTree3 tree(pts);
  core::Rng rng(70);
  Neighbours nb;
  for (int t = 0; t < 50; ++t) {
    const Eigen::Vector3f q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 0.2));
    ASSERT_EQ(tree.knn(q, 12, nb), 12u);
    const auto oracle = brute_sorted(pts, q);
    for (std::size_t i = 0; i < 12; ++i) {
      EXPECT_FLOAT_EQ(nb.squared_distances_m2[i], (pts[oracle[i]] - q).squaredNorm());
    }
  }
}

TEST(KdTree3, RadiusMatchesBruteForceSeed8) {
  const auto pts = random_points(8, 3000);
  const KdTree3 tree(pts);
  core::Rng rng(80);
  Neighbours nb;
  for (int t = 0; t < 50; ++t) {
    const Eigen::Vector3f q = pts[static_cast<std::size_t>(rng.uniform_int(0, 2999))];
    const float r = 0.08f;
    tree.radius(q, r, nb);
    std::vector<std::uint32_t> expect;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
      if ((pts[i] - q).squaredNorm() < r * r) expect.push_back(i);
    }
    std::vector<std::uint32_t> got = nb.indices;
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expect);
    EXPECT_TRUE(std::is_sorted(nb.squared_distances_m2.begin(), nb.squared_distances_m2.end()));
    // The query itself (distance 0) comes first.
    ASSERT_FALSE(nb.indices.empty());
    EXPECT_EQ(nb.squared_distances_m2[0], 0.0f);
    // A cap keeps the nearest ones.
    Neighbours capped;
    tree.radius(q, r, capped, 5);
    ASSERT_EQ(capped.size(), std::min<std::size_t>(5, nb.size()));
    for (std::size_t i = 0; i < capped.size(); ++i) EXPECT_EQ(capped.squared_distances_m2[i], nb.squared_distances_m2[i]);
  }
}

TEST(KdTree3, EmptyAndMovedTreesAnswer) {
  const KdTree3 empty({});
  Neighbours nb;
  EXPECT_EQ(empty.knn(Eigen::Vector3f::Zero(), 3, nb), 0u);
  EXPECT_EQ(empty.radius(Eigen::Vector3f::Zero(), 1.0f, nb), 0u);
  KdTree3 a(random_points(9, 100));
  KdTree3 b(std::move(a));
  EXPECT_EQ(b.knn(Eigen::Vector3f::Zero(), 200, nb), 100u);  // k capped at the point count
}

TEST(KdTree3, NonFinitePointThrows) {
  std::vector<Eigen::Vector3f> p = {Eigen::Vector3f::Zero(), Eigen::Vector3f(NAN, 0, 0)};
  EXPECT_THROW(KdTree3{p}, Error);
}

}  // namespace
}  // namespace clothsense::geometry

namespace clothsense::geometry {
namespace {

TEST(KdTree3, RadiusAppendPacksTheSameNeighboursSeed10) {
  const auto pts = random_points(10, 1000);
  const KdTree3 tree(pts);
  std::vector<std::uint32_t> idx = {77};  // existing content is kept
  std::vector<float> d2 = {1.0f};
  Neighbours nb;
  const std::size_t n1 = tree.radius_append(pts[3], 0.1f, idx, d2);
  tree.radius(pts[3], 0.1f, nb);
  ASSERT_EQ(n1, nb.size());
  ASSERT_EQ(idx.size(), 1 + n1);
  EXPECT_EQ(idx[0], 77u);
  std::vector<std::uint32_t> a(idx.begin() + 1, idx.end()), b = nb.indices;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  for (std::size_t k = 1; k < idx.size(); ++k) EXPECT_FLOAT_EQ(d2[k], (pts[idx[k]] - pts[3]).squaredNorm());
}

}  // namespace
}  // namespace clothsense::geometry
