#include "clothsense/unfolding/unfolding_loop.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "clothsense/core/error.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

// A robot that records what it is told, and a "world" that flattens the flap after a given number
// of pulls: enough to check the loop's order of calls and its stopping rules.
struct RecordingRobot : core::Robot {
  std::vector<std::string> calls;
  std::vector<Eigen::Vector3d> points;
  bool held = false;
  bool grasp_succeeds = true;
  bool grasp(const Eigen::Vector3d& p) override {
    calls.push_back("grasp");
    points.push_back(p);
    held = grasp_succeeds;
    return held;
  }
  void lift(double h) override {
    calls.push_back("lift");
    points.push_back({0, 0, h});
  }
  void move_to(const Eigen::Vector3d& p) override {
    calls.push_back("move_to");
    points.push_back(p);
  }
  void release() override {
    calls.push_back("release");
    held = false;
  }
  void rotate_held(double) override { calls.push_back("rotate_held"); }
  void home() override { calls.push_back("home"); }
  bool holding() const override { return held; }
};

TEST(UnfoldingLoop, APullIsGraspLiftMoveReleaseHome) {
  const FlapScene s = folded_corner_square();
  const auto plan = unfolding::plan_phase2(s.image, 1, {});
  ASSERT_TRUE(plan.action);
  RecordingRobot robot;
  EXPECT_TRUE(unfolding::execute_pull(robot, *plan.action));
  EXPECT_EQ(robot.calls, (std::vector<std::string>{"grasp", "lift", "move_to", "release", "home"}));
  const auto& a = *plan.action;
  EXPECT_TRUE(robot.points[0].isApprox(a.grasp_point_m));
  const double z = a.grasp_point_m.z() + a.lift_height_m;
  EXPECT_NEAR(robot.points[1].z(), z, 1e-12);
  EXPECT_NEAR(robot.points[2].x(), a.target_point_m.x(), 1e-12);
  EXPECT_NEAR(robot.points[2].y(), a.target_point_m.y(), 1e-12);
  EXPECT_NEAR(robot.points[2].z(), z, 1e-12);
  // The horizontal move is the pull's distance along its direction.
  const Eigen::Vector3d move = robot.points[2] - robot.points[0];
  EXPECT_NEAR(std::hypot(move.x(), move.y()), a.distance_m, 1e-9);
  RecordingRobot failing;
  failing.grasp_succeeds = false;
  EXPECT_FALSE(unfolding::execute_pull(failing, *plan.action));
  EXPECT_EQ(failing.calls, (std::vector<std::string>{"grasp", "release", "home"}));
}

TEST(UnfoldingLoop, PhaseOneRunsEightPullsInOrderThenPhaseTwoUntilFlat) {
  const FlapScene folded = folded_corner_square();
  const auto flat = flat_square();
  RecordingRobot robot;
  int observed = 0;
  constexpr int kFlatAfterPulls = 11;  // the world is flat from the 11th pull on
  auto observe = [&]() {
    const int pulls_done = observed++;
    return pulls_done >= kFlatAfterPulls ? flat : folded.image;
  };
  unfolding::UnfoldingLoopOptions o;
  o.plan = unfolding::UnfoldOptions::diss();
  o.unchanged_pulls_to_stop = 0;  // the fake world does not change until it is flat
  const auto run = unfolding::run_unfolding(robot, observe, o);
  ASSERT_EQ(run.pulls.size(), static_cast<std::size_t>(kFlatAfterPulls));
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(run.pulls[k].action.phase, unfolding::PullPhase::kPhase1);
    EXPECT_EQ(run.pulls[k].action.direction_index, k);
    EXPECT_NEAR(run.pulls[k].action.direction_rad, k * M_PI / 4, 1e-12);
  }
  for (std::size_t i = 8; i < run.pulls.size(); ++i) EXPECT_EQ(run.pulls[i].action.phase, unfolding::PullPhase::kPhase2);
  EXPECT_EQ(run.stop_reason, "target reached");
  EXPECT_DOUBLE_EQ(run.final_pc_flat, 1.0);
  EXPECT_NEAR(run.initial_pc_flat, unfolding::pc_flat(folded.image, o.plan.pc_flat_mu_m), 1e-12);
  EXPECT_NEAR(run.pc_flat_after_phase1, run.initial_pc_flat, 1e-12);
  EXPECT_EQ(robot.calls.size(), 5u * kFlatAfterPulls);
  // The last pull's mask change is the cut triangle coming back.
  EXPECT_EQ(run.pulls.back().mask_change_px, unfolding::mask_difference_px(flat.cloth_mask, folded.image.cloth_mask));
}

TEST(UnfoldingLoop, StopsAtMaxPullsAndWhenTheShapeStopsChanging) {
  const FlapScene folded = folded_corner_square();
  RecordingRobot robot;
  auto observe = [&]() { return folded.image; };
  unfolding::UnfoldingLoopOptions o;
  o.plan = unfolding::UnfoldOptions::diss();
  o.max_pulls = 12;
  o.unchanged_pulls_to_stop = 0;
  auto run = unfolding::run_unfolding(robot, observe, o);
  EXPECT_EQ(run.pulls.size(), 12u);
  EXPECT_EQ(run.stop_reason, "max pulls");
  o.max_pulls = 100;
  o.unchanged_pulls_to_stop = 3;
  run = unfolding::run_unfolding(robot, observe, o);
  EXPECT_EQ(run.pulls.size(), 8u + 3u);  // phase 1 whole, then three unchanged phase-2 pulls
  EXPECT_EQ(run.stop_reason, "shape unchanged");
  o.phase2 = false;
  run = unfolding::run_unfolding(robot, observe, o);
  EXPECT_EQ(run.pulls.size(), 8u);
  EXPECT_EQ(run.stop_reason, "phase 1 done");
  o.max_pulls = -1;
  EXPECT_THROW(unfolding::run_unfolding(robot, observe, o), Error);
}

// The flap planner (the default) has no phase 1: its first pull opens the folded corner.
TEST(UnfoldingLoop, TheDefaultPlannerOpensTheFlapWithoutPhaseOne) {
  const FlapScene folded = folded_corner_square();
  const auto flat = flat_square();
  RecordingRobot robot;
  int observed = 0;
  auto observe = [&]() { return observed++ >= 1 ? flat : folded.image; };
  const auto run = unfolding::run_unfolding(robot, observe, unfolding::UnfoldingLoopOptions{});
  ASSERT_EQ(run.pulls.size(), 1u);
  EXPECT_EQ(run.pulls[0].action.phase, unfolding::PullPhase::kPhase2);
  EXPECT_NE(run.pulls[0].note.find("flap"), std::string::npos);
  EXPECT_EQ(run.stop_reason, "target reached");
  EXPECT_LT(run.pc_flat_after_phase1, 0);  // no phase 1
}

}  // namespace
}  // namespace clothsense::test
