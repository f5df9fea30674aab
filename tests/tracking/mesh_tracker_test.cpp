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
  o.dense.enabled = false;  // [Diss]'s energy and scheme (the dense one: dense_energy_test.cpp)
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
double track_translated_plane(const std::string& variant, std::uint64_t seed,
                              CorrespondenceSource source = CorrespondenceSource::kFeatures) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(seed);
  test::PlanePose pose;
  TrackerOptions o = test_options(variant);
  o.correspondence_source = source;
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

TEST(MeshTracker, FlowCorrespondencesTrackARigidlyTranslatedTexturedPlaneWithin1mmSeed33) {
  constexpr double kTolM = 0.001;  // the 1 mm, as with matched features
  const double worst = track_translated_plane("S+D+C", 33, CorrespondenceSource::kFlow);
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
  TrackerOptions o = test_options("S+D");
  o.predict_translation = false;  // the depth term alone, no centroid prediction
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
  o.predict_translation = false;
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

// Issue 9 regressions: on the simulated shirt the tracker lost the garment whenever it was carried toward or away
// from the camera or turned out of plane. Ground truth here is the rigid motion of an analytic sheet.
double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  return cv::countNonZero(a & b) / std::max(1.0, static_cast<double>(cv::countNonZero(a | b)));
}

TEST(MeshTracker, ASheetTurnedOutOfPlaneAndCarriedTowardTheCameraStaysSegmentedSeed35) {
  // A 50 cm sheet, fronto-parallel at first (as the mesh generator assumes), turns to 45 degrees about the vertical
  // (+-0.18 m of depth) while it approaches by 4 cm a frame. With a fixed sigma_t = 0.15 m the graph cut keeps
  // less and less of it (IoU 0.93, 0.77, 0.68 in the last three frames); sigma_t adapted to the mesh's depth spread
  // keeps all of it.
  test::PlaneScene scene;
  scene.width_m = 0.50;
  scene.wall_depth_m = 2.9;  // a lab wall 1.5 m behind the sheet
  scene.texture = test::PlaneScene::random_texture(35);
  test::PlanePose pose;
  pose.centre_m = Eigen::Vector3d(0, 0, 1.4);
  TrackerOptions o = test_options("S+D+C+B");
  o.segmentation.first_frame_mu_d_m = 1.4;
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const auto r0 = tracker.track(f0);
  constexpr double kMinIou = 0.95;  // the graph cut's boundary may move by a pixel or two on a ~160x200 px mask
  EXPECT_GT(mask_iou(r0.mask, f0.depth_m < 2.0f), kMinIou);
  const Eigen::Matrix3Xd V_ref = r0.vertices;
  const int kFrames = 8;
  for (int t = 1; t <= kFrames; ++t) {
    test::PlanePose now;
    now.centre_m = pose.centre_m + Eigen::Vector3d(0, 0, -0.04 * t);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 4 * t / kFrames, Eigen::Vector3d::UnitY()).toRotationMatrix();
    now.R = R;
    const core::RgbdFrame f = scene.render(now);
    const auto r = tracker.track(f);
    EXPECT_FALSE(r.lost) << "frame " << t;
    EXPECT_GT(mask_iou(r.mask, f.depth_m < 2.0f), kMinIou) << "frame " << t;
    // The mesh follows too: the sheet's rigid motion applied to the first frame's vertices.
    const Eigen::Matrix3Xd truth = (R * (V_ref.colwise() - pose.centre_m)).colwise() + now.centre_m;
    constexpr double kTolM = 0.015;  // measured 4-9 mm: the mesh slides over the turning sheet
    EXPECT_LT(rms(r.vertices, truth), kTolM) << "frame " << t;
  }
}

