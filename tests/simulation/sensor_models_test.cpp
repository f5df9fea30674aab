// Sensor model tests: Kinect noise σ(z), holes, quantisation, determinism, PNG round trip; stereo
// disparity d = f·B/z and the photometric difference; side view silhouettes.

#include "clothsense/simulation/sensor_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "clothsense/core/frame_io.hpp"
#include "support/test_paths.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;

namespace {

sim::RenderObject fronto_plane(double z_cam, double size, std::uint8_t id, const cv::Vec3b& color = {90, 140, 190}) {
  // Overhead camera at height H looks down: a table-parallel plane at height H - z_cam.
  sim::RenderObject o;
  o.mesh = sim::make_plane_mesh(size, size, 2, 2, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 3.0 - z_cam)));
  o.mesh.uvs.clear();
  o.color = color;
  o.instance_id = id;
  return o;
}
const Eigen::Isometry3d kCam = sim::overhead_pose(0, 0, 3.0);

double measured_sigma(double z, std::uint64_t seed) {
  sim::RenderScene scene;
  scene.objects.push_back(fronto_plane(z, 20.0, 1));
  sim::Renderer renderer;
  sim::KinectOptions o;
  cs::core::Rng rng(seed);
  const auto cap = sim::capture_rgbd(renderer, scene, kCam, o, rng);
  double s = 0, s2 = 0;
  int n = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const float zm = cap.frame.depth_m.at<float>(y, x);
      if (zm <= 0) continue;
      const double e = zm - cap.truth.depth_m.at<float>(y, x);
      s += e;
      s2 += e * e;
      ++n;
    }
  EXPECT_GT(n, 600 * 400);
  const double mean = s / n;
  return std::sqrt(s2 / n - mean * mean);
}

}  // namespace

TEST(KinectModel, AxialSigmaAt1mAnd2mMatchesParameters_Seed7) {
  // Measured error = Gaussian σ(z) = 1.4 mm · z² plus 1 mm rounding (variance q²/12).
  constexpr double kRelTol = 0.10;  // issue 4: within 10 %
  const sim::KinectOptions o;
  for (double z : {1.0, 2.0}) {
    const double sigma = sim::kinect_axial_sigma_m(o, z);
    const double expected = std::sqrt(sigma * sigma + o.quantisation_m * o.quantisation_m / 12.0);
    const double got = measured_sigma(z, 7);
    EXPECT_NEAR(got / expected, 1.0, kRelTol) << "z = " << z << " m: measured " << got << " expected " << expected;
    EXPECT_NEAR(got / sigma, 1.0, kRelTol) << "z = " << z << " m against σ(z) itself";
  }
}

TEST(KinectModel, NoiseOffGivesQuantisedTruthAndHoles) {
  sim::RenderScene scene;
  scene.objects.push_back(fronto_plane(1.5, 20.0, 1));     // background at 1.5 m
  scene.objects.push_back(fronto_plane(1.0, 0.3, 2));      // a square 0.5 m in front
  sim::Renderer renderer;
  sim::KinectOptions o;
  o.noise = false;
  cs::core::Rng rng(1);
  const auto cap = sim::capture_rgbd(renderer, scene, kCam, o, rng);
  const cv::Mat& d = cap.frame.depth_m;
  EXPECT_FLOAT_EQ(d.at<float>(240, 320), 1.0f);
  EXPECT_FLOAT_EQ(d.at<float>(10, 10), 1.5f);
  EXPECT_EQ(cap.frame.color.at<cv::Vec3b>(10, 10), cap.truth.color.at<cv::Vec3b>(10, 10));
  // Edge holes: along the square's border (its edge at x = ±0.15 m, 1 m away → 320 ± 78.75 px)
  // some pixel of every row crossing it has no reading.
  int rows_with_hole = 0;
  for (int y = 200; y < 280; ++y) {
    bool hole = false;
    for (int x = 235; x <= 245; ++x) hole |= d.at<float>(y, x) == 0.0f;
    rows_with_hole += hole;
  }
  EXPECT_EQ(rows_with_hole, 80);
  EXPECT_EQ(cap.mask.at<std::uint8_t>(240, 320), 2);
}

TEST(KinectModel, InvalidBelowMinimumRangeAndAtGrazingAngles) {
  sim::Renderer renderer;
  sim::KinectOptions o;
  o.noise = false;
  cs::core::Rng rng(1);
  sim::RenderScene near;
  near.objects.push_back(fronto_plane(0.45, 20.0, 1));
  EXPECT_EQ(cv::countNonZero(sim::capture_rgbd(renderer, near, kCam, o, rng).frame.depth_m), 0);
  // A plane seen at 85° from its normal: every reading is missing.
  sim::RenderScene grazing;
  sim::RenderObject p;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(85.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 1.5);
  p.mesh = sim::make_plane_mesh(10, 10, 4, 4, T);
  grazing.objects.push_back(p);
  const auto cap = sim::capture_rgbd(renderer, grazing, kCam, o, rng);
  const cv::Mat centre = cap.frame.depth_m(cv::Rect(300, 220, 40, 40));
  EXPECT_GT(cv::countNonZero(cap.truth.depth_m(cv::Rect(300, 220, 40, 40))), 1500);
  EXPECT_EQ(cv::countNonZero(centre), 0);
}

