#include "clothsense/geometry/plane_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::geometry {
namespace {

constexpr double kAngleToleranceRad = 0.5 * M_PI / 180;  // recovered normal within half a degree
constexpr double kOffsetToleranceM = 0.002;             // recovered offset within 2 mm (noise is +-3 mm)

struct ConstructedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.9, 0.3).normalized();
  double offset = 0.8;
  std::vector<Eigen::Vector3d> points;  // inliers (noisy) then outliers
};

// 1500 points on the plane with uniform noise of +-3 mm along the normal, then 600 uniform outliers in a 2 m box.
ConstructedPlane constructed_plane(std::uint64_t seed) {
  ConstructedPlane c;
  core::Rng rng(seed);
  const Eigen::Vector3d u = c.normal.unitOrthogonal(), v = c.normal.cross(u), foot = -c.offset * c.normal;
  for (int i = 0; i < 1500; ++i)
    c.points.push_back(foot + rng.uniform(-0.5, 0.5) * u + rng.uniform(-0.5, 0.5) * v +
                       rng.uniform(-0.003, 0.003) * c.normal);
  for (int i = 0; i < 600; ++i)
    c.points.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return c;
}

// The angle between two planes' normals (sign ignored) and the difference of their offsets (sign matched).
void expect_near_plane(const Plane& p, const Eigen::Vector3d& normal, double offset) {
  const double s = p.normal.dot(normal) < 0 ? -1 : 1;
  EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
  EXPECT_LT(std::acos(std::min(1.0, s * p.normal.dot(normal))), kAngleToleranceRad);
  EXPECT_NEAR(s * p.offset, offset, kOffsetToleranceM);
}

TEST(PlaneRansac, RecoversAConstructedPlaneAmongOutliersAndNoise) {
  const ConstructedPlane c = constructed_plane(7);
  PlaneRansacOptions o;
  o.inlier_m = 0.01;
  o.iterations = 200;
  o.seed = 3;
  const auto fit = fit_plane_ransac(c.points, o);
  ASSERT_TRUE(fit);
  expect_near_plane(fit->plane, c.normal, c.offset);
  EXPECT_GE(fit->inliers, 1500);   // every inlier (noise 3 mm < 10 mm) ...
  EXPECT_LT(fit->inliers, 1600);   // ... and few of the 600 outliers
  EXPECT_EQ(fit->score, fit->hypothesis_inliers);  // score_stride 1: scored on every point
}

TEST(PlaneRansac, TheSameSeedGivesTheSamePlaneBitForBit) {
  const ConstructedPlane c = constructed_plane(8);
  PlaneRansacOptions o;
  o.seed = 11;
  o.iterations = 50;
  o.refinements = 2;
  const auto a = fit_plane_ransac(c.points, o), b = fit_plane_ransac(c.points, o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->plane.normal, b->plane.normal);
  EXPECT_EQ(a->plane.offset, b->plane.offset);
  EXPECT_EQ(a->inliers, b->inliers);
  o.seed = 12;  // another seed: another draw, the same plane within the tolerance
  const auto d = fit_plane_ransac(c.points, o);
  ASSERT_TRUE(d);
  expect_near_plane(d->plane, c.normal, c.offset);
}

TEST(PlaneRansac, HooksRestrictTheDrawsAndCanRejectEveryHypothesis) {
  const ConstructedPlane c = constructed_plane(9);
  PlaneRansacOptions o;
  PlaneRansacHooks hooks;
  for (int i = 1500; i < 2100; ++i) hooks.candidates.push_back(i);  // only outliers drawn: no good hypothesis
  hooks.accept = [](Plane&) { return false; };
  EXPECT_FALSE(fit_plane_ransac(c.points, o, hooks));
  hooks.accept = [](Plane& p) {  // orient every hypothesis toward +y
    if (p.normal.y() < 0) p.normal = -p.normal, p.offset = -p.offset;
    return true;
  };
  hooks.candidates.clear();
  const auto fit = fit_plane_ransac(c.points, o, hooks);
  ASSERT_TRUE(fit);
  EXPECT_GT(fit->hypothesis.normal.y(), 0);
  EXPECT_GT(fit->plane.normal.y(), 0);  // the refinement keeps the hypothesis's side
  hooks.candidates = {0, 1, 5000};
  EXPECT_THROW(fit_plane_ransac(c.points, o, hooks), Error);
}

TEST(PlaneRansac, FewerThanThreePointsOrBadOptions) {
  EXPECT_FALSE(fit_plane_ransac({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}, {}));
  PlaneRansacOptions o;
  o.inlier_m = 0;
  EXPECT_THROW(fit_plane_ransac(constructed_plane(1).points, o), Error);
  o = {};
  o.score_stride = 0;
  EXPECT_TRUE(o.validate());
}

TEST(LeastSquaresPlane, ClosedFormPointsSymmetricAboutAPlane) {
  // Points at z = 0.5 +- h on a 5 x 5 grid: the least-squares plane is z = 0.5 exactly, the scatter matrix's
  // smallest eigenvalue n h^2, its others the grid's spread sum x^2 = 5 * 2 * (0.1^2 + 0.2^2) * 2 (both signs of h).
  const double h = 0.01;
  std::vector<Eigen::Vector3d> pts;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (double s : {-1.0, 1.0}) pts.emplace_back(0.1 * i, 0.1 * j, 0.5 + s * h);
  const Plane p = least_squares_plane(pts);
  const double sign = p.normal.z() < 0 ? -1 : 1;
  EXPECT_NEAR(sign * p.normal.z(), 1.0, 1e-12);
  EXPECT_NEAR(sign * p.offset, -0.5, 1e-12);
  const PrincipalAxes a = principal_axes(pts);
  EXPECT_NEAR(a.eigenvalues(0), 50 * h * h, 1e-12);
  EXPECT_NEAR(a.eigenvalues(1), 2 * 5 * 2 * (0.01 + 0.04), 1e-12);
  EXPECT_NEAR(a.eigenvalues(2), 2 * 5 * 2 * (0.01 + 0.04), 1e-12);
  EXPECT_LT((a.centroid - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_THROW(least_squares_plane({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}), Error);
  EXPECT_THROW(principal_axes({}), Error);
}

TEST(PrincipalAxes, MajorAxisOfAnElongatedCloud) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = -10; i <= 10; ++i)
    for (int j = -2; j <= 2; ++j) pts.emplace_back(0.05 * i, 0.01 * j, 0.0);
  const PrincipalAxes a = principal_axes(pts);
  EXPECT_NEAR(std::abs(a.axes.col(2).x()), 1.0, 1e-9);  // major along x
  EXPECT_NEAR(std::abs(a.axes.col(1).y()), 1.0, 1e-9);  // minor along y
  EXPECT_NEAR(std::abs(a.axes.col(0).z()), 1.0, 1e-9);  // normal along z
}

}  // namespace
}  // namespace clothsense::geometry
