#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "textured_plane_scene.hpp"

namespace clothsense::tracking {
namespace {

double rms(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return std::sqrt((a - b).colwise().squaredNorm().mean());
}

TrackerOptions test_options(const std::string& variant) {
  TrackerOptions o;
  o.variant = EnergyVariant::parse(variant);
  o.segmentation.first_frame_mu_d_m = 1.0;  // the wall fills most of the image: [Diss]'s image mean would be ~1.7 m
  return o;
}

MeshTracker start(const core::RgbdFrame& f0, const TrackerOptions& o) {
  const cv::Mat mask = segment_garment(f0, nullptr, o.segmentation, o.segmentation.first_frame_mu_d_m);
  auto mesh = generate_mesh(mask, f0.depth_m, f0.camera);
  if (!mesh) throw Error("test", "no mesh");
  return MeshTracker(*mesh, o);
}

// Tracks a textured plane translated rigidly by `step` per frame; returns the worst per-frame RMS error [m]
// against the true position of the point each vertex was placed on in the first frame.
double track_translated_plane(const std::string& variant, std::uint64_t seed) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(seed);
  test::PlanePose pose;
  const TrackerOptions o = test_options(variant);
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const auto r0 = tracker.track(f0);
  EXPECT_FALSE(r0.lost);
  const Eigen::Matrix3Xd V_ref = r0.vertices;  // where each vertex was placed on the plane
  const Eigen::Vector3d step(0.003, -0.002, 0.0);  // [m] per frame (~1.6 px at 1 m)
  double worst_rms = 0;
  for (int t = 1; t <= 8; ++t) {
    pose.centre_m += step;
    const auto r = tracker.track(scene.render(pose));
    EXPECT_FALSE(r.lost) << "frame " << t;
    EXPECT_GT(r.correspondences, 20) << "frame " << t;
    worst_rms = std::max(worst_rms, rms(r.vertices, V_ref.colwise() + t * step));
  }
  return worst_rms;
}

TEST(MeshTracker, RigidlyTranslatedTexturedPlaneIsTrackedWithin1mmSeed31) {
  // S+D+C: the correspondence term carries the lateral motion, the depth term the z.
  constexpr double kTolM = 0.001;  // the 1 mm
  const double worst = track_translated_plane("S+D+C", 31);
  EXPECT_LT(worst, kTolM) << "worst per-frame RMS " << worst * 1000 << " mm";
}

TEST(MeshTracker, FullEnergyTracksATranslatedTexturedPlaneWithin2mmSeed32) {
  // S+D+C+B: the boundary term pulls the boundary vertices (which overhang the silhouette: triangles with
  // more than 10 % object are kept) toward contour pixels, quantised to 1 px = 1.9 mm at 1 m.
  constexpr double kTolM = 0.002;
  const double worst = track_translated_plane("S+D+C+B", 32);
  EXPECT_LT(worst, kTolM) << "worst per-frame RMS " << worst * 1000 << " mm";
}

TEST(MeshTracker, TexturelessSheetMovedTowardTheCameraIsFollowedByDepthAlone) {
  test::PlaneScene scene;  // uniform colour: no features
  test::PlanePose pose;
  const TrackerOptions o = test_options("S+D");
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const Eigen::Matrix3Xd V_ref = tracker.track(f0).vertices;
  const Eigen::Vector3d step(0, 0, -0.01);  // 1 cm per frame toward the camera
  for (int t = 1; t <= 10; ++t) {
    pose.centre_m += step;
    const auto r = tracker.track(scene.render(pose));
    ASSERT_FALSE(r.lost) << "frame " << t;
    const Eigen::Matrix3Xd truth = V_ref.colwise() + t * step;
    // Vertices on the sheet follow it in z exactly; those hanging over its edge follow through smoothness.
    constexpr double kTolM = 0.001;
    EXPECT_LT(rms(r.vertices, truth), kTolM) << "frame " << t;
    EXPECT_NEAR(r.vertices.row(2).mean(), 1.0 + t * step.z(), kTolM);
  }
}

TEST(MeshTracker, WithoutTheDepthTermATexturelessSheetIsNotFollowed) {
  // The converse of the test above: S alone has no data, so the sheet's approach is missed (the test can fail).
  test::PlaneScene scene;
  test::PlanePose pose;
  TrackerOptions o = test_options("S+D");
  o.lambda_d = 0;
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const Eigen::Matrix3Xd V_ref = tracker.track(f0).vertices;
  pose.centre_m.z() -= 0.05;
  const auto r = tracker.track(scene.render(pose));
  EXPECT_GT(rms(r.vertices, V_ref.colwise() + Eigen::Vector3d(0, 0, -0.05)), 0.04);
}

TEST(MeshTracker, CanonicalModelIsPlacedOnATiltedTurnedPlane) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(33);
  test::PlanePose pose;
  const TrackerOptions o = test_options("S+D+B");
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const Eigen::Matrix3Xd V_ref = tracker.track(f0).vertices;
  // The plane turned 20 degrees in-plane, tilted 25 degrees about x, and moved.
  test::PlanePose moved;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(0.44, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  moved.R = R;
  moved.centre_m = Eigen::Vector3d(0.05, 0.02, 1.1);
  const core::RgbdFrame f1 = scene.render(moved);
  const cv::Mat mask = segment_garment(f1, nullptr, o.segmentation, 1.1);
  const auto V = tracker.place_canonical_model(f1, mask);
  ASSERT_TRUE(V);
  const Eigen::Vector3d c_ref = V_ref.rowwise().mean();
  const Eigen::Matrix3Xd truth = (R * (V_ref.colwise() - c_ref)).colwise() + (moved.centre_m + (c_ref - pose.centre_m));
  // Least-squares plane + principal axis: the pose is recovered to within a few centimetres over a 40 cm sheet
  // (the visible part's centroid and axes are biased by the mesh overhanging the sheet's edges).
  constexpr double kTolM = 0.02;
  EXPECT_LT(rms(*V, truth), kTolM);
}

TEST(MeshTracker, LossOfDataIsDetectedAndTheMeshReinitialised) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(34);
  test::PlanePose pose;
  TrackerOptions o = test_options("S+D+C+B");
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  tracker.track(f0);
  // The sheet collapses to a small patch (released), then reappears turned in-plane by 30 degrees.
  test::PlaneScene small = scene;
  small.width_m = 0.12;
  small.height_m = 0.10;
  const auto lost = tracker.track(small.render(pose));
  EXPECT_TRUE(lost.lost);
  test::PlanePose turned;
  turned.R = Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto back = tracker.track(scene.render(turned));
  EXPECT_FALSE(back.lost);
  EXPECT_TRUE(back.reinitialised);
  EXPECT_GT(back.visible_fraction, 0.8);
}

TEST(TrackerOptions, ValidateRejectsBadValues) {
  TrackerOptions o;
  o.alpha = 0;
  EXPECT_TRUE(o.validate());
  EXPECT_THROW(EnergyVariant::parse("S+X"), Error);
  EXPECT_EQ(EnergyVariant::parse("S+D+C+B").name(), "S+D+C+B");
  EXPECT_EQ(EnergyVariant::parse("S+D+B").name(), "S+D+B");
}

}  // namespace
}  // namespace clothsense::tracking
