#include "clothsense/isolation/extraction.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clothsense/core/error.hpp"

namespace clothsense::isolation {

ExtractionOptions ExtractionOptions::diss() {
  ExtractionOptions o;
  o.analysis = PileAnalysisOptions::diss();  // [Diss §3.2.1–3.2.3]
  o.stop_region_fraction = 0.005;            // [Diss §3.2.4]: "the minimum size of the foreground regions (0.5 %)"
  o.require_holding = false;                 // [Diss §3.2.4]: "simple frame differencing with a threshold"
  return o;
}

std::optional<std::string> ExtractionOptions::validate() const {
  if (auto bad = analysis.validate()) return "analysis: " + *bad;
  if (auto bad = difference.validate()) return "difference: " + *bad;
  std::ostringstream s;
  if (!(stop_region_fraction >= 0 && stop_region_fraction < 1))
    s << "stop_region_fraction must be in [0, 1), got " << stop_region_fraction;
  else if (!std::isfinite(first_reach_above_m)) s << "first_reach_above_m must be finite";
  else if (!(reach_step_m > 0)) s << "reach_step_m must be positive, got " << reach_step_m;
  else if (!(min_height_m >= 0)) s << "min_height_m must be >= 0, got " << min_height_m;
  else if (!(lift_height_m > min_height_m)) s << "lift_height_m must exceed min_height_m, got " << lift_height_m;
  else if (!aside_point_m.allFinite()) s << "aside_point_m must be finite";
  else if (max_items < 0) s << "max_items must be >= 0, got " << max_items;
  else if (max_failed_rounds < 1) s << "max_failed_rounds must be >= 1, got " << max_failed_rounds;
  else return std::nullopt;
  return s.str();
}

ExtractionResult clear_pile(core::Robot& robot, OverheadSensor& sensor, const ExtractionOptions& o,
                            ExtractionObserver* observer, const core::ProgressFn& progress) {
  if (auto bad = o.validate()) throw Error("extraction options", *bad);
  ExtractionResult result;
  int failed_in_a_row = 0;
  OverheadImages before = sensor.capture();
  while (true) {
    const PileAnalysis analysis = analyze_pile(before, o.analysis);
    if (observer) observer->on_analysis(before, analysis);
    // [Diss §3.2.4]: the pile is empty when no foreground region exceeds 0.5 % of the image.
    if (analysis.largest_region_fraction <= o.stop_region_fraction) {
      result.cleared = true;
      result.stop_reason = "cleared";
      break;
    }
    if (result.extracted >= o.max_items) {
      result.stop_reason = "max_items";
      break;
    }
    if (failed_in_a_row >= o.max_failed_rounds) {
      result.stop_reason = "failed_rounds";
      break;
    }
    core::report(progress, "extracting item " + std::to_string(result.extracted + 1), static_cast<std::size_t>(result.extracted), 0);

    ExtractionRound round;
    if (analysis.grasp) {
      if (!analysis.grasp->point_world_m) throw Error("extraction", "the overhead camera's pose is unknown");
      const RankedRegion& top = *analysis.top_region();
      round.region_label = top.region.label;
      round.grasp = analysis.grasp;
      const Eigen::Vector3d target = *analysis.grasp->point_world_m;
      round.estimated_height_m = target.z();
      // [Diss §3.2.4] bobbing: lower to just above the estimated height, close, raise, move aside, compare; if nothing
      // came out, reach further down, until the minimum height above the table.
      for (int k = 0;; ++k) {
        const double h = std::max(o.min_height_m, target.z() + o.first_reach_above_m - k * o.reach_step_m);
        BobAttempt at;
        at.gripper_m = Eigen::Vector3d(target.x(), target.y(), h);
        robot.release();
        at.grasp_reported = robot.grasp(at.gripper_m);
        robot.lift(o.lift_height_m);
        robot.move_to(o.aside_point_m);
        at.holding_after = robot.holding();
        if (observer) observer->on_aside(round, at);
        OverheadImages after = sensor.capture();
        const FrameDifference diff = difference_frames(before.color(), after.color(), o.difference);
        at.changed_fraction = diff.changed_fraction;
        at.extracted = diff.item_removed && (!o.require_holding || at.holding_after);
        robot.release();  // success: the item is let go aside; failure: open the gripper before the next try
        before = std::move(after);
        round.attempts.push_back(at);
        if (observer) observer->on_attempt(round, at);
        if (at.extracted) {
          round.extracted = true;
          break;
        }
        if (h <= o.min_height_m) break;
      }
    }
    if (round.extracted) {
      ++result.extracted;
      failed_in_a_row = 0;
    } else {
      ++failed_in_a_row;
      robot.home();  // [Diss §3.2.4]: "the robot arm is returned to the home position, and the entire process begins again"
      before = sensor.capture();
    }
    result.rounds.push_back(std::move(round));
  }
  robot.home();
  return result;
}

}  // namespace clothsense::isolation
