#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"
#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

using unfolding::UnfoldOptions;

// A Harris corner of the blurred mask sits within a few pixels of the true corner.
constexpr double kCornerTolPx = 4.0;

double dist(const cv::Point2d& a, const cv::Point2d& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Index of the detected corner within kCornerTolPx of `p`, or -1.
int corner_near(const std::vector<unfolding::MaskCorner>& corners, cv::Point p) {
  for (std::size_t i = 0; i < corners.size(); ++i)
    if (dist(corners[i].position_px, p) <= kCornerTolPx) return static_cast<int>(i);
  return -1;
}

TEST(UnfoldPlanner, FlatSquareHasItsFourCornersAndIsFullyFlat) {
  const auto img = flat_square();
  const UnfoldOptions o;
  const auto a = unfolding::analyse_folds(img, o);
  ASSERT_EQ(a.corners.size(), 4u);
  for (const auto& p : square_corners()) EXPECT_GE(corner_near(a.corners, p), 0) << p;
  // Orientation: each corner points out of the cloth, along the diagonal away from the centre.
  for (const auto& c : a.corners) {
    const cv::Point2d out = c.position_px - cv::Point2d(160, 140);
    const double cosang = (out.x * c.outward.x + out.y * c.outward.y) / std::hypot(out.x, out.y);
    EXPECT_GT(cosang, std::cos(10 * M_PI / 180)) << c.position_px;  // within 10 degrees of the diagonal
  }
  EXPECT_DOUBLE_EQ(unfolding::pc_flat(img, o.pc_flat_mu_m), 1.0);
  // One uniform layer: the peak ridge is the whole cloth, every corner is on the peak's surface, so
  // [Diss §4.3.6] pulls away from the centroid.
  EXPECT_EQ(a.ridge.area_px, cv::countNonZero(img.cloth_mask));
  EXPECT_EQ(a.peak_corners.size(), 4u);
  const auto plan = unfolding::plan_phase2(img, /*seed=*/3, o);
  ASSERT_TRUE(plan.action);
  EXPECT_FALSE(plan.action->toward_centroid);
  const cv::Point2d g(plan.action->grasp_px);
  const cv::Point2d out = g - a.cloth_centroid_px;
  EXPECT_GT(out.x * plan.action->direction_px.x + out.y * plan.action->direction_px.y, 0.99 * std::hypot(out.x, out.y));
}

TEST(UnfoldPlanner, FoldedCornerFlapIsThePeakWithDiscontinuitiesOnItsFreeEdges) {
  const FlapScene s = folded_corner_square();
  const UnfoldOptions o;
  const auto a = unfolding::analyse_folds(s.image, o);
  // Step one: the ridge is the flap (two layers), all of it.
  EXPECT_EQ(cv::countNonZero(a.ridge.mask & ~s.flap), 0);
  EXPECT_EQ(a.ridge.area_px, cv::countNonZero(s.flap));
  EXPECT_NEAR(a.ridge.peak_height_m, 2 * kLayerM, 1e-6);
  // Centroid of the flap triangle (260,120), (140,240), (140,120): the mean of its corners.
  EXPECT_NEAR(a.ridge.centroid_px.x(), (260 + 140 + 140) / 3.0, 1.5);
  EXPECT_NEAR(a.ridge.centroid_px.y(), (120 + 240 + 120) / 3.0, 1.5);
  // Major axis of the right isosceles triangle: along its hypotenuse, the fold line (1, -1)/sqrt 2.
  EXPECT_NEAR(std::abs(a.ridge.major_axis.x() - a.ridge.major_axis.y()) / std::sqrt(2.0), 1.0, 0.02);

  // Step three: away from the outline (where the layers meet the table), D_C lies on the flap's two
  // free edges (y = 120 and x = 140 between the tip and the outline) and covers them.
  cv::Mat outline_band;
  cv::erode(s.image.cloth_mask, outline_band, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  outline_band = s.image.cloth_mask & ~outline_band;  // within 2 px of the outline
  const cv::Mat inner_dc = a.discontinuities.dc & ~outline_band;
  int off_edge = 0;
  for (int y = 0; y < inner_dc.rows; ++y)
    for (int x = 0; x < inner_dc.cols; ++x) {
      if (!inner_dc.at<std::uint8_t>(y, x)) continue;
      const bool on_h = std::abs(y - 120) <= 1 && x >= 139 && x <= 261;
      const bool on_v = std::abs(x - 140) <= 1 && y >= 119 && y <= 241;
      off_edge += !(on_h || on_v);
    }
  EXPECT_EQ(off_edge, 0);
  for (int x = 145; x < 250; ++x) EXPECT_TRUE(inner_dc.at<std::uint8_t>(120, x) || inner_dc.at<std::uint8_t>(119, x)) << x;
  for (int y = 125; y < 230; ++y) EXPECT_TRUE(inner_dc.at<std::uint8_t>(y, 140) || inner_dc.at<std::uint8_t>(y, 139)) << y;

  // Step four: the continuity region stays on the flap.
  EXPECT_EQ(cv::countNonZero(a.continuity & ~s.flap), 0);

  // Step two and five: the five pentagon corners are found (the flap tip is inside the mask, no mask
  // corner), and C_C holds exactly the flap's two corners at the ends of the fold line.
  ASSERT_EQ(a.corners.size(), 5u);
  for (const auto& p : s.mask_corners) EXPECT_GE(corner_near(a.corners, p), 0) << p;
  EXPECT_LT(corner_near(a.corners, s.flap_tip), 0);
  ASSERT_EQ(a.peak_corners.size(), 2u);
  for (int i : a.peak_corners) {
    const cv::Point2d p = a.corners[i].position_px;
    EXPECT_TRUE(dist(p, s.flap_corners[0]) <= kCornerTolPx || dist(p, s.flap_corners[1]) <= kCornerTolPx) << p;
  }
}

TEST(UnfoldPlanner, FoldedCornerIsPulledTowardTheCentroidForEverySeed) {
  // Case of [Diss §4.3.6]: three of the five corners (the square's own) lie off the peak's surface,
  // so "the cloth is assumed to contain a fold" and the chosen corner of C_C (an end of the fold
  // line) is pulled toward the centroid of the cloth; the seed only picks which end.
  const FlapScene s = folded_corner_square();
  const UnfoldOptions o;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const auto plan = unfolding::plan_phase2(s.image, seed, o);
    ASSERT_TRUE(plan.action) << plan.note;
    const auto& act = *plan.action;
    EXPECT_TRUE(act.toward_centroid) << seed;
    const cv::Point2d g(act.grasp_px);
    EXPECT_TRUE(dist(g, s.flap_corners[0]) <= kCornerTolPx + 2 || dist(g, s.flap_corners[1]) <= kCornerTolPx + 2) << g;
    const cv::Point2d to_c = plan.analysis.cloth_centroid_px - g;
    EXPECT_NEAR(act.direction_px.x, to_c.x / std::hypot(to_c.x, to_c.y), 1e-9);
    EXPECT_NEAR(act.direction_px.y, to_c.y / std::hypot(to_c.x, to_c.y), 1e-9);
    // toward_fraction = 1: the grasp point is put down on the centroid.
    EXPECT_NEAR(act.target_px.x, plan.analysis.cloth_centroid_px.x, 1e-6);
    EXPECT_NEAR(act.target_px.y, plan.analysis.cloth_centroid_px.y, 1e-6);
    EXPECT_NEAR(act.distance_m, std::hypot(to_c.x, to_c.y) * kPixelM, 1e-9);
    EXPECT_NEAR(act.grasp_point_m.z(), s.image.height_m.at<float>(act.grasp_px), 1e-9);
  }
  // Both ends of the fold line are chosen for some seed: the choice is not fixed.
  std::set<std::pair<int, int>> picked;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto p = unfolding::plan_phase2(s.image, seed, o).action->grasp_px;
    picked.insert({p.x, p.y});
  }
  EXPECT_EQ(picked.size(), 2u);
  // The same seed gives the same pull.
  EXPECT_EQ(unfolding::plan_phase2(s.image, 7, o).action->grasp_px, unfolding::plan_phase2(s.image, 7, o).action->grasp_px);
}

