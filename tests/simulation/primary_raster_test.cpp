// The rasteriser's primary hits against Embree's ray cast (RenderOptions::primary), the oracle: on a pile of garments
// on the textured table both find the same triangle at every pixel but a few on triangle edges and those where two
// surfaces coincide (either may win such a tie, at the same depth); the same triangle gives the same depth bits.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "clothsense/core/clothing.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "support/garment_pile_world.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;

namespace {

// Three flat garments stacked on the table, turned and shifted (the bench's pile, smaller), seen from above and at a
// slant (grazing triangles, the table's edge).
sim::RenderScene garment_pile() {
  sim::ClothWorld w = clothsense::test::garment_pile_world();
  return sim::scene_from_world(w);
}

sim::RenderOutput render_with(sim::PrimaryVisibility primary, int threads, const sim::RenderScene& scene,
                              const Eigen::Isometry3d& T) {
  sim::RenderOptions o;
  o.primary = primary;
  o.threads = threads;
  return sim::Renderer(o).render(scene, cs::core::Camera::kinect(), T);
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

/// A pixel whose ray-cast hit (object, triangle) differs from one of its 4-neighbours': it lies on a triangle edge.
bool on_edge(const sim::RenderOutput& r, int x, int y) {
  const int o = r.object.at<int>(y, x), t = r.triangle.at<int>(y, x);
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int u = x + dx[k], v = y + dy[k];
    if (u < 0 || v < 0 || u >= r.object.cols || v >= r.object.rows) continue;
    if (r.object.at<int>(v, u) != o || r.triangle.at<int>(v, u) != t) return true;
  }
  return false;
}

void expect_raster_matches_ray_cast(const sim::RenderScene& scene, const Eigen::Isometry3d& T) {
  const sim::RenderOutput cast = render_with(sim::PrimaryVisibility::kRayCast, 1, scene, T);
  const sim::RenderOutput raster = render_with(sim::PrimaryVisibility::kRasterise, 1, scene, T);
  int hit = 0, ties = 0, differ = 0, differ_off_edge = 0, depth_bits_differ = 0;
  double max_bary_diff = 0;
  for (int y = 0; y < cast.object.rows; ++y)
    for (int x = 0; x < cast.object.cols; ++x) {
      const bool cast_hit = cast.object.at<int>(y, x) >= 0;
      hit += cast_hit;
      if (cast.object.at<int>(y, x) != raster.object.at<int>(y, x) ||
          cast.triangle.at<int>(y, x) != raster.triangle.at<int>(y, x)) {
        // Coincident surfaces (the flat shirt's top layer and the cloth lie in one plane) are a tie that either may
        // take: the same depth to float precision.
        const float za = cast.depth_m.at<float>(y, x), zb = raster.depth_m.at<float>(y, x);
        if (za > 0 && zb > 0 && std::abs(za - zb) <= 1e-5f * za) {
          ++ties;
          continue;
        }
        ++differ;
        differ_off_edge += !on_edge(cast, x, y);
        continue;
      }
      if (!cast_hit) continue;
      // The same triangle: the same depth (both intersect its plane in double), barycentrics to Embree's float.
      depth_bits_differ += cast.depth_m.at<float>(y, x) != raster.depth_m.at<float>(y, x);
      const cv::Vec2f a = cast.barycentric.at<cv::Vec2f>(y, x), b = raster.barycentric.at<cv::Vec2f>(y, x);
      max_bary_diff = std::max({max_bary_diff, double(std::abs(a[0] - b[0])), double(std::abs(a[1] - b[1]))});
    }
  EXPECT_GT(hit, cast.object.rows * cast.object.cols / 2);
  EXPECT_LE(differ, hit / 1000) << "pixels whose triangle differs at different depths";  // edges only: a few
  EXPECT_LE(ties, hit / 5) << "pixels on coincident surfaces that took the other one";
  EXPECT_EQ(differ_off_edge, 0);
  EXPECT_EQ(depth_bits_differ, 0);
  EXPECT_LT(max_bary_diff, 1e-4);
}

}  // namespace

TEST(PrimaryRaster, HitsEqualTheRayCastButOnTriangleEdges) {
  const sim::RenderScene scene = garment_pile();
  expect_raster_matches_ray_cast(scene, sim::overhead_pose(0.0, 0.0, 0.9));
  expect_raster_matches_ray_cast(scene, sim::look_at({0.5, -0.7, 0.5}, {0.0, 0.0, 0.02}));
}

TEST(PrimaryRaster, SameBytesAtOneTwoAndThreeThreads) {
  const sim::RenderScene scene = garment_pile();
  const Eigen::Isometry3d T = sim::look_at({0.5, -0.7, 0.5}, {0.0, 0.0, 0.02});
  const sim::RenderOutput a = render_with(sim::PrimaryVisibility::kRasterise, 1, scene, T);
  for (int threads : {2, 3}) {
    const sim::RenderOutput b = render_with(sim::PrimaryVisibility::kRasterise, threads, scene, T);
    EXPECT_TRUE(same_bytes(a.color, b.color));
    EXPECT_TRUE(same_bytes(a.depth_m, b.depth_m));
    EXPECT_TRUE(same_bytes(a.object, b.object));
    EXPECT_TRUE(same_bytes(a.triangle, b.triangle));
    EXPECT_TRUE(same_bytes(a.barycentric, b.barycentric));
    EXPECT_TRUE(same_bytes(a.normal_camera, b.normal_camera));
  }
}

TEST(PrimaryRaster, AMeshReachingBehindTheCameraIsRayCast) {
  // A table 4 m across seen from 0.3 m above it, 1 m from its centre: its far corners lie behind the camera, which
  // the rasteriser does not clip, so the frame is ray cast: the same bytes as the ray cast.
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(4.0, 4.0, 5));
  const Eigen::Isometry3d T = sim::look_at({0.0, -1.0, 0.3}, {0.0, 0.0, 0.0});
  const sim::RenderOutput cast = render_with(sim::PrimaryVisibility::kRayCast, 1, scene, T);
  const sim::RenderOutput raster = render_with(sim::PrimaryVisibility::kRasterise, 1, scene, T);
  EXPECT_GT(cv::countNonZero(cast.mask == sim::kMaskTable), 1000);
  EXPECT_TRUE(same_bytes(cast.color, raster.color));
  EXPECT_TRUE(same_bytes(cast.depth_m, raster.depth_m));
  EXPECT_TRUE(same_bytes(cast.barycentric, raster.barycentric));
}

TEST(PrimaryRaster, RenderOptionsRejectAnUnknownPrimary) {
  sim::RenderOptions o;
  o.primary = static_cast<sim::PrimaryVisibility>(7);
  EXPECT_TRUE(o.validate().has_value());
}
