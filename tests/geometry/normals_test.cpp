#include "clothsense/geometry/normals.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::geometry {
namespace {

// Points on the plane through `origin` with normal `n`, on a jittered grid of `spacing_m`.
std::vector<Eigen::Vector3f> plane_points(const Eigen::Vector3f& origin, const Eigen::Vector3f& n, int side,
                                          float spacing_m, std::uint64_t seed) {
  core::Rng rng(seed);
  const Eigen::Vector3f a = n.unitOrthogonal(), b = n.cross(a).normalized();
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const float u = (i - side / 2 + static_cast<float>(rng.uniform(-0.3, 0.3))) * spacing_m;
      const float v = (j - side / 2 + static_cast<float>(rng.uniform(-0.3, 0.3))) * spacing_m;
      p.push_back(origin + u * a + v * b);
    }
  }
  return p;
}

// Float PCA on a plane a metre away: angles below 1e-3 rad.
constexpr float kNormalTol = 1e-3f;

TEST(Normals, PlaneNormalsAreItsNormalTowardViewpointSeed3) {
  const Eigen::Vector3f n_true = Eigen::Vector3f(0.3f, -0.2f, -1.0f).normalized();  // faces the camera at 0
  const KdTree3 tree(plane_points({0.05f, -0.02f, 1.0f}, n_true, 40, 0.002f, 3));
  for (bool radius : {false, true}) {
    NormalOptions o;
    if (radius) o.radius_m = 0.006;
    const Normals nr = estimate_normals(tree, o);
    ASSERT_EQ(nr.size(), tree.size());
    EXPECT_EQ(nr.valid_count, tree.size());
    for (std::size_t i = 0; i < nr.size(); ++i) {
      ASSERT_TRUE(nr.valid(i));
      EXPECT_GT(nr.normals[i].dot(n_true), 1.0f - kNormalTol) << "point " << i << (radius ? " radius" : " knn");
      EXPECT_LT(nr.curvature[i], 1e-4f);
    }
  }
  // Seen from the other side, the normals flip.
  NormalOptions behind;
  behind.viewpoint_m = Eigen::Vector3f(0, 0, 3);
  const Normals nb = estimate_normals(tree, behind);
  EXPECT_LT(nb.normals[0].dot(n_true), -1.0f + kNormalTol);
}

TEST(Normals, SphereNormalsAreRadialSeed4) {
  core::Rng rng(4);
  const Eigen::Vector3f c(0, 0, 1.0f);
  const float R = 0.1f;
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 4000; ++i) {  // uniform on the cap facing the camera
    Eigen::Vector3f d(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()), static_cast<float>(rng.normal()));
    d.normalize();
    if (d.z() > -0.3f) d.z() = -std::abs(d.z()) - 0.3f;
    p.push_back(c + R * d.normalized());
  }
  const KdTree3 tree(p);
  NormalOptions o;
  o.k = 12;
  const Normals nr = estimate_normals(tree, o);
  double mean_dot = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3f radial = (p[i] - c).normalized();
    // A random sample gives lopsided 12-point patches (~1 cm) on the 10 cm sphere: the PCA normal
    // of the patch tilts from the radial one by at most ~0.1 rad (cos > 0.995), on average far less.
    EXPECT_GT(nr.normals[i].dot(radial), 0.995f) << i;
    mean_dot += nr.normals[i].dot(radial) / static_cast<double>(p.size());
  }
  EXPECT_GT(mean_dot, 0.9995);
}

TEST(Normals, TooFewNeighboursLeaveNaN) {
  const KdTree3 tree({Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0.01f, 0, 1)});
  const Normals nr = estimate_normals(tree);
  EXPECT_EQ(nr.valid_count, 0u);
  EXPECT_FALSE(nr.valid(0));
  EXPECT_FALSE(estimate_normal_at(tree, Eigen::Vector3f(0, 0, 1)).has_value());
}

TEST(Normals, InvalidOptionsThrow) {
  const KdTree3 tree({});
  NormalOptions o;
  o.k = 1;
  EXPECT_THROW(estimate_normals(tree, o), Error);
  o = {};
  o.radius_m = -1;
  EXPECT_THROW(estimate_normals(tree, o), Error);
}

}  // namespace
}  // namespace clothsense::geometry
