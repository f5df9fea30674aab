#include "clothsense/features/tpfh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numeric>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kSumTol = 1e-9;  // sums of fractions over a few thousand points

// A grid patch of side `side` points (2 mm apart) centred at (0, 0, 1), height z = 1 + f(x, y),
// then rotated by R about the patch centre.
std::vector<Eigen::Vector3f> patch(int side, double wave_m, const Eigen::Matrix3f& R = Eigen::Matrix3f::Identity()) {
  std::vector<Eigen::Vector3f> p;
  const Eigen::Vector3f c(0, 0, 1);
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const float x = (i - side / 2) * 0.002f, y = (j - side / 2) * 0.002f;
      const float z = static_cast<float>(wave_m * std::sin(40.0 * x) * std::cos(25.0 * y));
      p.push_back(c + R * Eigen::Vector3f(x, y, z));
    }
  }
  return p;
}

std::vector<double> tpfh_of(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& viewpoint,
                            const Eigen::Vector3f& table_normal = Eigen::Vector3f(0, 0, -1)) {
  const geometry::KdTree3 tree(pts);
  geometry::NormalOptions no;
  no.viewpoint_m = viewpoint;
  const geometry::Normals n = geometry::estimate_normals(tree, no);
  TpfhOptions o;
  o.table_normal = table_normal;
  o.centroid_normal.viewpoint_m = viewpoint;
  return tpfh(tree, n, o);
}

double part_sum(const std::vector<double>& h, int part) {
  const int b = part * kTpfhAngleBins, e = part < 3 ? b + kTpfhAngleBins : kTpfhSize;
  return std::accumulate(h.begin() + b, h.begin() + e, 0.0);
}

TEST(Tpfh, Has263EntriesAndEachPartSumsToOne) {
  const auto h = tpfh_of(patch(60, 0.01), Eigen::Vector3f::Zero());
  ASSERT_EQ(h.size(), 263u);
  for (int part = 0; part < 4; ++part) EXPECT_NEAR(part_sum(h, part), 1.0, kSumTol) << part;
  EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 4.0, kSumTol);
}

TEST(Tpfh, FlatPatchFacingTheCameraFillsTheZeroBins) {
  // Every normal equals the centre's: beta = theta = phi = 0 deg (bin 22 of 4-deg bins from -90),
  // and alpha = 0 against the table normal (bin 0).
  const auto h = tpfh_of(patch(40, 0.0), Eigen::Vector3f::Zero());
  EXPECT_NEAR(h[22], 1.0, kSumTol);
  EXPECT_NEAR(h[kTpfhAngleBins + 22], 1.0, kSumTol);
  EXPECT_NEAR(h[2 * kTpfhAngleBins + 22], 1.0, kSumTol);
  EXPECT_NEAR(h[3 * kTpfhAngleBins + 0], 1.0, kSumTol);
}

TEST(Tpfh, TiltedPlaneMovesOnlyTheTableAngle) {
  // Tilted 30 deg about x: alpha = 30 deg -> bin floor(30 / 1.40625) = 21.
  const Eigen::Matrix3f R = Eigen::AngleAxisf(30.0f * 3.14159265f / 180.0f, Eigen::Vector3f::UnitX()).toRotationMatrix();
  const auto h = tpfh_of(patch(40, 0.0, R), Eigen::Vector3f::Zero());
  EXPECT_NEAR(h[3 * kTpfhAngleBins + 21], 1.0, kSumTol);
  EXPECT_NEAR(h[22], 1.0, kSumTol);
}

TEST(Tpfh, AngleHistogramsAreRotationInvariant) {
  // The eFPFH part lives in the Darboux frame at the centre: rotating the cloud (and the viewpoint
  // with it) about the patch centre leaves it unchanged, up to float rounding at bin edges.
  const Eigen::Matrix3f R = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 0.5f).normalized()).toRotationMatrix();
  const Eigen::Vector3f c(0, 0, 1);
  const auto a = tpfh_of(patch(60, 0.01), Eigen::Vector3f::Zero());
  const auto b = tpfh_of(patch(60, 0.01, R), c + R * (Eigen::Vector3f::Zero() - c), R * Eigen::Vector3f(0, 0, -1));
  double l1 = 0;
  for (int j = 0; j < kTpfhSize; ++j) l1 += std::abs(a[static_cast<std::size_t>(j)] - b[static_cast<std::size_t>(j)]);
  // The table normal rotated too, so alpha is the same as well. A handful of the 3600 points may
  // change bin by rounding: L1 below 1% of the total mass 4.
  EXPECT_LT(l1, 0.04);
}

TEST(Tpfh, SizeMismatchThrows) {
  const geometry::KdTree3 tree(patch(5, 0.0));
  geometry::Normals n;
  EXPECT_THROW(tpfh(tree, n), Error);
}

}  // namespace
}  // namespace clothsense::features
