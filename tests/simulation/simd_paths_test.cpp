// The AVX2 paths of the rasteriser, the shading and the Kinect model against their SSE2 paths (the oracle, the x86-64
// baseline): every image of a render and of a Kinect frame byte for byte, rasterised and ray cast, at 1 and 2
// threads, with hands (capsules: the lane-by-lane shading) and a vertex-coloured object beside the textured garments.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "clothsense/core/clothing.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_models.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "support/garment_pile_world.hpp"
#include "simd_paths.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;

namespace {

/// Three flat garments stacked on the table (as the render bench's pile), a hand over them and a vertex-coloured
/// square beside them.
sim::RenderScene pile_with_hand() {
  sim::ClothWorld w = clothsense::test::garment_pile_world();
  sim::HandPose hand;
  hand.T_world_hand.translation() = Eigen::Vector3d(0.05, 0.02, 0.12);
  hand.T_world_hand.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim::RenderScene s = sim::scene_from_world(w, {}, {hand});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.3, 0.2, 0.05);
  sim::RenderObject square;
  square.mesh = sim::make_plane_mesh(0.1, 0.1, 3, 3, T);
  square.mesh.uvs.clear();
  for (std::size_t v = 0; v < square.mesh.vertices.size(); ++v)
    square.mesh.colors.push_back({static_cast<unsigned char>(40 + 10 * v), 120, static_cast<unsigned char>(220 - 9 * v)});
  square.instance_id = sim::kMaskFirstGarment + 5;
  s.objects.push_back(square);
  return s;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

/// Every image of a render and of the Kinect frame made from it, by name.
std::vector<std::pair<std::string, cv::Mat>> images(const sim::RenderScene& scene, sim::PrimaryVisibility primary,
                                                    int threads, const Eigen::Isometry3d& T) {
  sim::RenderOptions o;
  o.primary = primary;
  o.threads = threads;
  const sim::RenderOutput r = sim::Renderer(o).render(scene, cs::core::Camera::kinect(), T);
  cs::core::Rng rng(3);
  const cs::core::RgbdFrame k = sim::kinect_frame(r, sim::KinectOptions{}, rng);
  return {{"color", r.color.clone()},         {"depth", r.depth_m.clone()},    {"mask", r.mask.clone()},
          {"object", r.object.clone()},       {"triangle", r.triangle.clone()}, {"barycentric", r.barycentric.clone()},
          {"normal", r.normal_camera.clone()}, {"view_cos", r.view_cos.clone()}, {"kinect color", k.color.clone()},
          {"kinect depth", k.depth_m.clone()}};
}

TEST(SimdPaths, AvxTwoAndSseTwoWriteTheSameBytes) {
  if (!sim::detail::use_avx2()) GTEST_SKIP() << "this CPU has no AVX2: the SSE2 paths alone run";
  const sim::RenderScene scene = pile_with_hand();
  const Eigen::Isometry3d views[2] = {sim::overhead_pose(0.0, 0.0, 1.0),
                                      sim::look_at({0.6, -0.7, 0.9}, {0, 0, 0}, Eigen::Vector3d::UnitZ())};
  for (const auto primary : {sim::PrimaryVisibility::kRasterise, sim::PrimaryVisibility::kRayCast})
    for (int threads : {1, 2})
      for (int v = 0; v < 2; ++v) {
        const auto avx2 = images(scene, primary, threads, views[v]);
        sim::detail::set_avx2_allowed(false);
        const auto sse2 = images(scene, primary, threads, views[v]);
        sim::detail::set_avx2_allowed(true);
        int hit = 0;
        for (int y = 0; y < avx2[3].second.rows; ++y)
          for (int x = 0; x < avx2[3].second.cols; ++x) hit += avx2[3].second.at<int>(y, x) >= 0;
        ASSERT_GT(hit, 100000) << "the view sees the pile";
        for (std::size_t i = 0; i < avx2.size(); ++i)
          EXPECT_TRUE(same_bytes(avx2[i].second, sse2[i].second))
              << avx2[i].first << ", " << (primary == sim::PrimaryVisibility::kRasterise ? "rasterised" : "ray cast")
              << ", " << threads << " threads, view " << v;
      }
}

}  // namespace
