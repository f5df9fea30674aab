// The cloth mask of a real-looking depth image (HeightFromDepthOptions' hysteresis mask): constructed Kinect-like
// depth of a table 1.1 m below the camera with one cloth layer 2 mm thick on it and a folded corner (a second layer)
// on part of it, pixel noise, 1 mm quantisation and holes, every random choice seeded. Ground truth by construction.

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/mask_corners.hpp"
#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

constexpr double kTableDistanceM = 1.1;  // camera centre to the table along the optical axis
constexpr double kThinLayerM = 0.002;    // one thin real cloth layer (a cotton sheet, a T-shirt panel)
constexpr int kHoleRadiusPx = 6;      // two small holes (the smoothing bridges them) ...
constexpr int kBigHoleRadiusPx = 14;  // ... and one it does not: hole filling has to close it

struct NoisyScene {
  core::Camera camera = core::Camera::kinect();
  cv::Mat depth_m;                   // what the sensor gives
  cv::Mat cloth;                     // CV_8U, the true cloth (the pentagon)
  cv::Mat flap;                      // CV_8U, the true second layer
  std::vector<cv::Point> outline;    // the pentagon
  std::vector<cv::Point> holes;      // centres of the depth holes inside the cloth
  cv::Point flap_tip{330, 230};      // the flap's free corner
};

// The pentagon left of the fold line through (470, 230) and (330, 370), its cut corner folded back onto it as the
// triangle (470, 230), (330, 370), (330, 230) (folded_corner_square of height_scenes.hpp at 640x480). The camera
// looks straight down, tilted 0.1 rad about its x axis. Depth noise: N(0, sigma_at_1m · z²), rounded to 1 mm; 1 % of
// the pixels and three discs inside the cloth read 0.
NoisyScene noisy_scene(double sigma_at_1m, std::uint64_t seed, bool with_cloth = true) {
  NoisyScene s;
  s.outline = {{170, 90}, {470, 90}, {470, 230}, {330, 370}, {170, 370}};
  s.cloth = polygon_mask({640, 480}, s.outline);
  s.flap = polygon_mask({640, 480}, {{470, 230}, {330, 370}, {330, 230}}) & s.cloth;
  if (!with_cloth) s.cloth.setTo(0), s.flap.setTo(0);
  s.holes = {{230, 150}, {260, 300}, {400, 150}};
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix() * R;
  T.translation() = Eigen::Vector3d(0, 0, kTableDistanceM * std::cos(0.1));
  core::Rng rng(seed);
  s.depth_m = cv::Mat::zeros(480, 640, CV_32F);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const int layers = (s.cloth.at<std::uint8_t>(y, x) ? 1 : 0) + (s.flap.at<std::uint8_t>(y, x) ? 1 : 0);
      const Eigen::Vector3d ray_c((x - s.camera.cx) / s.camera.fx, (y - s.camera.cy) / s.camera.fy, 1.0);
      const Eigen::Vector3d d = T.linear() * ray_c;
      const double z = (layers * kThinLayerM - T.translation().z()) / d.z();  // ray_c.z = 1: t is the depth
      const double noisy = z + rng.normal(0.0, sigma_at_1m * z * z);
      s.depth_m.at<float>(y, x) = static_cast<float>(std::round(noisy * 1000.0) / 1000.0);
      if (rng.bernoulli(0.01)) s.depth_m.at<float>(y, x) = 0;
    }
  if (with_cloth)
    for (std::size_t i = 0; i < s.holes.size(); ++i)
      cv::circle(s.depth_m, s.holes[i], i == 1 ? kBigHoleRadiusPx : kHoleRadiusPx, cv::Scalar(0), cv::FILLED);
  return s;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

unfolding::HeightImage default_mask(const NoisyScene& s, unfolding::HeightMaskStats* stats = nullptr) {
  return unfolding::height_image_from_depth(s.depth_m, s.camera, unfolding::TablePlaneOptions{}, {}, stats);
}

class NoisyThinLayer : public ::testing::TestWithParam<std::tuple<double, std::uint64_t>> {};

TEST_P(NoisyThinLayer, MaskCoversTheSingleLayerAtIoUAbove0_9) {
  const auto [sigma, seed] = GetParam();
  const NoisyScene s = noisy_scene(sigma, seed);
  unfolding::HeightMaskStats stats;
  const auto img = default_mask(s, &stats);
  EXPECT_GE(iou(img.cloth_mask, s.cloth), 0.9) << "floor sigma " << stats.floor_sigma_m;
  EXPECT_GT(stats.holes_filled_px, 0);  // the big disc at least
  // The holes are cloth again, and the cloth is one region.
  for (const cv::Point& c : s.holes) EXPECT_TRUE(img.cloth_mask.at<std::uint8_t>(c)) << c;
  cv::Mat labels;
  EXPECT_EQ(cv::connectedComponents(img.cloth_mask, labels, 8), 2);
  // [Diss]'s 5 mm threshold sees next to nothing of a 2 mm layer: why the default is not it.
  const auto diss = unfolding::height_image_from_depth(s.depth_m, s.camera, unfolding::TablePlaneOptions{},
                                                       unfolding::HeightFromDepthOptions::diss());
  EXPECT_LT(iou(diss.cloth_mask, s.cloth), 0.5);
}