TEST(KinectModel, SameSeedSameBytes_Seed11) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(3, 3, 2));
  scene.objects.push_back(fronto_plane(2.2, 0.5, 1));
  sim::Renderer renderer;
  const sim::KinectOptions o;
  cs::core::Rng a(11), b(11), c(12);
  const auto fa = sim::capture_rgbd(renderer, scene, kCam, o, a).frame;
  const auto fb = sim::capture_rgbd(renderer, scene, kCam, o, b).frame;
  const auto fc = sim::capture_rgbd(renderer, scene, kCam, o, c).frame;
  EXPECT_EQ(cv::norm(fa.depth_m, fb.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.color, fb.color, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.depth_m, fc.depth_m, cv::NORM_INF), 0.0);
}

TEST(KinectModel, DepthPngRoundTripWithinQuantisation_Seed3) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(3, 3, 2));
  scene.objects.push_back(fronto_plane(2.0, 0.6, 1));
  sim::Renderer renderer;
  sim::KinectOptions o;
  o.noise = false;
  cs::core::Rng rng(3);
  const auto cap = sim::capture_rgbd(renderer, scene, kCam, o, rng);
  const std::string dir = std::string(CLOTHSENSE_TEST_TMP_DIR) + "/sensor_png_roundtrip";
  std::filesystem::create_directories(dir);
  cs::core::write_frame(dir, 0, cap.frame);
  const cs::core::RgbdFrame back =
      cs::core::read_frame_pair(dir + "/000000.color.png", dir + "/000000.depth.png", cap.frame.camera);
  constexpr double kQuantTolM = 0.0005 + 1e-6;  // half of the 1 mm step + float rounding
  int compared = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const float r = back.depth_m.at<float>(y, x);
      EXPECT_EQ(r == 0.0f, cap.frame.depth_m.at<float>(y, x) == 0.0f);
      if (r == 0.0f) continue;
      ASSERT_NEAR(r, cap.truth.depth_m.at<float>(y, x), kQuantTolM);
      ++compared;
    }
  EXPECT_GT(compared, 250000);
  EXPECT_EQ(cv::norm(back.color, cap.frame.color, cv::NORM_INF), 0.0);
}

TEST(StereoModel, DisparityIsFocalTimesBaselineOverDepth) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(4, 4, 5));
  scene.objects.push_back(fronto_plane(2.6, 0.5, 1));
  sim::Renderer renderer;
  sim::StereoOptions o;
  cs::core::Rng rng(2);
  const sim::StereoPair p = sim::capture_stereo(renderer, scene, kCam, o, rng);
  // Oracle independent of the formula: project the left pixel's world point into the right camera.
  const Eigen::Isometry3d T_world_right = kCam * Eigen::Translation3d(o.baseline_m, 0, 0);
  double worst = 0;
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 7) {
      const float z = p.depth_m.at<float>(y, x);
      ASSERT_GT(z, 0.0f);
      const float d = p.disparity_px.at<float>(y, x);
      EXPECT_NEAR(d * z, o.camera.fx * o.baseline_m, 1e-5);
      const Eigen::Vector3d pw = kCam * o.camera.back_project(x, y, z);
      const Eigen::Vector2d right = o.camera.project(T_world_right.inverse() * pw);
      worst = std::max(worst, std::abs((x - right.x()) - d));
      EXPECT_NEAR(right.y(), y, 1e-6);  // rectified: same row
    }
  EXPECT_LT(worst, 1e-4);
}

TEST(StereoModel, RightCameraHasGainAndOffset) {
  sim::RenderScene scene;
  scene.objects.push_back(fronto_plane(1.5, 20.0, 1, {60, 100, 140}));
  sim::Renderer renderer;
  sim::StereoOptions o;
  o.noise = false;
  cs::core::Rng rng(2);
  const sim::StereoPair p = sim::capture_stereo(renderer, scene, kCam, o, rng);
  const cv::Vec3b l = p.left.at<cv::Vec3b>(240, 320), r = p.right.at<cv::Vec3b>(240, 320);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r[c], o.right_gain * l[c] + o.right_offset, 0.51);
}

