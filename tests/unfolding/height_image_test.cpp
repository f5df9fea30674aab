#include "clothsense/unfolding/height_image.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"
#include "support/test_paths.hpp"
#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

using unfolding::TableView;

TEST(TableView, OverheadPixelRoundTripAndAxes) {
  const auto v = TableView::overhead(core::Camera::kinect(), 1.2);
  // The principal point looks at the world origin; image right = +x, image up = +y.
  EXPECT_TRUE(v.pixel_to_world(319.5, 239.5, 0).isApprox(Eigen::Vector3d(0, 0, 0), 1e-12));
  const Eigen::Vector3d p = v.pixel_to_world(419.5, 139.5, 0);
  EXPECT_NEAR(p.x(), 100 * 1.2 / 525, 1e-12);
  EXPECT_NEAR(p.y(), 100 * 1.2 / 525, 1e-12);
  // A point 0.1 m above the table is 1.1 m from the camera.
  const Eigen::Vector3d q = v.pixel_to_world(419.5, 139.5, 0.1);
  EXPECT_NEAR(q.x(), 100 * 1.1 / 525, 1e-12);
  EXPECT_NEAR(q.z(), 0.1, 1e-12);
  const Eigen::Vector2d back = v.world_to_pixel(q);
  EXPECT_NEAR(back.x(), 419.5, 1e-9);
  EXPECT_NEAR(back.y(), 139.5, 1e-9);
  EXPECT_THROW(v.pixel_to_world(10, 10, 1.5), Error);  // above the camera
  const auto o = TableView::orthographic(320, 280, 0.002);
  EXPECT_TRUE(o.pixel_to_world(159.5, 139.5, 0.01).isApprox(Eigen::Vector3d(0, 0, 0.01), 1e-12));
  EXPECT_TRUE(o.world_to_pixel(o.pixel_to_world(3, 7, 0)).isApprox(Eigen::Vector2d(3, 7), 1e-12));
}

// A depth image of a tilted table seen from ~1 m with a 30 x 30 cm box 4 cm high on it.
struct TiltedScene {
  core::Camera camera = core::Camera::kinect();
  Eigen::Isometry3d T_world_camera;
  cv::Mat depth_m, true_height;
};
TiltedScene tilted_scene() {
  TiltedScene s;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // looking straight down ...
  T.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix() * R;  // ... tilted 0.2 rad
  T.translation() = Eigen::Vector3d(0.05, -0.1, 1.0);
  s.T_world_camera = T;
  s.depth_m = cv::Mat::zeros(480, 640, CV_32F);
  s.true_height = cv::Mat::zeros(480, 640, CV_32F);
  const Eigen::Vector3d o = T.translation();
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const Eigen::Vector3d ray_c((x - s.camera.cx) / s.camera.fx, (y - s.camera.cy) / s.camera.fy, 1.0);
      const Eigen::Vector3d d = T.linear() * ray_c;
      double t = -o.z() / d.z();  // hits the table z = 0
      Eigen::Vector3d p = o + t * d;
      double h = 0;
      const double tb = (0.04 - o.z()) / d.z();  // the box top z = 0.04
      const Eigen::Vector3d pb = o + tb * d;
      if (std::abs(pb.x()) < 0.15 && std::abs(pb.y()) < 0.15) t = tb, p = pb, h = 0.04;
      s.depth_m.at<float>(y, x) = static_cast<float>(t);  // ray_c has z = 1, so t is the depth z
      s.true_height.at<float>(y, x) = static_cast<float>(h);
    }
  return s;
}