TEST_P(NoisyThinLayer, CornersLieOnTheOuterOutlineNotOnHoles) {
  const auto [sigma, seed] = GetParam();
  const NoisyScene s = noisy_scene(sigma, seed);
  const auto img = default_mask(s);
  const auto corners = unfolding::find_mask_corners(img.cloth_mask, {});
  ASSERT_FALSE(corners.empty());
  constexpr double kOutlineTolPx = 6;  // the smoothing's 3 px and the opening's 3 px round the outline's corners
  for (const auto& c : corners) {
    const cv::Point2f p(static_cast<float>(c.position_px.x), static_cast<float>(c.position_px.y));
    EXPECT_LE(std::abs(cv::pointPolygonTest(s.outline, p, true)), kOutlineTolPx) << p;
    for (const cv::Point& h : s.holes) EXPECT_GT(cv::norm(cv::Point2d(h) - c.position_px), 2.0 * kBigHoleRadiusPx) << p;
  }
  // The same mask with a hole kept (no filling) still gives no hole corner: the outer contour alone.
  cv::Mat holed = img.cloth_mask.clone();
  cv::circle(holed, {260, 300}, 12, cv::Scalar(0), cv::FILLED);
  for (const auto& c : unfolding::find_mask_corners(holed, {}))
    EXPECT_GT(cv::norm(cv::Point2d(260, 300) - c.position_px), 20.0) << c.position_px;
}

TEST_P(NoisyThinLayer, FoldedSecondLayerIsFoundAndItsFreeCornerGrasped) {
  const auto [sigma, seed] = GetParam();
  const NoisyScene s = noisy_scene(sigma, seed);
  const auto img = default_mask(s);
  const unfolding::UnfoldOptions options;
  unfolding::FlapAnalysis f;
  const auto plan = unfolding::plan_flap(img, seed, options, &f);
  ASSERT_TRUE(f.found) << plan.note;
  EXPECT_LT(f.raised_threshold_m, 2 * kThinLayerM);  // between one and two thin layers
  EXPECT_GT(f.raised_threshold_m, kThinLayerM);
  EXPECT_GE(iou(f.flap, s.flap), 0.6);
  constexpr double kTipTolPx = 12;  // the flap's tip is rounded by the smoothing
  EXPECT_LE(cv::norm(cv::Point2d(f.tip) - cv::Point2d(s.flap_tip)), kTipTolPx) << f.tip;
  ASSERT_TRUE(plan.action);
  // The grasp is on the flap, a tenth of the way from its tip to the fold line (~10 px for this 99 px deep flap).
  EXPECT_LE(cv::norm(cv::Point2d(plan.action->grasp_px) - cv::Point2d(s.flap_tip)), kTipTolPx + 12) << plan.action->grasp_px;
  EXPECT_TRUE(s.flap.at<std::uint8_t>(plan.action->grasp_px));
}

INSTANTIATE_TEST_SUITE_P(KinectNoiseSigma1_5And3mmSeeds1And2, NoisyThinLayer,
                         ::testing::Combine(::testing::Values(0.0015, 0.003), ::testing::Values(1u, 2u)));

TEST(DepthMask, ExactDepthKeepsTheLayerAndABareTableGivesNoCloth) {
  // Depth rounded to 1 mm, no noise: the layer is found.
  const NoisyScene s = noisy_scene(0.0, 1);
  EXPECT_GE(iou(default_mask(s).cloth_mask, s.cloth), 0.9);
  // The table alone at sigma 3 mm: no garment (at most a speck of noise: the hysteresis' strong seeds are 5 floor
  // sigmas up), no error.
  const NoisyScene bare = noisy_scene(0.003, 2, false);
  unfolding::HeightMaskStats stats;
  const auto img = default_mask(bare, &stats);
  EXPECT_LT(cv::countNonZero(img.cloth_mask), 100);
  EXPECT_GT(stats.floor_sigma_m, 0.0);
  unfolding::HeightFromDepthOptions o;
  EXPECT_FALSE(o.validate());
  o.max_hole_fraction = 2;
  EXPECT_TRUE(o.validate());
}

}  // namespace
}  // namespace clothsense::test
