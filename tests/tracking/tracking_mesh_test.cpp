#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <set>

#include "clothsense/core/rng.hpp"
#include "clothsense/tracking/energy_terms.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"

namespace clothsense::tracking {
namespace {

// A mask with a rectangle of object, flat depth 1 m.
struct RectMask {
  cv::Rect rect{103, 71, 181, 127};
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  cv::Mat depth = cv::Mat(480, 640, CV_32F, cv::Scalar(1.0f));
  RectMask() { mask(rect).setTo(255); }
};

TEST(MeshGenerator, KeepsExactlyTheTrianglesOverAKnownMask) {
  RectMask m;
  MeshGeneratorOptions o;
  const auto mesh = generate_mesh(m.mask, m.depth, core::Camera::kinect(), o);
  ASSERT_TRUE(mesh);
  // Oracle: the exact area of triangle ∩ rectangle (the rectangle's pixels cover
  // [x - 0.5, x + width - 0.5] x [y - 0.5, y + height - 0.5]) by convex polygon clipping.
  const std::vector<cv::Point2f> rect = {
      {m.rect.x - 0.5f, m.rect.y - 0.5f}, {m.rect.x + m.rect.width - 0.5f, m.rect.y - 0.5f},
      {m.rect.x + m.rect.width - 0.5f, m.rect.y + m.rect.height - 0.5f}, {m.rect.x - 0.5f, m.rect.y + m.rect.height - 0.5f}};
  auto exact_coverage = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    std::vector<cv::Point2f> tri = {{float(a.x()), float(a.y())}, {float(b.x()), float(b.y())}, {float(c.x()), float(c.y())}};
    std::vector<cv::Point2f> inter;
    const float area = cv::intersectConvexConvex(tri, rect, inter, true);
    return area / std::abs(cv::contourArea(tri));
  };
  // Every kept triangle covers more than 10 % (margin: sub-pixel counting differs from exact area by < 2 %).
  constexpr double kCountingTol = 0.02;
  std::set<std::set<int>> kept;
  for (const auto& f : mesh->faces) {
    const double cov = exact_coverage(mesh->canonical_px.col(f[0]), mesh->canonical_px.col(f[1]), mesh->canonical_px.col(f[2]));
    EXPECT_GT(cov, 0.10 - kCountingTol);
    kept.insert({f[0], f[1], f[2]});
  }
  // Every triangle of the lattice around the rectangle that covers more than 12 % was kept: walk the lattice
  // neighbourhood of the kept triangles (any dropped one with coverage > 0 touches a kept one here).
  const Eigen::Vector2d e1(o.edge_px, 0), e2(o.edge_px / 2, o.edge_px * std::sqrt(3.0) / 2);
  const Eigen::Vector2d origin = mesh->canonical_px.col(0) - mesh->lattice(0, 0) * e1 - mesh->lattice(1, 0) * e2;
  int checked = 0;
  for (int a = -30; a < 40; ++a)
    for (int b = -3; b < 15; ++b) {
      const Eigen::Vector2d p00 = origin + a * e1 + b * e2;
      const Eigen::Vector2d tris[2][3] = {{p00, p00 + e2, p00 + e1}, {p00 + e1, p00 + e2, p00 + e1 + e2}};
      for (const auto& t : tris) {
        const double cov = exact_coverage(t[0], t[1], t[2]);
        if (cov > 0.10 + kCountingTol) {
          ++checked;
          bool found = false;
          for (const auto& f : mesh->faces)
            if ((mesh->canonical_px.col(f[0]) - t[0]).norm() < 1e-6 && (mesh->canonical_px.col(f[1]) - t[1]).norm() < 1e-6 &&
                (mesh->canonical_px.col(f[2]) - t[2]).norm() < 1e-6)
              found = true;
          EXPECT_TRUE(found) << "triangle at lattice (" << a << ", " << b << ") with coverage " << cov << " dropped";
        }
      }
    }
  EXPECT_GT(checked, 100);
}

TEST(MeshGenerator, BoundaryVerticesAndTripletsOfARegularGrid) {
  RectMask m;
  const auto mesh = generate_mesh(m.mask, m.depth, core::Camera::kinect());
  ASSERT_TRUE(mesh);
  // Each interior vertex (not boundary) has six neighbours and exactly three triplets through it.
  std::vector<int> middle_count(static_cast<std::size_t>(mesh->size()), 0);
  for (const auto& t : mesh->triplets) ++middle_count[static_cast<std::size_t>(t[1])];
  std::vector<std::set<int>> nb(static_cast<std::size_t>(mesh->size()));
  for (const auto& f : mesh->faces)
    for (int k = 0; k < 3; ++k) nb[static_cast<std::size_t>(f[k])].insert({f[(k + 1) % 3], f[(k + 2) % 3]});
  int interior = 0;
  for (int i = 0; i < mesh->size(); ++i)
    if (!mesh->boundary[static_cast<std::size_t>(i)]) {
      ++interior;
      EXPECT_EQ(nb[static_cast<std::size_t>(i)].size(), 6u);
      EXPECT_EQ(middle_count[static_cast<std::size_t>(i)], 3);
    }
  EXPECT_GT(interior, 50);
  // n_col ≈ 3 n [Diss §5.2.1], fewer because of the boundary.
  EXPECT_LT(mesh->triplets.size(), 3u * static_cast<std::size_t>(mesh->size()));
  EXPECT_GT(mesh->triplets.size(), 2u * static_cast<std::size_t>(mesh->size()));
  // Lifted from depth: z = 1 m everywhere (flat depth).
  for (int i = 0; i < mesh->size(); ++i) EXPECT_NEAR(mesh->vertices(2, i), 1.0, 1e-6);
}

TEST(MeshGenerator, EmptyMaskGivesNoMesh) {
  const cv::Mat mask = cv::Mat::zeros(48, 64, CV_8U), depth = cv::Mat(48, 64, CV_32F, cv::Scalar(1.0f));
  EXPECT_FALSE(generate_mesh(mask, depth, core::Camera::kinect().scaled(0.1)));
}

TEST(Smoothness, KTimesAConstantOrALinearFieldIsZero) {
  RectMask m;
  const auto mesh = generate_mesh(m.mask, m.depth, core::Camera::kinect());
  ASSERT_TRUE(mesh);
  const auto K = smoothness_matrix(collinear_matrix(*mesh));
  const int n = mesh->size();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd linear(n);
  for (int i = 0; i < n; ++i) linear[i] = 0.3 * mesh->canonical_px(0, i) - 1.7 * mesh->canonical_px(1, i) + 5.0;
  constexpr double kTol = 1e-9;  // exact in exact arithmetic; rounding of ~1e3-sized pixel coordinates
  EXPECT_LT((K * ones).cwiseAbs().maxCoeff(), kTol);
  EXPECT_LT((K * linear).cwiseAbs().maxCoeff(), kTol);
  // ... and a quadratic field is not in its null space (the test can fail).
  Eigen::VectorXd quad(n);
  for (int i = 0; i < n; ++i) quad[i] = 1e-3 * mesh->canonical_px(0, i) * mesh->canonical_px(0, i);
  EXPECT_GT((K * quad).cwiseAbs().maxCoeff(), 1e-4);
  // The undeformed (flat, fronto-parallel) mesh has zero smoothness energy [Diss Eq. 5.3].
  constexpr double kEnergyTol = 1e-12;  // [m^2], rounding of back-projected coordinates
  EXPECT_LT(smoothness_energy(mesh->vertices, K), kEnergyTol);
}

TEST(Barycentric, ReproducesThePointAndSumsToOneSeed11) {
  core::Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d a(rng.uniform(0, 100), rng.uniform(0, 100)), b(rng.uniform(0, 100), rng.uniform(0, 100)),
        c(rng.uniform(0, 100), rng.uniform(0, 100));
    const double w0 = rng.uniform(), w1 = rng.uniform() * (1 - w0);
    const Eigen::Vector2d p = w0 * a + w1 * b + (1 - w0 - w1) * c;
    const auto beta = barycentric(p, a, b, c);
    if (!beta) continue;  // degenerate random triangle
    constexpr double kTol = 1e-6;  // conditioning of thin random triangles
    EXPECT_NEAR(beta->sum(), 1.0, 1e-12);
    EXPECT_LT((beta->x() * a + beta->y() * b + beta->z() * c - p).norm(), kTol);
    EXPECT_GE(beta->minCoeff(), -kTol);
    EXPECT_LE(beta->maxCoeff(), 1 + kTol);
  }
  EXPECT_FALSE(barycentric({0, 0}, {0, 0}, {1, 1}, {2, 2}));
}

}  // namespace
}  // namespace clothsense::tracking