TEST(HeightImage, KnownPoseGivesTrueHeights) {
  const auto s = tilted_scene();
  // [Diss]'s threshold mask keeps the raw heights.
  const auto img = unfolding::height_image_from_depth(s.depth_m, s.camera, s.T_world_camera,
                                                      unfolding::HeightFromDepthOptions::diss());
  EXPECT_EQ(cv::countNonZero(img.cloth_mask & ~(s.true_height > 0)), 0);  // only the box is above the table
  // The box's top (minus the opening at its rim) is cloth at 4 cm.
  double err = cv::norm(img.height_m, s.true_height, cv::NORM_INF, img.cloth_mask);
  EXPECT_LT(err, 1e-5);  // float depth, metres
  EXPECT_GT(cv::countNonZero(img.cloth_mask), 0.95 * cv::countNonZero(s.true_height > 0));
  // The default (hysteresis) mask smooths the heights: exact inside the box's top, the box's 4 cm step spread over
  // about 3 sigma of the smoothing at its rim.
  const auto def = unfolding::height_image_from_depth(s.depth_m, s.camera, s.T_world_camera);
  const int spread_px = static_cast<int>(std::ceil(3 * unfolding::HeightFromDepthOptions{}.smoothing_sigma_px));
  cv::Mat box_out, box_in;
  const cv::Mat box = s.true_height > 0;
  cv::dilate(box, box_out, cv::Mat(), {-1, -1}, spread_px);
  cv::erode(box, box_in, cv::Mat(), {-1, -1}, spread_px);
  EXPECT_EQ(cv::countNonZero(def.cloth_mask & ~box_out), 0);
  EXPECT_EQ(cv::countNonZero(box & ~def.cloth_mask), 0);
  EXPECT_LT(cv::norm(def.height_m, s.true_height, cv::NORM_INF, box_in), 1e-4);
  EXPECT_DOUBLE_EQ(def.smoothing_sigma_px, unfolding::HeightFromDepthOptions{}.smoothing_sigma_px);
}

TEST(HeightImage, FittedTablePlaneSeed1RemovesTheTable) {
  const auto s = tilted_scene();
  const auto fit = unfolding::fit_table_plane(s.depth_m, s.camera, {});
  ASSERT_TRUE(fit);
  // The true table normal in the camera frame is the world z axis seen from the camera.
  const Eigen::Vector3d n_true = s.T_world_camera.linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(fit->normal_camera.dot(n_true), std::cos(1e-4));
  const auto img = unfolding::height_image_from_depth(s.depth_m, s.camera, unfolding::TablePlaneOptions{},
                                                      unfolding::HeightFromDepthOptions::diss());
  constexpr double kHeightTolM = 1e-4;  // exact synthetic depth: only the fit's float round-off
  EXPECT_LT(cv::norm(img.height_m, s.true_height, cv::NORM_INF, img.cloth_mask), kHeightTolM);
  EXPECT_GT(cv::countNonZero(img.cloth_mask), 0.95 * cv::countNonZero(s.true_height > 0));
  // A plane with nothing on it: no cloth; an image without a plane: no fit.
  cv::Mat noise(480, 640, CV_32F);
  cv::randu(noise, 0.5, 3.0);
  EXPECT_FALSE(unfolding::fit_table_plane(noise, s.camera, {}));
  EXPECT_THROW(unfolding::height_image_from_depth(noise, s.camera, unfolding::TablePlaneOptions{}), Error);
  EXPECT_THROW(unfolding::fit_table_plane(cv::Mat::zeros(10, 10, CV_32F), s.camera, {}), Error);
}

TEST(HeightImage, PngRoundTripKeepsHeightsAndMask) {
  const FlapScene s = folded_corner_square();
  const auto dir = fresh_temp_dir("png");
  const std::string path = (dir / "h.png").string();
  unfolding::write_height_png(path, s.image);
  const auto back = unfolding::read_height_png(path, s.image.view);
  EXPECT_EQ(cv::countNonZero(back.cloth_mask != s.image.cloth_mask), 0);
  constexpr double kQuantM = 0.5 / unfolding::kHeightPngUnitsPerMetre;  // rounding to 0.1 mm units
  EXPECT_LE(cv::norm(back.height_m, s.image.height_m, cv::NORM_INF), kQuantM + 1e-9);
  // Default view: orthographic, 1 mm pixels.
  const auto def = unfolding::read_height_png(path);
  EXPECT_TRUE(def.view.is_orthographic());
  EXPECT_DOUBLE_EQ(def.view.pixel_size_m, 0.001);
  // An 8-bit image is not a height PNG; a missing file names itself.
  cv::imwrite((dir / "eight.png").string(), cv::Mat::zeros(4, 4, CV_8U));
  EXPECT_THROW(unfolding::read_height_png((dir / "eight.png").string()), Error);
  try {
    unfolding::read_height_png((dir / "none.png").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace clothsense::test
