#pragma once
/// \file extraction.hpp
/// Taking a pile apart one item at a time by "bobbing" [Diss §3.2.4], driving any core::Robot and looking through
/// any OverheadSensor.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"
#include "clothsense/core/robot.hpp"
#include "clothsense/isolation/frame_difference.hpp"
#include "clothsense/isolation/overhead_sensor.hpp"
#include "clothsense/isolation/pile_analysis.hpp"

namespace clothsense::isolation {

/// Settings of the extraction loop. [Diss §3.2.4] gives the stop threshold; its heights are not given, ours below.
/// Default-constructed: the analysis's defaults (the best measured); diss(): [Diss]'s analysis.
struct ExtractionOptions {
  PileAnalysisOptions analysis;            ///< top item and grasp point [Diss §3.2.1–3.2.3]
  FrameDifferenceOptions difference;       ///< did something come out [Diss §3.2.4]
  /// Stop when no foreground region exceeds this fraction of the image: 0.5 % [Diss §3.2.4].
  double stop_region_fraction = 0.005;
  /// The first attempt closes the gripper this far above the estimated height of the item [m] ("lowered to just
  /// above the estimated height", [Diss §3.2.4]).
  double first_reach_above_m = 0.01;
  double reach_step_m = 0.01;              ///< each failed attempt reaches this much further down [m]
  /// Lowest the gripper goes, above the table [m] ("the minimum height above the table", [Diss §3.2.4]).
  double min_height_m = 0.005;
  double lift_height_m = 0.4;              ///< the arm raises the gripper to this height [m]
  /// Where the arm moves an item "to the side" [m, world]: out of the overhead view. The item is let go there.
  Eigen::Vector3d aside_point_m{0.8, 0.0, 0.4};
  /// Beyond [Diss] (its arm had no force sensor): also require core::Robot::holding() for a success.
  bool require_holding = false;
  int max_items = 100;                     ///< stop after this many extractions
  int max_failed_rounds = 3;               ///< give up after this many rounds in a row (home, start over) without success

  /// [Diss §3.2.4]'s loop: PileAnalysisOptions::diss(), the stop at 0.5 % of the image (§3.2.4), success by frame
  /// differencing alone (§3.2.4: the arm had no force sensor); the heights, which [Diss] does not give, as above.
  static ExtractionOptions diss();
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// One bobbing attempt: lower, close, raise, move aside, compare the images.
struct BobAttempt {
  Eigen::Vector3d gripper_m = Eigen::Vector3d::Zero();  ///< where the gripper closed [m, world]
  bool grasp_reported = false;                           ///< core::Robot::grasp's return value
  bool holding_after = false;                            ///< core::Robot::holding() once aside
  double changed_fraction = 0;                           ///< frame difference before / after
  bool extracted = false;                                ///< the loop's decision
};

/// One round: analysis of the pile, then attempts at increasing depth until success or the minimum height.
struct ExtractionRound {
  int region_label = -1;                   ///< segment chosen as top
  std::optional<PileGrasp> grasp;          ///< its grasp point; unset when no region was eligible
  double estimated_height_m = 0;           ///< grasp point's height above the table [m]
  std::vector<BobAttempt> attempts;
  bool extracted = false;                  ///< the last attempt succeeded
};

struct ExtractionResult {
  std::vector<ExtractionRound> rounds;     ///< in order
  int extracted = 0;                       ///< rounds that ended in a success
  bool cleared = false;                    ///< stopped because no foreground region exceeded stop_region_fraction
  std::string stop_reason;                 ///< "cleared", "max_items", "failed_rounds"
};

/// Hooks for whoever watches the loop (the experiment renders side views and figures through them).
class ExtractionObserver {
 public:
  virtual ~ExtractionObserver() = default;
  /// After each analysis of the pile (start of a round, and the final one that finds the table clear).
  virtual void on_analysis(const OverheadImages& /*images*/, const PileAnalysis& /*analysis*/) {}
  /// With the arm raised and moved aside, before the images are compared and the item let go.
  virtual void on_aside(const ExtractionRound& /*round*/, const BobAttempt& /*attempt*/) {}
  /// After each decision (the item, if any, has been let go at the aside point).
  virtual void on_attempt(const ExtractionRound& /*round*/, const BobAttempt& /*attempt*/) {}
};

/// Removes the items of the pile one at a time [Diss §3.2.4]:
///   repeat: analyse the overhead images; stop if no foreground region > stop_region_fraction;
///     for h = h_est + first_reach_above, h - step, ... down to min_height: grasp at (x, y, h), lift, move aside,
///       compare the images before and after; success → let go aside, next item;
///     all attempts failed → home, start over.
/// The camera pose must be known (calibration's or RGB-D T_world_camera). Throws clothsense::Error on invalid options
/// or images without a pose.
ExtractionResult clear_pile(core::Robot& robot, OverheadSensor& sensor, const ExtractionOptions& options = {},
                            ExtractionObserver* observer = nullptr, const core::ProgressFn& progress = {});

}  // namespace clothsense::isolation