TEST(MeshTracker, ASheetCarriedAwayFromTheCameraIsNotTakenForALossOfDataSeed36) {
  // From 1.0 m to 1.6 m its pixel area falls to 0.39 of the first frame's, below lost_area_fraction = 0.5;
  // its area in square metres stays the same (pixel areas: the test fails, 0.88 at 1.06 m already).
  test::PlaneScene scene;
  scene.wall_depth_m = 3.0;
  scene.texture = test::PlaneScene::random_texture(36);
  test::PlanePose pose;
  const TrackerOptions o = test_options("S+D+C+B");
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const Eigen::Matrix3Xd V_ref = tracker.track(f0).vertices;
  const Eigen::Vector3d step(0, 0, 0.06);
  for (int t = 1; t <= 10; ++t) {
    pose.centre_m += step;
    const auto r = tracker.track(scene.render(pose));
    ASSERT_FALSE(r.lost) << "frame " << t << ", mask area fraction " << r.mask_area_fraction;
    constexpr double kAreaTol = 0.05;  // contour pixels: ~1 px of a 120-210 px wide mask
    EXPECT_NEAR(r.mask_area_fraction, 1.0, kAreaTol) << "frame " << t;
    constexpr double kTolM = 0.005;  // 1 px is 3 mm at 1.6 m
    EXPECT_LT(rms(r.vertices, V_ref.colwise() + t * step), kTolM) << "frame " << t;
  }
}

TEST(SegmentGarment, KeepsTheRegionOverThePriorNotTheLargest) {
  // A garment in the middle and a larger table below it, both at 1 m in front of a 2.5 m wall (the quick shirt's
  // first frame in issue 9, where the largest region was the table).
  core::RgbdFrame f;
  f.camera = core::Camera::kinect();
  f.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(110, 110, 110));
  f.depth_m = cv::Mat(480, 640, CV_32F, cv::Scalar(2.5f));
  const cv::Rect garment(250, 150, 140, 150), table(40, 340, 560, 140);
  f.depth_m(garment).setTo(1.0f);
  f.depth_m(table).setTo(1.0f);
  f.color(garment).setTo(cv::Scalar(200, 120, 40));
  f.color(table).setTo(cv::Scalar(40, 90, 160));
  GarmentSegmentationOptions o;
  const cv::Mat largest = segment_garment(f, nullptr, o, 1.0);
  EXPECT_EQ(cv::countNonZero(largest(table)), table.area());
  EXPECT_EQ(cv::countNonZero(largest(garment)), 0);
  const cv::Mat kept = segment_garment(f, nullptr, o, 1.0, {}, central_prior(f.depth_m.size()));
  EXPECT_EQ(cv::countNonZero(kept(garment)), garment.area());
  EXPECT_EQ(cv::countNonZero(kept), garment.area());
  EXPECT_THROW(segment_garment(f, nullptr, o, 1.0, {}, cv::Mat(10, 10, CV_8U)), Error);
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

