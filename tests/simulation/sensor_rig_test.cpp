// The cell's cameras on a live ClothWorld: masks by garment, height image, stereo truth, hands,
// side view of a held item, SimCamera.

#include "clothsense/simulation/sensor_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/simulation/garment.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;

namespace {

sim::Garment coarse(cs::core::Category c, std::uint64_t seed) {
  sim::GarmentOptions o;
  o.rest_spacing_m = 0.04;
  o.texture_px_per_m = 200;
  return sim::make_garment(c, seed, o);
}

}  // namespace

TEST(SensorRig, OverheadCaptureOfAFlatTowel_Seed4) {
  sim::ClothWorld world;
  world.add_garment(coarse(cs::core::Category::kCloth, 4));
  const sim::WorldCameras cams;  // truth_outputs = kRenderAll: the truth keeps its hit images
  cs::core::Rng rng(4);
  const sim::OverheadCapture c = cams.capture_overhead(world, rng);
  const cv::Mat& m = c.rgbd.mask;
  ASSERT_EQ(m.cols, 640);
  // The towel lies centred under the camera; its corners are away from the centre.
  EXPECT_EQ(m.at<std::uint8_t>(240, 320), sim::garment_mask_id(0));
  EXPECT_GT(cv::countNonZero(m == sim::garment_mask_id(0)), 5000);
  EXPECT_GT(cv::countNonZero(m == sim::kMaskTable), 5000);
  // The towel's particles lie within a few mm of the table (rest pose, two layers).
  constexpr double kFlatTolM = 0.03;
  EXPECT_LT(c.height_m.at<float>(240, 320), kFlatTolM);
  // Table pixels have zero height and the stereo truth satisfies d = f·B / z there.
  int checked = 0;
  for (int y = 0; y < 480; y += 17)
    for (int x = 0; x < 640; x += 17) {
      if (c.rgbd.mask.at<std::uint8_t>(y, x) == sim::kMaskTable) {
        EXPECT_NEAR(c.height_m.at<float>(y, x), 0.0, 1e-5);
      }
      if (c.stereo.mask.at<std::uint8_t>(y, x) != sim::kMaskTable) continue;
      const double z = cams.options().overhead_position_m.z();
      EXPECT_NEAR(c.stereo.disparity_px.at<float>(y, x), 525.0 * cams.options().stereo.baseline_m / z, 1e-3);
      ++checked;
    }
  EXPECT_GT(checked, 50);
  // Every garment pixel's hit lies on a triangle of the garment's current mesh.
  const sim::RenderScene scene = sim::scene_from_world(world);
  const sim::RenderOutput& t = c.rgbd.truth;
  const int garment_object = static_cast<int>(scene.objects.size()) - 1;
  for (int y = 0; y < 480; y += 5)
    for (int x = 0; x < 640; x += 5) {
      if (t.mask.at<std::uint8_t>(y, x) != sim::garment_mask_id(0)) continue;
      ASSERT_EQ(t.object.at<int>(y, x), garment_object);
    }
}

TEST(SensorRig, HandsOverTheTableAreSkin) {
  sim::ClothWorld world;
  world.add_garment(coarse(cs::core::Category::kCloth, 5));
  sim::HandPose hand;
  hand.T_world_hand.translation() = Eigen::Vector3d(0.1, 0.1, 0.4);
  const sim::WorldCameras cams;
  cs::core::Rng rng(1);
  const auto c = cams.capture_overhead_rgbd(world, rng, {hand});
  EXPECT_GT(cv::countNonZero(c.mask == sim::kMaskSkin), 300);
  const Eigen::Vector3d mid = 0.5 * (hand.segment()[0] + hand.segment()[1]);
  const Eigen::Vector2d px = cams.options().kinect.camera.project(cams.overhead_rgbd_pose().inverse() * mid);
  EXPECT_EQ(c.mask.at<std::uint8_t>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x()))),
            sim::kMaskSkin);
}