TEST(SideCamera, SilhouetteOfAHangingSheetInFrontOfPlainBackdrop) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(1, 1, 1));
  sim::RenderObject sheet;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // vertical, facing x
  T.translation() = Eigen::Vector3d(2.0, 0.0, 1.0);
  sheet.mesh = sim::make_plane_mesh(0.5, 0.4, 4, 4, T);
  sheet.instance_id = 3;
  scene.objects.push_back(sheet);
  sim::Renderer renderer;
  sim::SideCameraOptions o;
  o.noise = false;
  cs::core::Rng rng(1);
  const sim::SideView v = sim::capture_side_view(renderer, scene, {2.0, 0.0, 1.0}, 0.0, o, rng);
  // A 0.4 m × 0.5 m sheet at 1.6 m: (0.4·525/1.6) × (0.5·525/1.6) ≈ 131 × 164 px.
  const int area = cv::countNonZero(v.silhouette);
  EXPECT_NEAR(area, 131.25 * 164.06, 0.03 * 131.25 * 164.06);
  EXPECT_EQ(v.mask.at<std::uint8_t>(240, 320), 3);
  EXPECT_EQ(v.mask.at<std::uint8_t>(20, 20), sim::kMaskBackground);
  EXPECT_EQ(v.color.at<cv::Vec3b>(20, 20), v.background.at<cv::Vec3b>(20, 20));
  // Seen edge-on after a 90° turn, the sheet is almost invisible.
  const sim::SideView side = sim::capture_side_view(renderer, scene, {2.0, 0.0, 1.0}, M_PI / 2, o, rng);
  EXPECT_LT(cv::countNonZero(side.silhouette), area / 20);
}

namespace {
// A flat plane of one colour 1.5 m in front of kCam, lit head-on so that it renders as exactly that colour.
sim::RenderScene head_on_plane(const cv::Vec3b& color) {
  sim::RenderScene scene;
  scene.objects.push_back(fronto_plane(1.5, 20.0, 1, color));
  scene.light.to_light_world = Eigen::Vector3d::UnitZ();
  scene.light.ambient = 0.5;
  scene.light.diffuse = 0.5;
  return scene;
}
}  // namespace

TEST(KinectModel, ColourNoiseIsTheRoundedGaussian_Seed13) {
  // A flat grey plane lit head-on: every pixel's true colour is v = 128 in each channel; the noisy colour is
  // v + round(σz). Oracle: P(k) = Φ((k + ½)/σ) − Φ((k − ½)/σ) for the 921 600 channel values, each class
  // within 4 binomial standard deviations, and the variance σ² + 1/12 (Sheppard's correction).
  const sim::RenderScene scene = head_on_plane({128, 128, 128});
  sim::Renderer renderer;
  sim::KinectOptions o;
  o.color_noise_sigma = 3.0;
  cs::core::Rng rng(13);
  const auto cap = sim::capture_rgbd(renderer, scene, kCam, o, rng);
  ASSERT_EQ(cap.truth.color.at<cv::Vec3b>(240, 320), cv::Vec3b(128, 128, 128));
  std::vector<double> counts(61, 0.0);
  double n = 0, s = 0, s2 = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      for (int c = 0; c < 3; ++c) {
        const int k = cap.frame.color.at<cv::Vec3b>(y, x)[c] - cap.truth.color.at<cv::Vec3b>(y, x)[c];
        ASSERT_LE(std::abs(k), 30);
        counts[k + 30] += 1;
        n += 1;
        s += k;
        s2 += double(k) * k;
      }
  const double sigma = o.color_noise_sigma;
  auto Phi = [&](double v) { return 0.5 * std::erfc(-v / (sigma * std::sqrt(2.0))); };
  for (int k = -12; k <= 12; ++k) {
    const double p = Phi(k + 0.5) - Phi(k - 0.5);
    EXPECT_NEAR(counts[k + 30], n * p, 4 * std::sqrt(n * p * (1 - p)) + 1) << "k = " << k;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(var, sigma * sigma + 1.0 / 12, 0.05);  // sd of the variance estimate ≈ 0.013
}

TEST(KinectModel, ColourNoiseSaturatesAtBlackAndWhite_Seed2) {
  const sim::RenderScene scene = head_on_plane({0, 255, 0});
  sim::Renderer renderer;
  sim::KinectOptions o;
  cs::core::Rng rng(2);
  const auto cap = sim::capture_rgbd(renderer, scene, kCam, o, rng);
  // Half of the noise pushes below 0 or above 255 and is clipped: the mean moves inwards by σ/√(2π).
  constexpr double kShiftTol = 0.05;
  const cv::Scalar mean = cv::mean(cap.frame.color);
  const double shift = o.color_noise_sigma / std::sqrt(2 * M_PI);
  EXPECT_NEAR(mean[0], shift, kShiftTol);
  EXPECT_NEAR(mean[1], 255 - shift, kShiftTol);
}

TEST(KinectModel, SameBytesAtOneAndTwoRenderThreads_Seed21) {
  sim::RenderScene scene;
  scene.objects.push_back(sim::make_table(3, 3, 2));
  scene.objects.push_back(fronto_plane(2.2, 0.5, 1));
  for (const auto& c : sim::make_hand({0.1, -0.1, 1.2}, {1.0, 0.3, 0.4})) scene.capsules.push_back(c);
  sim::RenderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const sim::Renderer r1(one), r2(two);
  const sim::KinectOptions o;
  cs::core::Rng a(21), b(21);
  const auto fa = sim::capture_rgbd(r1, scene, kCam, o, a);
  const auto fb = sim::capture_rgbd(r2, scene, kCam, o, b);
  EXPECT_EQ(cv::norm(fa.frame.depth_m, fb.frame.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.frame.color, fb.frame.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.mask, fb.mask, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.next_u64(), b.next_u64());  // the caller's stream moved on by the same draws
}