namespace clothsense::tracking {
namespace {

TEST(SegmentFirstFrame, ReCutsKeepAGarmentWhoseTopIsFarBehindItsCentre) {
  // A 0.9 m tall sheet leaning back by 35 degrees: its depth spans 1.0 +- 0.26 m. With [Diss]'s single cut at
  // sigma_t = 0.15 m only |d - mu_d| < 0.125 m is garment; each re-cut reaches 5 cm farther (four are enough).
  test::PlaneScene scene;
  scene.height_m = 0.9;
  scene.width_m = 0.35;
  scene.wall_depth_m = 3.0;
  test::PlanePose pose;
  pose.R = Eigen::AngleAxisd(35.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const core::RgbdFrame f = scene.render(pose);
  const cv::Mat truth = f.depth_m < 2.5f;
  GarmentSegmentationOptions o;
  o.first_frame_mu_d_m = 1.0;
  o.first_frame_refinements = 0;  // [Diss]
  const double single = mask_iou(segment_first_frame(f, nullptr, o), truth);
  o.first_frame_refinements = 4;
  const double refined = mask_iou(segment_first_frame(f, nullptr, o), truth);
  EXPECT_LT(single, 0.8);  // the single cut keeps the middle band only
  EXPECT_GT(refined, 0.95);
}

}  // namespace
}  // namespace clothsense::tracking

namespace clothsense::tracking {
namespace {

// A textured sheet turning in the image plane by `deg_per_frame`; the worst per-frame RMS error [m] against the
// true positions of the first frame's vertices.
double track_turning_plane(bool predict_rigid, double deg_per_frame, std::uint64_t seed) {
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(seed);
  test::PlanePose pose;
  TrackerOptions o = test_options("S+D+C+B");
  o.predict_rigid = predict_rigid;
  const core::RgbdFrame f0 = scene.render(pose);
  MeshTracker tracker = start(f0, o);
  const Eigen::Matrix3Xd V_ref = tracker.track(f0).vertices;
  double worst = 0;
  for (int t = 1; t <= 8; ++t) {
    test::PlanePose now = pose;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(deg_per_frame * t * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    now.R = R;
    const auto r = tracker.track(scene.render(now));
    const Eigen::Matrix3Xd truth = (R * (V_ref.colwise() - pose.centre_m)).colwise() + pose.centre_m;
    worst = std::max(worst, rms(r.vertices, truth));
  }
  return worst;
}

TEST(MeshTracker, RigidPredictionFollowsASheetTurningInThePlaneSeed37) {
  const double plain = track_turning_plane(false, 4.0, 37), rigid = track_turning_plane(true, 4.0, 37);
  // Measured: 24.7 mm without (the smoothness term does not resist rotation, the few correspondences turn the mesh
  // only part of the way each frame), 5.1 mm with.
  constexpr double kRigidTolM = 0.008;
  EXPECT_LT(rigid, kRigidTolM) << "without: " << plain * 1000 << " mm";
  EXPECT_GT(plain, 2 * rigid) << "with: " << rigid * 1000 << " mm";
}

}  // namespace
}  // namespace clothsense::tracking

namespace clothsense::tracking {
namespace {

TEST(AdaptSkin, AGarmentInTheSkinColourRangeIsNoLongerSkinAfterTheFirstFrame) {
  // Trained: skin (tan) against grey; the held garment is the same tan and fills the image's centre.
  const cv::Vec3b tan(120, 160, 210), grey(128, 128, 128);
  auto skin = std::make_shared<segmentation::SkinDetector>();
  cv::Mat train(40, 40, CV_8UC3, cv::Scalar(grey[0], grey[1], grey[2]));
  train(cv::Rect(0, 0, 40, 20)).setTo(cv::Scalar(tan[0], tan[1], tan[2]));
  cv::Mat labels = cv::Mat::zeros(40, 40, CV_8U);
  labels(cv::Rect(0, 0, 40, 20)).setTo(255);
  skin->add_training_image(train, labels);
  test::PlaneScene scene;
  scene.uniform = tan;
  const core::RgbdFrame f = scene.render(test::PlanePose{});
  ASSERT_GT(skin->skin_probability(tan), 0.9);
  const auto adapted = adapt_skin_to_first_frame(skin, f);
  EXPECT_LT(adapted->skin_probability(tan), 0.5);
  EXPECT_GT(skin->skin_probability(tan), 0.9);  // the original is left as it was
  EXPECT_EQ(adapt_skin_to_first_frame(nullptr, f), nullptr);
  EXPECT_THROW(adapt_skin_to_first_frame(skin, f, 0), Error);
}

}  // namespace
}  // namespace clothsense::tracking

namespace clothsense::tracking {
namespace {

TEST(MeshTracker, ADivergedSolveIsDroppedAndThePreviousMeshStands) {
  // An absurd depth weight makes every explicit step overshoot (stiffness lambda_D far above 2 alpha).
  test::PlaneScene scene;
  scene.texture = test::PlaneScene::random_texture(38);
  test::PlanePose pose;
  TrackerOptions o = test_options("S+D");
  o.lambda_d = 1e4;
  o.stable_alpha = false;  // alpha stays 4: the step overshoots by lambda_D / alpha
  const core::RgbdFrame f0 = scene.render(pose);
  TrackerOptions stable = o;
  stable.stable_alpha = true;  // alpha raised to the data stiffness: no overshoot
  MeshTracker tracker = start(f0, o), tracker_stable = start(f0, stable);
  const auto r0 = tracker.track(f0);
  tracker_stable.track(f0);
  // Tilted: the translation prediction cannot take up the change, the depth residuals are centimetres.
  pose.R = Eigen::AngleAxisd(12.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto r1 = tracker.track(scene.render(pose));
  EXPECT_TRUE(r1.diverged);
  EXPECT_TRUE(r1.vertices.allFinite());
  EXPECT_TRUE(r1.vertices == r0.vertices);
  const auto s1 = tracker_stable.track(scene.render(pose));
  EXPECT_FALSE(s1.diverged);
  EXPECT_GE(s1.alpha, 1e4);
  EXPECT_TRUE(s1.vertices.allFinite());
  TrackerOptions bad = o;
  bad.max_frame_motion_m = 0;
  EXPECT_TRUE(bad.validate().has_value());
}

}  // namespace
}  // namespace clothsense::tracking
