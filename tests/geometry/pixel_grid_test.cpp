#include "clothsense/geometry/pixel_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "clothsense/core/error.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/geometry/normals.hpp"

namespace clothsense::geometry {
namespace {

// A depth image of a wavy sheet 1 m away with a 5 cm step (an occlusion edge), random holes and
// 1 mm quantisation (so equal distances occur), back-projected; every `stride`-th column and row.
core::PointCloud organised_cloud(std::uint64_t seed, int stride) {
  core::Rng rng(seed);
  const core::Camera cam = core::Camera::kinect();
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(0.0f));
  for (int y = 150; y < 330; ++y) {
    for (int x = 200; x < 440; ++x) {
      if (rng.uniform(0, 1) < 0.05) continue;  // hole
      double z = 1.0 + 0.03 * std::sin(x * 0.05) * std::cos(y * 0.04) - (x > 320 ? 0.05 : 0.0);
      depth.at<float>(y, x) = static_cast<float>(std::round(z * 1000.0) / 1000.0);
    }
  }
  core::PointCloud c = core::back_project(depth, cam);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.pixels[i].x % stride || c.pixels[i].y % stride) continue;
    c.points[kept] = c.points[i];
    c.pixels[kept++] = c.pixels[i];
  }
  c.points.resize(kept);
  c.pixels.resize(kept);
  return c;
}

// (squared distance, index) pairs sorted ascending.
std::vector<std::pair<float, std::uint32_t>> sorted_pairs(const Neighbours& nb) {
  std::vector<std::pair<float, std::uint32_t>> v;
  for (std::size_t k = 0; k < nb.size(); ++k) v.emplace_back(nb.squared_distances_m2[k], nb.indices[k]);
  std::sort(v.begin(), v.end());
  return v;
}

// Brute-force oracle: the k nearest by (squared distance as KdTree3 computes it, index).
std::vector<std::pair<float, std::uint32_t>> brute_knn(const std::vector<Eigen::Vector3f>& pts, std::uint32_t q,
                                                       std::size_t k) {
  std::vector<std::pair<float, std::uint32_t>> all;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    float d2 = 0.0f;
    for (int d = 0; d < 3; ++d) d2 += (pts[q][d] - pts[i][d]) * (pts[q][d] - pts[i][d]);
    all.emplace_back(d2, static_cast<std::uint32_t>(i));
  }
  std::sort(all.begin(), all.end());
  all.resize(std::min(k, all.size()));
  return all;
}

class PixelGridStride : public ::testing::TestWithParam<int> {};

TEST_P(PixelGridStride, RadiusSetsEqualKdTreeSeed3) {
  const int stride = GetParam();
  const core::PointCloud c = organised_cloud(3, stride);
  const PixelGrid grid(c.points, c.pixels, core::Camera::kinect(), stride);
  const KdTree3 tree(c.points);
  Neighbours a, b;
  std::size_t total = 0;
  for (const float r : {0.004f, 0.0075f, 0.02f}) {
    for (std::uint32_t i = 0; i < grid.size(); i += 97) {
      grid.radius(i, r, a);
      tree.radius(c.points[i], r, b);
      ASSERT_EQ(sorted_pairs(a), sorted_pairs(b)) << "point " << i << " radius " << r;
      ASSERT_TRUE(std::is_sorted(a.squared_distances_m2.begin(), a.squared_distances_m2.end()));
      std::vector<std::uint32_t> idx;
      std::vector<float> d2;
      ASSERT_EQ(grid.radius_append(i, r, idx, d2), a.size());
      total += a.size();
    }
  }
  EXPECT_GT(total, grid.size() / 97 * 3);  // the queries found more than themselves
}

TEST_P(PixelGridStride, KnnEqualsBruteForceSeed4) {
  const int stride = GetParam();
  const core::PointCloud c = organised_cloud(4, stride);
  const PixelGrid grid(c.points, c.pixels, core::Camera::kinect(), stride);
  Neighbours nb;
  for (const std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{10}, std::size_t{60}}) {
    for (std::uint32_t i = 0; i < grid.size(); i += 211) {
      ASSERT_EQ(grid.knn(i, k, nb), k);
      const auto got = [&] {
        std::vector<std::pair<float, std::uint32_t>> v;
        for (std::size_t j = 0; j < nb.size(); ++j) v.emplace_back(nb.squared_distances_m2[j], nb.indices[j]);
        return v;
      }();
      ASSERT_EQ(got, brute_knn(c.points, i, k)) << "point " << i << " k " << k;
    }
  }
}