TEST(SensorRig, SideViewOfAHangingShirtHasASilhouetteAndNoTable_Seed6) {
  sim::ClothWorld world;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // hanging in the xz plane
  T.translation() = Eigen::Vector3d(0.0, 0.9, 1.0);
  world.add_garment(coarse(cs::core::Category::kShortSleeveShirt, 6), T);
  const sim::WorldCameras cams;
  cs::core::Rng rng(6);
  const sim::SideView front = cams.capture_side_view(world, 0, M_PI / 2, rng);  // looking along +y: face-on
  const sim::SideView side = cams.capture_side_view(world, 0, 0.0, rng);        // looking along +x: edge-on
  const int a_front = cv::countNonZero(front.silhouette), a_side = cv::countNonZero(side.silhouette);
  EXPECT_GT(a_front, 5000);
  EXPECT_LT(a_side, a_front / 4);
  EXPECT_EQ(cv::countNonZero(front.mask == sim::kMaskTable), 0);
  EXPECT_EQ(cv::countNonZero(front.mask == sim::kMaskNone), 0);  // the backdrop fills the view
  // The silhouette stays inside the image (the camera backs off to fit the item).
  EXPECT_EQ(cv::countNonZero(front.silhouette.row(0)) + cv::countNonZero(front.silhouette.row(479)), 0);
}

TEST(SensorRig, SimCameraStreamsTheCurrentWorld_Seed9) {
  sim::ClothWorld world;
  world.add_garment(coarse(cs::core::Category::kCloth, 9), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2)));
  const sim::WorldCameras cams;
  sim::SimCamera camera(world, cams, cams.overhead_rgbd_pose(), 9);
  const auto f0 = camera.next();
  ASSERT_TRUE(f0.has_value());
  f0->validate("sim frame 0");
  world.simulate(0.3);
  const auto f1 = camera.next();
  ASSERT_TRUE(f1.has_value());
  EXPECT_GT(f1->t_s, f0->t_s);
  // The towel fell towards the table: the depth at the centre grew.
  EXPECT_GT(f1->depth_m.at<float>(240, 320), f0->depth_m.at<float>(240, 320) + 0.05f);
}

TEST(SensorRig, EverySceneOwnsItsTableTexture) {
  // scene_from_world keeps the table textures it has drawn; a scene that paints on its copy leaves the next alone.
  sim::ClothWorld world;
  sim::RenderScene a = sim::scene_from_world(world);
  const cv::Mat original = a.objects[0].texture.clone();
  a.objects[0].texture.setTo(cv::Scalar(1, 2, 3));
  const sim::RenderScene b = sim::scene_from_world(world);
  ASSERT_EQ(b.objects[0].kind, sim::SurfaceKind::kTable);
  EXPECT_EQ(cv::norm(b.objects[0].texture, original, cv::NORM_INF), 0.0);
  // The kept texture is the one make_table draws.
  const sim::RenderObject fresh = sim::make_table(world.table().x_max - world.table().x_min,
                                                  world.table().y_max - world.table().y_min, 1);
  EXPECT_EQ(cv::norm(fresh.texture, original, cv::NORM_INF), 0.0);
}

TEST(SensorRig, SensorOnlyTruthGivesTheSameSensorBytesWithoutHitImages) {
  sim::ClothWorld world;
  world.add_garment(coarse(cs::core::Category::kCloth, 4));
  sim::WorldCameraOptions lean;
  lean.truth_outputs = sim::kRenderSensor;
  const sim::WorldCameras full_cams, lean_cams(lean);
  cs::core::Rng rng_a(9), rng_b(9);
  const sim::OverheadCapture a = full_cams.capture_overhead(world, rng_a);
  const sim::OverheadCapture b = lean_cams.capture_overhead(world, rng_b);
  auto same = [](const cv::Mat& x, const cv::Mat& y) {
    return x.size() == y.size() && x.type() == y.type() && cv::norm(x, y, cv::NORM_INF) == 0;
  };
  EXPECT_TRUE(same(a.rgbd.frame.depth_m, b.rgbd.frame.depth_m));
  EXPECT_TRUE(same(a.rgbd.frame.color, b.rgbd.frame.color));
  EXPECT_TRUE(same(a.rgbd.mask, b.rgbd.mask));
  EXPECT_TRUE(same(a.stereo.left, b.stereo.left));
  EXPECT_TRUE(same(a.stereo.right, b.stereo.right));
  EXPECT_TRUE(same(a.stereo.disparity_px, b.stereo.disparity_px));
  EXPECT_TRUE(same(a.height_m, b.height_m));
  EXPECT_FALSE(a.rgbd.truth.object.empty());
  EXPECT_TRUE(b.rgbd.truth.object.empty());
  EXPECT_TRUE(b.rgbd.truth.barycentric.empty());
  EXPECT_TRUE(b.rgbd.truth.normal_camera.empty());
  EXPECT_FALSE(b.rgbd.truth.view_cos.empty());
  sim::WorldCameraOptions bad;
  bad.truth_outputs = 1u << 7;
  EXPECT_THROW(sim::WorldCameras{bad}, cs::Error);
}
