#include "clothsense/features/fpfh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "../../tests/support/lying_scene.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::features {
namespace {

constexpr float kPi = 3.14159265f;

std::vector<Eigen::Vector3f> wavy_patch(int side, double wave_m, std::uint64_t seed,
                                        const Eigen::Matrix3f& R = Eigen::Matrix3f::Identity()) {
  core::Rng rng(seed);
  std::vector<Eigen::Vector3f> p;
  const Eigen::Vector3f c(0, 0, 1);
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const float x = (i - side / 2 + static_cast<float>(rng.uniform(-0.2, 0.2))) * 0.002f;
      const float y = (j - side / 2 + static_cast<float>(rng.uniform(-0.2, 0.2))) * 0.002f;
      const float z = static_cast<float>(wave_m * std::sin(60.0 * x) * std::cos(45.0 * y));
      p.push_back(c + R * Eigen::Vector3f(x, y, z));
    }
  }
  return p;
}

geometry::Normals normals_of(const geometry::KdTree3& tree, const Eigen::Vector3f& viewpoint) {
  geometry::NormalOptions o;
  o.viewpoint_m = viewpoint;
  return geometry::estimate_normals(tree, o);
}

TEST(Fpfh, PairFeatureOfAKnownPair) {
  // n1 = z at the origin, n2 tilted by a about y at (1, 0, 0): n2 makes the smaller angle with the
  // joining line, so it is the source; then f1 = a, f2 = 0, f3 = -sin a, f4 = 1 (worked by hand).
  const float a = 0.3f;
  const auto f = pair_feature({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {std::sin(a), 0, std::cos(a)});
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->f1, a, 1e-6f);
  EXPECT_NEAR(f->f2, 0.0f, 1e-6f);
  EXPECT_NEAR(f->f3, -std::sin(a), 1e-6f);
  EXPECT_NEAR(f->f4, 1.0f, 1e-6f);
  EXPECT_FALSE(pair_feature({0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}).has_value());
}

TEST(Fpfh, PlaneHasAllMassInTheMiddleBins) {
  // On a plane every pair has f1 = 0, f2 = 0, f3 = 0: bin 5 of each 11-bin block, 100 each.
  const geometry::KdTree3 tree(wavy_patch(30, 0.0, 1));
  const auto r = compute_fpfh(tree, normals_of(tree, Eigen::Vector3f::Zero()));
  ASSERT_EQ(r.descriptors.rows, 900);
  ASSERT_EQ(r.descriptors.cols, kFpfhSize);
  EXPECT_GT(r.radius_m, 0.0);
  for (int i = 0; i < r.descriptors.rows; ++i) {
    for (int block = 0; block < 3; ++block) {
      EXPECT_NEAR(r.descriptors.at<float>(i, block * kFpfhSubBins + 5), 100.0f, 1e-3f) << i;
    }
  }
}

TEST(Fpfh, PlaneAndWavySurfaceAreRotationInvariantSeed2) {
  const Eigen::Matrix3f R = Eigen::AngleAxisf(1.1f, Eigen::Vector3f(0.3f, -1, 0.4f).normalized()).toRotationMatrix();
  const Eigen::Vector3f c(0, 0, 1);
  for (double wave : {0.0, 0.004}) {
    const geometry::KdTree3 a(wavy_patch(40, wave, 2));
    const geometry::KdTree3 b(wavy_patch(40, wave, 2, R));
    FpfhOptions o;
    o.radius_m = 0.007;
    const auto fa = compute_fpfh(a, normals_of(a, Eigen::Vector3f::Zero()), o);
    const auto fb = compute_fpfh(b, normals_of(b, c + R * (Eigen::Vector3f::Zero() - c)), o);
    ASSERT_EQ(fa.point_indices, fb.point_indices);
    double mean_l1 = 0;
    for (int i = 0; i < fa.descriptors.rows; ++i) {
      mean_l1 += cv::norm(fa.descriptors.row(i), fb.descriptors.row(i), cv::NORM_L1) / fa.descriptors.rows;
    }
    // Each descriptor has mass 300; float rounding moves a pair across a bin edge now and then.
    EXPECT_LT(mean_l1, 0.5) << "wave " << wave;
  }
}

