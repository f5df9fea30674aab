// MeshTracker::start against the three steps it replaces (mu_d, segment_first_frame, generate_mesh, then the
// tracker constructed and the first frame tracked, segmenting it again).

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "textured_plane_scene.hpp"

namespace clothsense::tracking {
namespace {

bool same_mask(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat d;
  cv::bitwise_xor(a, b, d);
  return cv::countNonZero(d) == 0;
}

void expect_same_result(const TrackFrameResult& a, const TrackFrameResult& b) {
  EXPECT_TRUE(same_mask(a.mask, b.mask));
  EXPECT_EQ(a.vertices, b.vertices);  // bit for bit
  EXPECT_EQ(a.visible, b.visible);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.energy, b.energy);
  EXPECT_EQ(a.lost, b.lost);
  EXPECT_EQ(a.mu_d_m, b.mu_d_m);
  EXPECT_EQ(a.mask_area_fraction, b.mask_area_fraction);
  EXPECT_EQ(a.features, b.features);
}

struct Scene {
  test::PlaneScene scene;
  test::PlanePose pose;
  Scene() { scene.texture = test::PlaneScene::random_texture(51); }
  core::RgbdFrame frame(int t) {
    test::PlanePose p = pose;
    p.centre_m += t * Eigen::Vector3d(0.003, -0.002, 0.01);
    return scene.render(p);
  }
};

TEST(TrackerStart, GivesTheMeshAndFirstResultOfTheOldThreeStepPathSeed51) {
  Scene s;
  const core::RgbdFrame f0 = s.frame(0), f1 = s.frame(1);
  const TrackerOptions o;
  // The old path (as the CLI, the pose experiment and the demo wrote it).
  TrackerOptions old_o = o;
  old_o.segmentation.first_frame_mu_d_m = central_depth_m(f0, support_pixels(f0, old_o.segmentation));
  const cv::Mat mask0 = segment_first_frame(f0, nullptr, old_o.segmentation);
  auto mesh = generate_mesh(mask0, f0.depth_m, f0.camera);
  ASSERT_TRUE(mesh);
  MeshTracker old(*mesh, old_o);
  const TrackFrameResult r0 = old.track(f0);  // segments the first frame a second time
  EXPECT_TRUE(same_mask(r0.mask, mask0 != 0)) << "the second cut of frame 0 differs from the first";

  TrackerStart started = MeshTracker::start(f0, o);
  ASSERT_TRUE(started.tracker);
  MeshTracker& tracker = *started.tracker;
  EXPECT_EQ(tracker.options().segmentation.first_frame_mu_d_m, old_o.segmentation.first_frame_mu_d_m);
  EXPECT_NEAR(tracker.options().segmentation.first_frame_mu_d_m, 1.0, 0.01);  // the sheet, not the wall at 2 m
  EXPECT_EQ(tracker.reference_vertices(), old.reference_vertices());
  EXPECT_EQ(tracker.mesh().faces, old.mesh().faces);
  EXPECT_EQ(tracker.frames_tracked(), 1);
  expect_same_result(started.first, r0);
  EXPECT_EQ(started.first.mu_d_m, old_o.segmentation.first_frame_mu_d_m);
  expect_same_result(tracker.track(f1), old.track(f1));  // and the next frame alike
}

TEST(TrackerStart, AGivenMaskIsUsedAsTheOldPathWithTrackFrameMask) {
  Scene s;
  const core::RgbdFrame f0 = s.frame(0);
  const cv::Mat truth = f0.depth_m < 1.5f;  // the sheet (the wall is at 2 m)
  TrackerOptions o;
  o.segmentation.first_frame_mu_d_m = 0.9;
  TrackerStartOptions so;
  so.mask = truth;
  so.first_frame_mu = TrackerStartOptions::FirstFrameMu::kFromOptions;
  TrackerStart started = MeshTracker::start(f0, o, nullptr, so);
  ASSERT_TRUE(started.tracker);
  EXPECT_EQ(started.tracker->options().segmentation.first_frame_mu_d_m, 0.9);  // kFromOptions keeps it
  auto mesh = generate_mesh(truth, f0.depth_m, f0.camera);
  ASSERT_TRUE(mesh);
  MeshTracker old(*mesh, o);
  expect_same_result(started.first, old.track(f0, truth));
  EXPECT_EQ(started.first.mu_d_m, 0);  // no segmentation ran
}

TEST(TrackerStart, AFirstFrameWithoutAGarmentGivesNoTracker) {
  Scene s;
  const core::RgbdFrame f0 = s.frame(0);
  TrackerStartOptions so;
  so.mask = cv::Mat::zeros(f0.depth_m.size(), CV_8U);
  const TrackerStart started = MeshTracker::start(f0, {}, nullptr, so);
  EXPECT_FALSE(started.tracker);
  EXPECT_TRUE(started.first.lost);
  EXPECT_EQ(cv::countNonZero(started.first.mask), 0);
  EXPECT_EQ(started.first.vertices.cols(), 0);
}

TEST(TrackerStart, AdaptsTheSkinDetectorOnlyWhenAsked) {
  Scene s;
  const core::RgbdFrame f0 = s.frame(0);
  auto skin = std::make_shared<segmentation::SkinDetector>();
  cv::Mat hand = cv::Mat::zeros(f0.depth_m.size(), CV_8U);
  hand(cv::Rect(0, 0, 40, 40)).setTo(255);  // the wall's corner taken for skin: trains the detector
  skin->add_training_image(f0.color, hand);
  ASSERT_TRUE(skin->trained());
  const TrackerStart plain = MeshTracker::start(f0, {}, skin);
  ASSERT_TRUE(plain.tracker);
  EXPECT_EQ(plain.tracker->skin(), skin);
  TrackerStartOptions so;
  so.adapt_skin_weight = 4;
  const TrackerStart adapted = MeshTracker::start(f0, {}, skin, so);
  ASSERT_TRUE(adapted.tracker);
  EXPECT_NE(adapted.tracker->skin(), skin);
}

TEST(TrackerStart, RejectsABadMaskAndBadOptions) {
  Scene s;
  const core::RgbdFrame f0 = s.frame(0);
  TrackerStartOptions so;
  so.mask = cv::Mat::zeros(10, 10, CV_8U);
  EXPECT_THROW(MeshTracker::start(f0, {}, nullptr, so), Error);
  so.mask = cv::Mat::zeros(f0.depth_m.size(), CV_32F);
  EXPECT_THROW(MeshTracker::start(f0, {}, nullptr, so), Error);
  so = {};
  so.adapt_skin_weight = -1;
  EXPECT_THROW(MeshTracker::start(f0, {}, nullptr, so), Error);
  TrackerOptions bad;
  bad.alpha = 0;
  EXPECT_THROW(MeshTracker::start(f0, bad), Error);
}

}  // namespace
}  // namespace clothsense::tracking
