#pragma once
/// \file unfolding_loop.hpp
/// The closed loop of [Diss ch. 4] through core::Robot: observe, plan, pull (grasp, lift, move,
/// release [Diss Fig. 4.13]), repeat.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"
#include "clothsense/core/robot.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"

namespace clothsense::unfolding {

/// Executes one pull [Diss Fig. 4.13]: "grasps the cloth on the table, picks the cloth up to a
/// predefined height, pulls the cloth in a precalculated orientation, and drops the cloth back onto
/// the table", then sends the arm home (out of the camera's view). Returns whether the grasp held
/// something; a failed grasp releases and goes home without moving.
bool execute_pull(core::Robot& robot, const PullAction& action);

struct UnfoldingLoopOptions {
  UnfoldOptions plan;  ///< the planner (plan.planner) and its thresholds
  /// Run the eight pulls of phase 1 first [Diss §4.2]; with the diss planner only (the flap planner has no phase 1).
  bool phase1 = true;
  bool phase2 = true;  ///< then phase 2 [Diss §4.3]
  /// Stop when PC_flat reaches this [Diss §4.4.4: "until the cloth obtained a flattened percentage
  /// greater than 95%"]. Checked after phase 1 and after every phase-2 pull (phase 1 always runs whole).
  double target_pc_flat = 0.95;
  int max_pulls = 100;  ///< pulls in all, both phases (the issue's limit; [Diss] needed 49)
  /// [Diss §4.3.6] "repeated until the cloth does not change shape": stop after this many phase-2
  /// pulls in a row that change fewer than `unchanged_fraction` of the cloth's mask pixels. 0 = never.
  int unchanged_pulls_to_stop = 5;
  double unchanged_fraction = 0.005;
  std::uint64_t seed = 1;  ///< the phase-2 choice of pull i uses derive_seed(seed, i)
  std::optional<std::string> validate() const;
};

/// One executed pull and what the camera saw after it.
struct PullRecord {
  PullAction action;
  std::string note;       ///< the planner's note
  bool grasped = false;   ///< the gripper held something
  double pc_flat = 0;     ///< after the pull [Diss Eq. 4.4]
  double coverage_m2 = 0; ///< after the pull
  int mask_change_px = 0; ///< pixels whose cloth/table label changed [Diss Fig. 4.7]
};

struct UnfoldingRun {
  double initial_pc_flat = 0;
  double initial_coverage_m2 = 0;
  double pc_flat_after_phase1 = -1;  ///< -1 when phase 1 did not run
  std::vector<PullRecord> pulls;
  double final_pc_flat = 0;
  double final_coverage_m2 = 0;
  /// "target reached", "max pulls", "shape unchanged", "no action" (the planner found nothing to pull)
  std::string stop_reason;
};

/// `observe` returns the current height image (after the arm went home). Throws clothsense::Error on
/// invalid options or an invalid image.
UnfoldingRun run_unfolding(core::Robot& robot, const std::function<HeightImage()>& observe,
                           const UnfoldingLoopOptions& options, const core::ProgressFn& progress = {});

}  // namespace clothsense::unfolding