// Brute-force oracle: neighbours by a linear scan, the same SPFH / weighting rules written plainly.
std::array<float, kFpfhSize> naive_fpfh(const std::vector<Eigen::Vector3f>& p, const geometry::Normals& n,
                                        std::size_t q, float r) {
  auto nbrs = [&](std::size_t i) {
    std::vector<std::size_t> out;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if ((p[j] - p[i]).squaredNorm() < r * r) out.push_back(j);
    }
    return out;
  };
  auto spfh = [&](std::size_t i) {
    std::array<float, kFpfhSize> h{};
    const auto nb = nbrs(i);
    for (std::size_t j : nb) {
      if (j == i) continue;
      const auto f = pair_feature(p[i], n.normals[i], p[j], n.normals[j]);
      if (!f) continue;
      const float inc = 100.0f / static_cast<float>(nb.size() - 1);
      auto bin = [](float t) { return std::min(10, std::max(0, static_cast<int>(std::floor(11.0f * t)))); };
      h[static_cast<std::size_t>(bin((f->f1 + kPi) / (2 * kPi)))] += inc;
      h[static_cast<std::size_t>(11 + bin((f->f2 + 1) / 2))] += inc;
      h[static_cast<std::size_t>(22 + bin((f->f3 + 1) / 2))] += inc;
    }
    return h;
  };
  std::array<double, kFpfhSize> acc{};
  for (std::size_t j : nbrs(q)) {
    const float d2 = (p[j] - p[q]).squaredNorm();
    if (d2 == 0) continue;
    const auto h = spfh(j);
    for (int b = 0; b < kFpfhSize; ++b) acc[static_cast<std::size_t>(b)] += h[static_cast<std::size_t>(b)] / d2;
  }
  std::array<float, kFpfhSize> out{};
  for (int block = 0; block < 3; ++block) {
    double s = 0;
    for (int b = 0; b < 11; ++b) s += acc[static_cast<std::size_t>(block * 11 + b)];
    for (int b = 0; b < 11; ++b) {
      out[static_cast<std::size_t>(block * 11 + b)] = static_cast<float>(acc[static_cast<std::size_t>(block * 11 + b)] * 100.0 / s);
    }
  }
  return out;
}

TEST(Fpfh, MatchesBruteForceOracleSeed5) {
  const auto pts = wavy_patch(24, 0.005, 5);
  const geometry::KdTree3 tree(pts);
  const auto nr = normals_of(tree, Eigen::Vector3f::Zero());
  FpfhOptions o;
  o.radius_m = 0.0065;
  const std::vector<std::uint32_t> queries = {0, 17, 250, 300, 575};
  const auto r = compute_fpfh(tree, nr, o, queries);
  ASSERT_EQ(r.point_indices, queries);
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const auto expect = naive_fpfh(pts, nr, queries[k], 0.0065f);
    double sum = 0;
    for (int b = 0; b < kFpfhSize; ++b) {
      // Float sums in another order: 1e-3 of a bin's 0..100 scale.
      EXPECT_NEAR(r.descriptors.at<float>(static_cast<int>(k), b), expect[static_cast<std::size_t>(b)], 1e-3f) << k << " " << b;
      sum += r.descriptors.at<float>(static_cast<int>(k), b);
    }
    EXPECT_NEAR(sum, 300.0, 1e-2);
  }
  // add_own_spfh adds SPFH(p): each block then sums to 200 (every pair is defined on this surface).
  o.add_own_spfh = true;
  const auto r2 = compute_fpfh(tree, nr, o, queries);
  EXPECT_NEAR(cv::sum(r2.descriptors.row(2))[0], 600.0, 1e-2);
}

TEST(Fpfh, AdaptiveRadiusFollowsSpacingAndBadInputThrows) {
  const geometry::KdTree3 tree(wavy_patch(20, 0.0, 6));
  EXPECT_NEAR(median_point_spacing(tree), 0.002, 0.0005);  // 2 mm grid, 0.4 mm jitter
  const auto nr = normals_of(tree, Eigen::Vector3f::Zero());
  const auto r = compute_fpfh(tree, nr);
  EXPECT_NEAR(r.radius_m, 4.0 * median_point_spacing(tree), 1e-12);
  EXPECT_THROW(compute_fpfh(tree, nr, {}, {100000}), Error);
  geometry::Normals wrong;
  EXPECT_THROW(compute_fpfh(tree, wrong), Error);
  FpfhOptions bad;
  bad.radius_m = -1;
  EXPECT_THROW(compute_fpfh(tree, nr, bad), Error);
}

// The pixel grid finds the kd-tree's neighbourhoods, so with the same normals the descriptors agree
// up to the float rounding of another summation order.
TEST(Fpfh, PixelGridGivesTheKdTreesDescriptorsSeed9) {
  const test::LyingScene s = test::make_lying_scene(9, {60, 40});
  const core::PointCloud c = core::back_project(s.frame.depth_m, s.frame.camera, cv::Mat(), s.mask);
  const geometry::KdTree3 tree(c.points);
  const geometry::PixelGrid grid(c.points, c.pixels, s.frame.camera);
  const geometry::Normals normals = geometry::estimate_normals(tree);
  ASSERT_GT(normals.valid_count, 1000u);
  EXPECT_EQ(median_point_spacing(grid), median_point_spacing(tree));
  std::vector<std::uint32_t> queries;
  for (std::uint32_t i = 0; i < c.size(); i += 7) queries.push_back(i);
  for (const int cap : {0, 12}) {
    FpfhOptions o;
    o.max_neighbours = cap;
    const FpfhResult a = compute_fpfh(grid, normals, o, queries), b = compute_fpfh(tree, normals, o, queries);
    EXPECT_EQ(a.radius_m, b.radius_m);
    ASSERT_EQ(a.point_indices, b.point_indices);
    ASSERT_GT(a.descriptors.rows, 100);
    constexpr double kTol = 1e-3;  // float sums of ~10 terms of up to 100, in another order
    EXPECT_LE(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), kTol) << "cap " << cap;
  }
}

}  // namespace
}  // namespace clothsense::features
