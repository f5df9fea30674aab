#include <gtest/gtest.h>

#include <algorithm>

#include "clothsense/core/error.hpp"
#include "clothsense/tracking/flow_correspondence.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"
#include "textured_plane_scene.hpp"

namespace clothsense::tracking {
namespace {

// A plane in front of a wall, its mesh from the first frame, and a second frame after a known rigid move.
struct MovedPlane {
  core::RgbdFrame f0, f1;
  cv::Mat mask0, mask1;
  TrackingMesh mesh;
};
MovedPlane moved_plane(const cv::Mat& texture, const Eigen::Vector3d& step) {
  test::PlaneScene scene;
  scene.texture = texture;
  test::PlanePose pose;
  MovedPlane m;
  m.f0 = scene.render(pose);
  pose.centre_m += step;
  m.f1 = scene.render(pose);
  m.mask0 = m.f0.depth_m < 1.5f;  // the plane (1 m) against the wall (2 m)
  m.mask1 = m.f1.depth_m < 1.5f;
  auto mesh = generate_mesh(m.mask0, m.f0.depth_m, m.f0.camera);
  if (!mesh) throw Error("test", "no mesh");
  m.mesh = *mesh;
  return m;
}

std::vector<Correspondence> flow(const MovedPlane& m, FlowStats* st, const FlowOptions& o = {}) {
  return flow_correspondences(m.f0.color, m.f1.color, m.mask0, m.mesh.vertices, m.mesh.faces, m.mesh.edge_px,
                              m.f0.camera, m.f1.depth_m, m.mask1, o, st);
}

TEST(FlowCorrespondences, TargetsOfATranslatedTexturedPlaneAreTheMovedMeshPointsSeed51) {
  const Eigen::Vector3d step(0.006, -0.004, 0.0);  // [m], ~3 px and ~2 px at 1 m
  const MovedPlane m = moved_plane(test::PlaneScene::random_texture(51), step);
  FlowStats st;
  const auto C = flow(m, &st);
  // About one grid point per vertex; most of them on texture, followed, and tied to the mesh.
  EXPECT_GT(st.seeded, m.mesh.size() / 2);
  EXPECT_GT(C.size(), static_cast<std::size_t>(st.seeded) * 6 / 10);
  std::vector<double> err;
  for (const auto& c : C) {
    EXPECT_NEAR(c.beta.sum(), 1.0, 1e-9);
    const Eigen::Vector3d p = c.beta(0) * m.mesh.vertices.col(c.triangle[0]) +
                              c.beta(1) * m.mesh.vertices.col(c.triangle[1]) +
                              c.beta(2) * m.mesh.vertices.col(c.triangle[2]);
    err.push_back((c.target_m - (p + step)).norm());
  }
  std::sort(err.begin(), err.end());
  // LK is sub-pixel (0.1 px ~ 0.2 mm at 1 m); the depth of the plane is exact. Points at the silhouette may follow
  // the edge against the wall, so the bound is on the 90th percentile, the median much tighter.
  constexpr double kMedianTolM = 0.0005, kP90TolM = 0.0015;
  EXPECT_LT(err[err.size() / 2], kMedianTolM);
  EXPECT_LT(err[err.size() * 9 / 10], kP90TolM);
}

TEST(FlowCorrespondences, AMoveBeyondLkReachIsFollowedFromTheMasksShiftAndLostWithoutIt_Seed52) {
  // 20 cm sideways at 1 m: ~105 px, beyond LK's reach (window 21 x 2^3 / 2 = 84 px) and its 40 px gate.
  const Eigen::Vector3d step(0.20, 0.0, 0.0);
  const MovedPlane m = moved_plane(test::PlaneScene::random_texture(52), step);
  FlowOptions off;
  off.global_guess_px = 0;
  FlowStats st_off, st;
  const auto lost = flow(m, &st_off, off);
  const auto C = flow(m, &st);
  EXPECT_LT(lost.size(), static_cast<std::size_t>(st_off.seeded) / 10);
  EXPECT_NEAR(st.guess_px.x, 0.20 * m.f0.camera.fx, 2.0);
  EXPECT_NEAR(st.guess_px.y, 0.0, 2.0);
  EXPECT_GT(C.size(), static_cast<std::size_t>(st.seeded) * 6 / 10);
  std::vector<double> err;
  for (const auto& c : C) {
    const Eigen::Vector3d p = c.beta(0) * m.mesh.vertices.col(c.triangle[0]) +
                              c.beta(1) * m.mesh.vertices.col(c.triangle[1]) +
                              c.beta(2) * m.mesh.vertices.col(c.triangle[2]);
    err.push_back((c.target_m - (p + step)).norm());
  }
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.0005);  // as for a small move: the guess only starts the flow
}

TEST(FlowCorrespondences, TexturelessClothGivesAlmostNoCorrespondences) {
  const MovedPlane m = moved_plane(cv::Mat(), Eigen::Vector3d(0.006, -0.004, 0.0));
  FlowStats st;
  const auto C = flow(m, &st);
  ASSERT_GT(st.seeded, 100);
  // Only points within a window of the plane's outline see any gradient; the uniform interior is dropped by LK's
  // minimum-eigenvalue test.
  EXPECT_LT(C.size(), static_cast<std::size_t>(st.seeded) * 4 / 10);
}

TEST(FlowCorrespondences, NoMotionGivesTargetsOnTheMesh) {
  const MovedPlane m = moved_plane(test::PlaneScene::random_texture(52), Eigen::Vector3d::Zero());
  const auto C = flow(m, nullptr);
  ASSERT_FALSE(C.empty());
  double worst = 0;
  int interior = 0;
  for (const auto& c : C) {
    // Triangles with a boundary vertex overhang the silhouette, and those vertices' depth is extrapolated.
    if (m.mesh.boundary[static_cast<std::size_t>(c.triangle[0])] || m.mesh.boundary[static_cast<std::size_t>(c.triangle[1])] ||
        m.mesh.boundary[static_cast<std::size_t>(c.triangle[2])])
      continue;
    ++interior;
    const Eigen::Vector3d p = c.beta(0) * m.mesh.vertices.col(c.triangle[0]) +
                              c.beta(1) * m.mesh.vertices.col(c.triangle[1]) +
                              c.beta(2) * m.mesh.vertices.col(c.triangle[2]);
    worst = std::max(worst, (c.target_m - p).norm());
  }
  ASSERT_GT(interior, 100);
  // Identical images: zero flow, so each target is the mesh point itself, up to reading the depth at the
  // rounded pixel (the plane is fronto-parallel: the same depth).
  constexpr double kTolM = 0.0002;
  EXPECT_LT(worst, kTolM);
}

TEST(FlowCorrespondences, BadInputIsRejected) {
  const MovedPlane m = moved_plane(test::PlaneScene::random_texture(53), Eigen::Vector3d::Zero());
  cv::Mat small;
  cv::resize(m.f1.color, small, cv::Size(320, 240));
  EXPECT_THROW(flow_correspondences(m.f0.color, small, m.mask0, m.mesh.vertices, m.mesh.faces, m.mesh.edge_px,
                                    m.f0.camera, m.f1.depth_m, m.mask1, {}),
               Error);
  EXPECT_THROW(flow_correspondences(cv::Mat(), m.f1.color, m.mask0, m.mesh.vertices, m.mesh.faces, m.mesh.edge_px,
                                    m.f0.camera, m.f1.depth_m, m.mask1, {}),
               Error);
  FlowOptions o;
  o.window_px = 20;  // must be odd
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_THROW(flow(m, nullptr, o), Error);
  o = FlowOptions{};
  o.max_forward_backward_px = 0;
  EXPECT_TRUE(o.validate().has_value());
  EXPECT_FALSE(FlowOptions{}.validate().has_value());
  EXPECT_THROW(correspondence_source_from_string("surf"), Error);
  EXPECT_EQ(correspondence_source_from_string(to_string(CorrespondenceSource::kFlow)), CorrespondenceSource::kFlow);
}

}  // namespace
}  // namespace clothsense::tracking