TEST(UnfoldPlanner, LiteralRuleReadingPullsTheFlapCornersAwayWhenTheyAreOnTheRidge) {
  // The other reading of [Diss §4.3.6] (every corner of C_C on P_R -> away): both ends of the fold
  // line touch the flap, which is the ridge, so the pull goes away from the centroid.
  const FlapScene s = folded_corner_square();
  UnfoldOptions o;
  o.direction_rule = unfolding::DirectionRule::kCandidatesOnPeakRidge;
  const auto plan = unfolding::plan_phase2(s.image, 1, o);
  ASSERT_TRUE(plan.action);
  EXPECT_FALSE(plan.action->toward_centroid);
}

TEST(UnfoldPlanner, PhaseOneDirectionsComeInDissOrder) {
  const UnfoldOptions o;
  const auto angles = unfolding::phase1_angles_rad(o);
  ASSERT_EQ(angles.size(), 8u);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(angles[k], k * M_PI / 4, 1e-12);
  // 0 toward the image bottom, then counter-clockwise as seen in the image: right, up, left.
  const cv::Point2d expect[8] = {{0, 1}, {M_SQRT1_2, M_SQRT1_2}, {1, 0}, {M_SQRT1_2, -M_SQRT1_2},
                                 {0, -1}, {-M_SQRT1_2, -M_SQRT1_2}, {-1, 0}, {-M_SQRT1_2, M_SQRT1_2}};
  // On the flat square: d = 45° k hits the bottom edge's middle, the bottom-right corner, ...; the
  // grasp is the nearest mask corner, the pull goes along d, outward.
  const auto img = flat_square();
  const cv::Point corner_for[8] = {{60, 240}, {260, 240}, {260, 240}, {260, 40}, {60, 40}, {60, 40}, {60, 40}, {60, 240}};
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(unfolding::image_direction(angles[k]).x, expect[k].x, 1e-12) << k;
    EXPECT_NEAR(unfolding::image_direction(angles[k]).y, expect[k].y, 1e-12) << k;
    const auto plan = unfolding::plan_phase1(img, k, o);
    ASSERT_TRUE(plan.action) << k;
    const auto& a = *plan.action;
    EXPECT_EQ(a.direction_index, k);
    EXPECT_FALSE(a.toward_centroid);
    EXPECT_NEAR(a.direction_rad, angles[k], 1e-12);
    EXPECT_NEAR(a.direction_px.x, expect[k].x, 1e-12);
    EXPECT_NEAR(a.direction_px.y, expect[k].y, 1e-12);
    // Orthographic view: image right = world +x, image down = world -y.
    EXPECT_NEAR(a.direction_world.x(), expect[k].x, 1e-9);
    EXPECT_NEAR(a.direction_world.y(), -expect[k].y, 1e-9);
    EXPECT_NEAR(a.distance_m, o.away_distance_m, 1e-12);
    // For the diagonals the edge point is a corner itself; for the axis directions the edge point
    // is the middle of a side, equally far from that side's two corners: either may be taken.
    if (k % 2 == 1) {
      EXPECT_LE(dist(cv::Point2d(a.grasp_px), corner_for[k]), kCornerTolPx) << k;
    } else {
      const cv::Point side[8][2] = {{{60, 240}, {260, 240}}, {}, {{260, 40}, {260, 240}}, {},
                                    {{60, 40}, {260, 40}},   {}, {{60, 40}, {60, 240}},   {}};
      const cv::Point2d g(a.grasp_px);
      EXPECT_TRUE(dist(g, side[k][0]) <= kCornerTolPx || dist(g, side[k][1]) <= kCornerTolPx) << k << " " << g;
    }
  }
}

