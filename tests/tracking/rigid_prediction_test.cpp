#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/tracking/rigid_prediction.hpp"

namespace clothsense::tracking {
namespace {

// A random mesh of `n` vertices, correspondences on random triangles whose targets follow `T`, the first
// `outliers` of them displaced by 5-15 cm.
struct Planted {
  Eigen::Matrix3Xd V;
  std::vector<Correspondence> C;
};
Planted planted(std::uint64_t seed, const Eigen::Isometry3d& T, int count, int outliers) {
  core::Rng rng(seed);
  Planted p;
  const int n = 60;
  p.V.resize(3, n);
  for (int i = 0; i < n; ++i) p.V.col(i) = Eigen::Vector3d(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.9, 1.1));
  for (int k = 0; k < count; ++k) {
    Correspondence c;
    c.triangle = {rng.uniform_int(0, n - 1), rng.uniform_int(0, n - 1), rng.uniform_int(0, n - 1)};
    const double a = rng.uniform(), b = rng.uniform() * (1 - a);
    c.beta = Eigen::Vector3d(a, b, 1 - a - b);
    const Eigen::Vector3d x = c.beta(0) * p.V.col(c.triangle[0]) + c.beta(1) * p.V.col(c.triangle[1]) +
                              c.beta(2) * p.V.col(c.triangle[2]);
    c.target_m = T * x;
    if (k < outliers) {
      const Eigen::Vector3d d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      c.target_m += rng.uniform(0.05, 0.15) * d.normalized();
    }
    p.C.push_back(c);
  }
  return p;
}

Eigen::Isometry3d motion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.12, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()));
  T.pretranslate(Eigen::Vector3d(0.02, -0.01, 0.03));
  return T;
}

TEST(RigidPrediction, RecoversAPlantedMotionDespiteAThirdOfOutliersSeed61) {
  const Eigen::Isometry3d T = motion();
  const Planted p = planted(61, T, 90, 30);
  const auto r = predict_rigid_motion(p.V, p.C, {}, 7);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->inliers, 60);  // exactly the exact correspondences
  constexpr double kTol = 1e-9;  // exact data: least squares on the inliers is exact
  EXPECT_LT((r->motion.matrix() - T.matrix()).norm(), kTol);
}

TEST(RigidPrediction, TheSameSeedGivesTheSameMotionAndTooFewAgreeingGivesNone) {
  const Planted p = planted(62, motion(), 40, 30);  // only 10 of 40 agree: below 30 %
  EXPECT_FALSE(predict_rigid_motion(p.V, p.C, {}, 1).has_value());
  const Planted q = planted(63, motion(), 30, 5);
  const auto a = predict_rigid_motion(q.V, q.C, {}, 3), b = predict_rigid_motion(q.V, q.C, {}, 3);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->motion.matrix(), b->motion.matrix());
  EXPECT_FALSE(predict_rigid_motion(q.V, std::vector<Correspondence>(q.C.begin(), q.C.begin() + 5), {}, 3));
  // A 30-degree turn between two frames is not a held garment's motion.
  Eigen::Isometry3d big = Eigen::Isometry3d::Identity();
  big.rotate(Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  const Planted far = planted(64, big, 30, 0);
  EXPECT_FALSE(predict_rigid_motion(far.V, far.C, {}, 3).has_value());
  RigidPredictionOptions wide;
  wide.max_rotation_deg = 45;
  EXPECT_TRUE(predict_rigid_motion(far.V, far.C, wide, 3).has_value());
  RigidPredictionOptions o;
  o.inlier_m = 0;
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(predict_rigid_motion(q.V, q.C, o, 3), Error);
}

}  // namespace
}  // namespace clothsense::tracking
