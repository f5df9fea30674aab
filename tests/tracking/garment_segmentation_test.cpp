// The per-frame parts of the tracker's segmentation after the first frame (segment_tracked_frame's inputs).

#include "clothsense/tracking/garment_segmentation.hpp"

#include <gtest/gtest.h>

#include "textured_plane_scene.hpp"

namespace clothsense::tracking {
namespace {

// A 3 x 4 grid of vertices 0.1 m apart at depth z [m], centred on the optical axis.
Eigen::Matrix3Xd grid_at(double z, double tilt = 0) {
  Eigen::Matrix3Xd V(3, 12);
  for (int i = 0; i < 12; ++i) {
    const double x = 0.1 * (i % 4) - 0.15, y = 0.1 * (i / 4) - 0.1;
    V.col(i) = Eigen::Vector3d(x, y, z + tilt * x);
  }
  return V;
}

TEST(TrackedSegmentation, RoiIsTheMeshBoxGrownByTheMarginAndClippedToTheImage) {
  test::PlaneScene scene;
  const core::RgbdFrame f = scene.render({});
  const Eigen::Matrix3Xd V = grid_at(1.0);
  const cv::Rect roi = tracked_roi(V, f, 10);
  const Eigen::Vector2d lo = f.camera.project(V.col(0)), hi = f.camera.project(V.col(11));
  EXPECT_EQ(roi.x, static_cast<int>(std::floor(lo.x())) - 10);
  EXPECT_EQ(roi.y, static_cast<int>(std::floor(lo.y())) - 10);
  EXPECT_EQ(roi.br().x, static_cast<int>(std::ceil(hi.x())) + 11);
  EXPECT_EQ(tracked_roi(V, f, 0), cv::Rect());                          // margin 0: the whole image
  EXPECT_EQ(tracked_roi(grid_at(-1.0), f, 10), cv::Rect());  // behind the camera
  EXPECT_EQ(tracked_roi(V, f, 5000), cv::Rect(0, 0, f.depth_m.cols, f.depth_m.rows));
}

TEST(TrackedSegmentation, OptionsWidenSigmaTWithTheMeshDepthSpreadAndDropTheTableOnlyWhileLost) {
  GarmentSegmentationOptions o;
  o.exclude_support = GarmentSegmentationOptions::SupportExclusion::kWhileLost;
  const Eigen::Matrix3Xd flat = grid_at(1.0), tilted = grid_at(1.0, 2.0);  // depths 0.7 .. 1.3 m
  EXPECT_EQ(tracked_frame_options(o, flat, false).graph_cut.sigma_t_m, o.graph_cut.sigma_t_m);  // the floor
  EXPECT_GT(tracked_frame_options(o, tilted, false).graph_cut.sigma_t_m, o.graph_cut.sigma_t_m);
  EXPECT_EQ(tracked_frame_options(o, flat, false).exclude_support, GarmentSegmentationOptions::SupportExclusion::kOff);
  EXPECT_EQ(tracked_frame_options(o, flat, true).exclude_support,
            GarmentSegmentationOptions::SupportExclusion::kWhileLost);
  o.adaptive_sigma_t = false;
  EXPECT_EQ(tracked_frame_options(o, tilted, false).graph_cut.sigma_t_m, o.graph_cut.sigma_t_m);
}

TEST(TrackedSegmentation, MuDIsTheDepthReadUnderTheMeshOrItsMeanOrTheImageMean) {
  test::PlaneScene scene;
  scene.width_m = 1.0, scene.height_m = 0.8;
  const core::RgbdFrame f = scene.render({});  // the sheet at 1.0 m
  const Eigen::Matrix3Xd V = grid_at(1.05);    // the mesh lags 5 cm behind
  GarmentSegmentationOptions o;
  EXPECT_NEAR(tracked_mu_d_m(f, V, o), 1.0, 1e-6);  // the depth under the mesh
  o.mu_from_depth_under_mesh = false;
  EXPECT_NEAR(tracked_mu_d_m(f, V, o), 1.05, 1e-12);  // the mesh's mean depth
  o.mu_from_mesh = false;
  EXPECT_EQ(tracked_mu_d_m(f, V, o), 0);  // [Diss]'s image mean
}

}  // namespace
}  // namespace clothsense::tracking