TEST(UnfoldPlanner, BoundaryPointIsTheFarthestClothPixelOnTheRay) {
  const auto img = flat_square();
  // From the centre (160, 140): down hits y = 240, right hits x = 260, up y = 40, left x = 60.
  EXPECT_EQ(*unfolding::boundary_point(img.cloth_mask, {160, 140}, 0), cv::Point(160, 240));
  EXPECT_EQ(*unfolding::boundary_point(img.cloth_mask, {160, 140}, M_PI / 2), cv::Point(260, 140));
  EXPECT_EQ(*unfolding::boundary_point(img.cloth_mask, {160, 140}, M_PI), cv::Point(160, 40));
  EXPECT_EQ(*unfolding::boundary_point(img.cloth_mask, {160, 140}, 3 * M_PI / 2), cv::Point(60, 140));
  EXPECT_FALSE(unfolding::boundary_point(cv::Mat::zeros(10, 10, CV_8U), {5, 5}, 0));
}

TEST(UnfoldPlanner, EmptyClothGivesNoActionAndBadInputThrows) {
  auto img = flat_square();
  img.cloth_mask.setTo(0);
  img.height_m.setTo(0);
  EXPECT_FALSE(unfolding::plan_phase2(img, 1, {}).action);
  EXPECT_FALSE(unfolding::plan_phase1(img, 0, {}).action);
  EXPECT_THROW(unfolding::plan_phase1(flat_square(), 8, {}), Error);
  UnfoldOptions bad;
  bad.peak_fraction = 1.5;
  EXPECT_THROW(unfolding::plan_phase2(flat_square(), 1, bad), Error);
  auto wrong = flat_square();
  wrong.cloth_mask = cv::Mat::zeros(10, 10, CV_8U);
  EXPECT_THROW(unfolding::plan_phase2(wrong, 1, {}), Error);
}

}  // namespace
}  // namespace clothsense::test