// Normals from the grid's neighbourhoods equal the kd-tree's wherever the 10 nearest are one set
// (no tie between the 10th and the 11th).
TEST_P(PixelGridStride, NormalsEqualKdTreesWithoutTiesSeed5) {
  const int stride = GetParam();
  const core::PointCloud c = organised_cloud(5, stride);
  const PixelGrid grid(c.points, c.pixels, core::Camera::kinect(), stride);
  const Normals a = estimate_normals(grid), b = estimate_normals(KdTree3(c.points));
  ASSERT_EQ(a.size(), b.size());
  Neighbours nb;
  std::size_t compared = 0;
  for (std::uint32_t i = 0; i < grid.size(); ++i) {
    grid.knn(i, 11, nb);
    if (nb.size() == 11 && nb.squared_distances_m2[9] == nb.squared_distances_m2[10]) continue;
    ASSERT_EQ(a.valid(i), b.valid(i)) << "point " << i;
    if (!a.valid(i)) continue;
    constexpr float kTol = 1e-4f;  // the same PCA over the same points in another order
    ASSERT_LE((a.normals[i] - b.normals[i]).norm(), kTol) << "point " << i;
    ++compared;
  }
  EXPECT_GT(compared, grid.size() / 2);
}

// One pixel per 2 x 2 cell at an offset that changes from cell to cell (not a lattice): the grid
// must fall back to the looser cell gap and stay exact.
TEST(PixelGrid, OffLatticePixelsStayExactSeed6) {
  core::PointCloud c = organised_cloud(6, 1);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const cv::Point p = c.pixels[i];
    if (p.x % 2 != (p.y / 2) % 2 || p.y % 2 != (p.x / 2) % 2) continue;
    c.points[kept] = c.points[i];
    c.pixels[kept++] = c.pixels[i];
  }
  c.points.resize(kept);
  c.pixels.resize(kept);
  const PixelGrid grid(c.points, c.pixels, core::Camera::kinect(), 2);
  const KdTree3 tree(c.points);
  Neighbours a, b;
  for (std::uint32_t i = 0; i < grid.size(); i += 53) {
    grid.radius(i, 0.0075f, a);
    tree.radius(c.points[i], 0.0075f, b);
    ASSERT_EQ(sorted_pairs(a), sorted_pairs(b)) << "point " << i;
    grid.knn(i, 10, a);
    ASSERT_EQ(sorted_pairs(a), brute_knn(c.points, i, 10)) << "point " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Strides, PixelGridStride, ::testing::Values(1, 2, 3));

TEST(PixelGrid, KnnOfASparseGridReachesFarPoints) {
  // Three points far apart in the image: the window must grow to the whole grid.
  const core::Camera cam = core::Camera::kinect();
  const std::vector<cv::Point> px = {{10, 10}, {600, 400}, {300, 20}};
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : px) pts.push_back(cam.back_project(p.x, p.y, 1.0).cast<float>());
  const PixelGrid grid(pts, px, cam);
  Neighbours nb;
  ASSERT_EQ(grid.knn(0, 3, nb), 3u);
  EXPECT_EQ(nb.indices, (std::vector<std::uint32_t>{0, 2, 1}));
}

TEST(PixelGrid, RejectsBadInput) {
  const core::Camera cam = core::Camera::kinect();
  const std::vector<Eigen::Vector3f> two = {cam.back_project(4, 4, 1.0).cast<float>(),
                                            cam.back_project(5, 4, 1.0).cast<float>()};
  EXPECT_THROW(PixelGrid(two, {{4, 4}}, cam), Error);                   // sizes
  EXPECT_THROW(PixelGrid(two, {{4, 4}, {5, 4}}, cam, 0), Error);        // stride
  EXPECT_THROW(PixelGrid(two, {{4, 4}, {5, 4}}, cam, 2), Error);        // one cell for both
  EXPECT_THROW(PixelGrid({Eigen::Vector3f(0, 0, -1)}, {{1, 1}}, cam), Error);  // behind the camera
  EXPECT_NO_THROW(PixelGrid(two, {{4, 4}, {5, 4}}, cam, 1));
  EXPECT_EQ(PixelGrid({}, {}, cam).size(), 0u);
}

}  // namespace
}  // namespace clothsense::geometry
