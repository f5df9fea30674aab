// [Diss Table 5.1]'s scores on a constructed frame: a flat sheet 1 m in front of the camera, its mesh moved by a
// known offset, so that every error is known in closed form.

#include "pose_scoring.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace clothsense::experiments {
namespace {

constexpr double kZ = 1.0;        // the sheet's depth [m]
constexpr double kHalf = 0.1;     // half its side [m]
constexpr double kOffset = 0.01;  // the mesh's shift [m]
constexpr double kTol = 1e-9;     // exact arithmetic up to rounding
constexpr int kGarment = 1;

// A 3 x 3 grid of vertices on the plane z = kZ, x, y in [-kHalf, kHalf]; eight triangles.
groundtruth::TrueSurface sheet() {
  std::vector<Eigen::Vector3d> v;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) v.emplace_back(kHalf * (x - 1), kHalf * (y - 1), kZ);
  std::vector<std::array<int, 3>> f;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const int i = 3 * y + x;
      f.push_back({i, i + 1, i + 3});
      f.push_back({i + 1, i + 4, i + 3});
    }
  return groundtruth::TrueSurface(std::move(v), std::move(f), "test sheet");
}

struct Scene {
  groundtruth::TrueSurface truth = sheet();
  core::RgbdFrame frame;
  cv::Mat gt_mask;
  std::vector<groundtruth::SurfacePoint> anchors;
  std::vector<char> boundary = {1, 1, 1, 1, 0, 1, 1, 1, 1};  // every vertex but the centre
  Scene() {
    frame.depth_m = cv::Mat(frame.camera.height, frame.camera.width, CV_32F, cv::Scalar(kZ));
    gt_mask = cv::Mat(frame.camera.height, frame.camera.width, CV_8U, cv::Scalar(kGarment));
    for (const auto& p : truth.v) anchors.push_back(groundtruth::nearest_on_surface(p, truth));
  }
  Eigen::Matrix3Xd moved(const Eigen::Vector3d& d) const {
    Eigen::Matrix3Xd V(3, static_cast<Eigen::Index>(truth.v.size()));
    for (std::size_t i = 0; i < truth.v.size(); ++i) V.col(static_cast<Eigen::Index>(i)) = truth.v[i] + d;
    return V;
  }
};

TEST(PoseScoring, MeshShiftedInPlaneBy1cmGivesTheProjectedShiftAsError) {
  const Scene sc;
  PoseScore score;
  const FrameError fe =
      score_frame(sc.moved({kOffset, 0, 0}), sc.anchors, sc.truth, sc.frame, sc.gt_mask, kGarment, sc.boundary, score);
  // Every vertex is viewed; its image error is fx * offset / z = 5.25 px, its 3-D error the offset.
  const double e_px = sc.frame.camera.fx * kOffset / kZ;
  EXPECT_EQ(fe.n, 9);
  EXPECT_NEAR(fe.se_px, 9 * e_px * e_px, kTol);
  const nlohmann::json j = score.to_json();
  EXPECT_NEAR(j["mse_all_px2"].get<double>(), e_px * e_px, kTol);  // 27.5625 px²
  EXPECT_NEAR(j["mse_boundary_px2"].get<double>(), e_px * e_px, kTol);
  EXPECT_NEAR(j["viewed_pct"].get<double>(), 100.0, kTol);
  EXPECT_NEAR(j["rmse_3d_mm"].get<double>(), 1000 * kOffset, 1e-6);
  // Sliding along the sheet does not count toward the surface error: only the three vertices pushed past the
  // sheet's right edge are off it, each by the offset (their nearest point is on the edge).
  EXPECT_NEAR(j["mse_surface_px2"].get<double>(), 3.0 / 9.0 * e_px * e_px, kTol);
  EXPECT_NEAR(j["rmse_surface_mm"].get<double>(), 1000 * kOffset * std::sqrt(3.0 / 9.0), 1e-6);
}

TEST(PoseScoring, MeshMovedTowardTheCameraIsOffTheSurfaceByTheOffset) {
  const Scene sc;
  PoseScore score;
  score_frame(sc.moved({0, 0, -kOffset}), sc.anchors, sc.truth, sc.frame, sc.gt_mask, kGarment, sc.boundary, score);
  const nlohmann::json j = score.to_json();
  EXPECT_NEAR(j["rmse_3d_mm"].get<double>(), 1000 * kOffset, 1e-6);
  EXPECT_NEAR(j["rmse_surface_mm"].get<double>(), 1000 * kOffset, 1e-6);
  // Vertex (x, y, z - d) projects to c + f (x, y) / (z - d): off by f |(x, y)| d / (z (z - d)) from the truth.
  double se = 0;
  for (const auto& p : sc.truth.v) {
    const double k = sc.frame.camera.fx * kOffset / (kZ * (kZ - kOffset));
    se += k * k * (p.x() * p.x() + p.y() * p.y());
  }
  EXPECT_NEAR(j["mse_all_px2"].get<double>(), se / 9, 1e-9);
}

TEST(PoseScoring, HiddenAndOffGarmentPointsAreNotViewed) {
  Scene sc;
  // Something 10 cm in front of the sheet at the centre vertex, and the top-left vertex outside the garment mask.
  const Eigen::Vector2d centre = sc.frame.camera.project(sc.truth.v[4]);
  sc.frame.depth_m.at<float>(static_cast<int>(std::lround(centre.y())), static_cast<int>(std::lround(centre.x()))) =
      static_cast<float>(kZ - 0.1);
  const Eigen::Vector2d corner = sc.frame.camera.project(sc.truth.v[0]);
  sc.gt_mask.at<uchar>(static_cast<int>(std::lround(corner.y())), static_cast<int>(std::lround(corner.x()))) = 0;
  PoseScore score;
  const FrameError fe =
      score_frame(sc.moved({kOffset, 0, 0}), sc.anchors, sc.truth, sc.frame, sc.gt_mask, kGarment, sc.boundary, score);
  EXPECT_EQ(fe.n, 7);
  EXPECT_EQ(score.n_total, 9);
  EXPECT_EQ(score.n_boundary, 7);  // the corner was a boundary vertex, the centre was not
  EXPECT_NEAR(score.to_json()["viewed_pct"].get<double>(), 100.0 * 7 / 9, kTol);
}

TEST(PoseScoring, AddPoolsSumsNotMeans) {
  const Scene sc;
  PoseScore a, b;
  score_frame(sc.moved({kOffset, 0, 0}), sc.anchors, sc.truth, sc.frame, sc.gt_mask, kGarment, sc.boundary, a);
  score_frame(sc.moved({2 * kOffset, 0, 0}), sc.anchors, sc.truth, sc.frame, sc.gt_mask, kGarment, sc.boundary, b);
  PoseScore pooled;
  pooled.add(a);
  pooled.add(b);
  const double e1 = sc.frame.camera.fx * kOffset / kZ, e2 = 2 * e1;
  EXPECT_NEAR(pooled.to_json()["mse_all_px2"].get<double>(), 0.5 * (e1 * e1 + e2 * e2), kTol);
  EXPECT_EQ(PoseScore().to_json()["mse_all_px2"].get<double>(), 0.0);  // no vertex: 0, not NaN
}

}  // namespace
}  // namespace clothsense::experiments
