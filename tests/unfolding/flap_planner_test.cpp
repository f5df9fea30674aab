#include "clothsense/unfolding/flap_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

double distance(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The folded-corner square: the flap (260,120), (140,240), (140,120) lies on the pentagon, folded along x + y = 380.
TEST(FlapPlanner, FindsTheFoldLineAndTheFreeCornerOfAFoldedCorner) {
  const FlapScene s = folded_corner_square();
  const unfolding::FlapAnalysis f = unfolding::analyse_flap(s.image, unfolding::UnfoldOptions{});
  ASSERT_TRUE(f.found);
  EXPECT_EQ(cv::countNonZero(f.flap ^ (s.flap & f.raised)), 0);
  EXPECT_NEAR(std::abs(f.fold_direction.x * std::sqrt(0.5) - f.fold_direction.y * std::sqrt(0.5)), 1.0, 1e-3);
  EXPECT_NEAR(f.fold_point.x + f.fold_point.y, 380, 3);  // the outline runs a pixel or two inside the line
  EXPECT_LE(distance(f.tip, s.flap_tip), 2.0);
}

// The pull grasps the top layer near the free corner and puts it down mirrored across the fold line: the corner
// (140,120) goes back to where it was cut from, (260,240).
TEST(FlapPlanner, PutsTheFreeCornerDownMirroredAcrossTheFoldLine) {
  const FlapScene s = folded_corner_square();
  const unfolding::PlanResult p = unfolding::plan_flap(s.image, 1, unfolding::UnfoldOptions{});
  ASSERT_TRUE(p.action);
  const cv::Point2d tip(s.flap_tip), foot(200, 180), grasp = tip + 0.1 * (foot - tip);
  const cv::Point2d target(380 - grasp.y, 380 - grasp.x);  // the mirror of (x, y) across x + y = 380
  EXPECT_LE(distance(p.action->grasp_px, grasp), 3.0);
  EXPECT_LE(distance(p.action->target_px, target), 4.0);
  EXPECT_NEAR(p.action->distance_m, distance(grasp, target) * kPixelM, 5 * kPixelM);
  EXPECT_NEAR(p.action->grasp_point_m.z(), 2 * kLayerM, 1e-6);  // on the top layer
  EXPECT_NE(p.note.find("flap"), std::string::npos);
}

// A flat cloth, and a second layer that does not meet the outline (a crumple in the middle): no flap, so the
// plan is [Diss]'s phase 2, the same pull plan_phase2 gives.
TEST(FlapPlanner, WithoutAFlapOnTheOutlineItPlansAsDiss) {
  const unfolding::HeightImage flat = flat_square();
  EXPECT_FALSE(unfolding::analyse_flap(flat, unfolding::UnfoldOptions{}).found);
  cv::Mat layers = polygon_mask({320, 280}, square_corners()) / 255;
  layers(cv::Rect(130, 110, 60, 60)).setTo(2);
  const unfolding::HeightImage bump = from_layers(layers);
  const unfolding::PlanResult p = unfolding::plan_flap(bump, 7, unfolding::UnfoldOptions{});
  const unfolding::PlanResult d = unfolding::plan_phase2(bump, 7, unfolding::UnfoldOptions{});
  ASSERT_TRUE(p.action && d.action);
  EXPECT_EQ(p.action->grasp_px, d.action->grasp_px);
  EXPECT_EQ(p.action->target_point_m, d.action->target_point_m);
  EXPECT_NE(p.note.find("[Diss]'s phase 2"), std::string::npos);
}

// A towel folded nearly in half by construction: the flat towel x in [10, 310), y in [40, 240) (45 x 30 cm), its
// right part x >= 170 turned over the fold line x = 170 onto x in [30, 170): the mask is x in [10, 170), the top
// layer's free edge x = 30, one layer left of it. The flap meets the outline on three sides (fold line, top and bottom
// edges), so its fold line comes from its straight free edge: the grasp is on the top layer at that edge and the
// target its mirror across x = 170, where the edge lay before the fold.
TEST(FlapPlanner, TowelFoldedNearlyInHalfIsPulledOpenAcrossItsFoldLine) {
  cv::Mat layers = cv::Mat::zeros(280, 320, CV_8U);
  layers(cv::Rect(10, 40, 160, 200)).setTo(1);
  layers(cv::Rect(30, 40, 140, 200)).setTo(2);
  const unfolding::HeightImage img = from_layers(layers);
  const unfolding::FlapAnalysis f = unfolding::analyse_flap(img, unfolding::UnfoldOptions{});
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(std::abs(f.fold_direction.y), 1.0, 1e-3);  // the fold line is vertical
  EXPECT_NEAR(f.fold_point.x, 169, 3);                     // the outline's last column, x = 169
  const unfolding::PlanResult p = unfolding::plan_flap(img, 1, unfolding::UnfoldOptions{});
  ASSERT_TRUE(p.action);
  const cv::Point g = p.action->grasp_px;
  EXPECT_EQ(layers.at<std::uint8_t>(g.y, g.x), 2) << g;       // on the top layer
  EXPECT_LE(g.x, 30 + 0.15 * 140) << g;                         // at its free edge
  EXPECT_NEAR(p.action->grasp_point_m.z(), 2 * kLayerM, 1e-6);
  EXPECT_NEAR(p.action->target_px.x, 2 * f.fold_point.x - g.x, 2.0);  // mirrored across the fold line
  EXPECT_NEAR(p.action->target_px.y, g.y, 2.0);
  EXPECT_GT(p.action->target_px.x, 170);  // beyond the fold line: on the table where the flap came from
}

// plan_next follows the options' planner: the flap pull by default, [Diss]'s phase 2 with the preset.
TEST(FlapPlanner, PlanNextFollowsTheOptionsPlanner) {
  const FlapScene s = folded_corner_square();
  EXPECT_EQ(unfolding::plan_next(s.image, 3, {}).note, unfolding::plan_flap(s.image, 3, {}).note);
  const unfolding::UnfoldOptions diss = unfolding::UnfoldOptions::diss();
  EXPECT_EQ(unfolding::plan_next(s.image, 3, diss).action->grasp_px, unfolding::plan_phase2(s.image, 3, diss).action->grasp_px);
  EXPECT_EQ(unfolding::plan_next(s.image, 3, diss).note, unfolding::plan_phase2(s.image, 3, diss).note);
}

}  // namespace
}  // namespace clothsense::test
