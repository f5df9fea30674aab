#pragma once
/// \file demo.hpp
/// `clothsense demo`: the whole process of [Diss Fig. 1.1] as one simulated robot would do it, end to end:
///   1. isolate the items of a laundry pile one by one (stereo + segmentation + bobbing [Diss §3.2], SimRobot);
///   2. classify each lifted item while hanging (multi-view by re-grasping [Diss §3.5.1]) and again lying on the
///      table (L-C-S-H [Diss §3.3.2–3.6]), with classifiers trained on the fly on a small, separately seeded set;
///   3. flatten the cloth-type items (washcloth) with the unfolding planner's closed loop [Diss ch. 4];
///   4. hold a shirt up with two hands and track its shape with the mesh tracker [Diss ch. 5].
/// Writes DIR/report.json (every figure of the run; wall times under the one key "timing_s") and DIR/index.html
/// (one self-contained page, written last), both atomically.
///
/// Library use: `demo::DemoOptions o; o.out_dir = "out"; demo::run_demo(o, {});`

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"

namespace clothsense::demo {

/// Settings of the demo. The defaults are the embedded default run (six garments, about 3–4 minutes on two busy
/// cores); quick() is the small version the tests run.
///
/// Time budget of the default run: ≤ 5 min wall on the 2-core reference machine. The knobs that trade fidelity for
/// time: garment resolution (rest_spacing_m), training-set size, grasps and instances, unfolding pulls and the
/// length of the held sequence.
struct DemoOptions {
  std::string out_dir = "clothsense-demo";  ///< where report.json and index.html go (created)
  std::uint64_t seed = 1;                   ///< everything of the run derives from it

  // --- the pile
  int garments = 6;                 ///< items in the pile: a washcloth first, then the other categories in turn
  double rest_spacing_m = 0.03;     ///< particle spacing of every garment [m] (coarser = faster)
  double texture_px_per_m = 300.0;  ///< garment texture resolution [px/m]
  double size_scale = 0.6;          ///< garment sizes relative to adult sizes (the pile must fit the overhead view);
                                    ///< the washcloth keeps its real size (about 30 cm), it is small already
  double settle_max_time_s = 3.0;   ///< cap of every settle [s]

  // --- classifiers (trained on the fly, never on the pile's own items)
  int training_articles = 3;        ///< training articles per category (seeds disjoint from the pile's)
  int hanging_training_grasps = 3;  ///< grasps per training article (2 views each) [Diss §3.3.1: 10]
  int hanging_query_grasps = 3;     ///< grasps (re-grasps) per lifted item, 2 views each [Diss §3.5.1: 10]
  int lying_instances = 3;          ///< instances per article: 1 flat + drops [Diss §3.3.2.2: 5]

  // --- unfolding and tracking
  int unfolding_max_pulls = 30;     ///< pulls per cloth, both phases [Diss §4.4.4 needed 49]
  /// The cloth is unfolded as a finer model of the same article (same seed): at the pile's spacing a washcloth is
  /// too few particles to fold on itself [m]
  double unfolding_rest_spacing_m = 0.02;
  double hold_phase_s = 1.2;        ///< duration of each motion phase of the held shirt [s]
  double hold_keyframe_dt_s = 0.12;  ///< time between tracked frames [s]

  /// The small version for tests: 2 garments (washcloth, shirt), coarse cloth, 1 training article per category with
  /// one grasp, 3 pulls, a 10-frame held sequence.
  static DemoOptions quick();
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// One item of the pile and what the robot made of it.
struct DemoItem {
  int garment = -1;                 ///< index in the pile
  std::string true_category;        ///< core::category_name
  std::string true_lying_category;  ///< core::lying_category name
  std::uint64_t garment_seed = 0;
  bool isolated = false;            ///< the robot took it out of the pile on its own
  int isolation_round = -1;         ///< the round that took it out
  int attempts = 0;                 ///< bobbing attempts of that round
  std::string hanging_predicted;    ///< multi-view article 1-NN ("" when not isolated)
  std::vector<std::string> hanging_view_predictions;  ///< single-view 1-NN of each view
  std::string lying_predicted;      ///< L-C-S-H
  std::string lying_predicted_lch;  ///< L-C-H
  std::string lying_predicted_baseline;
  std::string lying_improved;       ///< L-C-S-H with unit-free gamma and balanced C (the lying experiment's (*))
  std::string lying_improved_baseline;
  std::string lying_outline;        ///< the outline SVM (ours, the best measured: experiment lying)
  bool unfolded = false;            ///< a cloth-type item went through the unfolding loop
  std::vector<double> pc_flat_curve;   ///< PC_flat at the start and after every pull
  std::vector<double> nc_curve;        ///< normalised coverage at the start and after every pull
};

struct DemoReport {
  nlohmann::json json;              ///< the content of report.json
  std::vector<DemoItem> items;
  std::map<std::string, double> timing_s;  ///< wall time per stage [s] (also json["timing_s"])
  std::string report_path, page_path;
};

/// Runs the demo and writes DIR/report.json and DIR/index.html (last). The output folder is checked first
/// (created and written to) so that an unusable folder fails at once, before any work. Throws clothsense::Error on
/// invalid options, an unusable output folder, or a skill's error.
DemoReport run_demo(const DemoOptions& options, const core::ProgressFn& progress = {});

/// Names of the stages in order (progress and timing_s keys).
const std::vector<std::string>& demo_stage_names();

}  // namespace clothsense::demo
