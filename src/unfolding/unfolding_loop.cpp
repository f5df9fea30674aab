#include "clothsense/unfolding/unfolding_loop.hpp"

#include <opencv2/core.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/flatness.hpp"

namespace clothsense::unfolding {

bool execute_pull(core::Robot& robot, const PullAction& a) {
  if (!robot.grasp(a.grasp_point_m)) {
    robot.release();
    robot.home();
    return false;
  }
  const double z = a.grasp_point_m.z() + a.lift_height_m;
  robot.lift(z);
  robot.move_to(Eigen::Vector3d(a.target_point_m.x(), a.target_point_m.y(), z));
  robot.release();
  robot.home();
  return true;
}

std::optional<std::string> UnfoldingLoopOptions::validate() const {
  if (auto e = plan.validate()) return "plan: " + *e;
  if (!(target_pc_flat > 0 && target_pc_flat <= 1)) return "target_pc_flat must be in (0, 1]";
  if (max_pulls < 0) return "max_pulls must be >= 0";
  if (unchanged_pulls_to_stop < 0) return "unchanged_pulls_to_stop must be >= 0";
  if (!(unchanged_fraction >= 0 && unchanged_fraction < 1)) return "unchanged_fraction must be in [0, 1)";
  return std::nullopt;
}

UnfoldingRun run_unfolding(core::Robot& robot, const std::function<HeightImage()>& observe,
                           const UnfoldingLoopOptions& options, const core::ProgressFn& progress) {
  if (auto e = options.validate()) throw Error("unfolding loop options", *e);
  UnfoldingRun run;
  HeightImage image = observe();
  image.validate("unfolding loop observation 0");
  run.initial_pc_flat = run.final_pc_flat = pc_flat(image, options.plan.pc_flat_mu_m);
  run.initial_coverage_m2 = run.final_coverage_m2 = coverage_m2(image);
  const std::size_t total = static_cast<std::size_t>(options.max_pulls);
  int unchanged = 0;
  auto do_pull = [&](const PlanResult& plan) {
    PullRecord rec;
    rec.action = *plan.action;
    rec.note = plan.note;
    rec.grasped = execute_pull(robot, rec.action);
    HeightImage next = observe();
    next.validate("unfolding loop observation " + std::to_string(run.pulls.size() + 1));
    rec.pc_flat = pc_flat(next, options.plan.pc_flat_mu_m);
    rec.coverage_m2 = coverage_m2(next);
    rec.mask_change_px = next.cloth_mask.size() == image.cloth_mask.size()
                             ? mask_difference_px(next.cloth_mask, image.cloth_mask)
                             : cv::countNonZero(next.cloth_mask);
    const int area = std::max(1, cv::countNonZero(image.cloth_mask));
    unchanged = rec.mask_change_px < options.unchanged_fraction * area ? unchanged + 1 : 0;
    image = std::move(next);
    run.final_pc_flat = rec.pc_flat;
    run.final_coverage_m2 = rec.coverage_m2;
    run.pulls.push_back(rec);
    core::report(progress, "unfolding pulls", run.pulls.size(), total);
  };
  if (options.phase1 && options.plan.planner == Planner::kDiss) {
    const int n = static_cast<int>(phase1_angles_rad(options.plan).size());
    for (int k = 0; k < n && static_cast<int>(run.pulls.size()) < options.max_pulls; ++k) {
      const PlanResult plan = plan_phase1(image, k, options.plan);
      if (!plan.action) continue;
      do_pull(plan);
    }
    run.pc_flat_after_phase1 = run.final_pc_flat;
  }
  unchanged = 0;
  if (run.final_pc_flat >= options.target_pc_flat) {
    run.stop_reason = "target reached";
    return run;
  }
  if (!options.phase2) {
    run.stop_reason = run.pulls.size() >= total ? "max pulls" : "phase 1 done";
    return run;
  }
  while (static_cast<int>(run.pulls.size()) < options.max_pulls) {
    const std::uint64_t seed = core::derive_seed(options.seed, run.pulls.size());
    const PlanResult plan = plan_next(image, seed, options.plan);
    if (!plan.action) {
      run.stop_reason = "no action";
      return run;
    }
    do_pull(plan);
    if (run.final_pc_flat >= options.target_pc_flat) {
      run.stop_reason = "target reached";
      return run;
    }
    if (options.unchanged_pulls_to_stop > 0 && unchanged >= options.unchanged_pulls_to_stop) {
      run.stop_reason = "shape unchanged";
      return run;
    }
  }
  run.stop_reason = "max pulls";
  return run;
}

}  // namespace clothsense::unfolding
