#pragma once
/// \file isolation.hpp
/// The extraction / isolation experiment of [Diss §3.4, Fig. 3.20]: simulated piles taken apart one item at a time by
/// the isolation skill (clothsense::isolation::clear_pile) driving the simulator's SimRobot and looking through the
/// simulated overhead stereo pair, scored against the world's ground truth.

#include <cstdint>
#include <string>
#include <vector>

#include "clothsense/experiments/context.hpp"
#include "clothsense/isolation/extraction.hpp"

namespace clothsense::experiments {

/// One simulated pile and how the skill runs on it.
struct IsolationPileOptions {
  int garments = 3;                 ///< items in the pile
  double rest_spacing_m = 0.03;     ///< garment particle spacing [m] (coarser = faster)
  double texture_px_per_m = 300.0;  ///< garment texture resolution [px/m]
  double size_scale = 0.6;          ///< garment sizes relative to adult sizes (a pile must fit the overhead view)
  double settle_max_time_s = 3.0;   ///< cap of every settle [s]
  double robot_speed_m_s = 0.5;     ///< arm speed [m/s]
  /// The skill's settings (isolation_pile_defaults: [Diss]'s, ExtractionOptions::diss(), with the cell's aside point)
  isolation::ExtractionOptions extraction;
  std::string cache_dir;                    ///< where the settled pile is kept for the next run ("" = no cache)
  bool keep_figures = false;                ///< collect the Fig. 3.20 images of every extracted item
  /// Beyond [Diss]: also match every analysed pair with each of stereo_engine_settings() and score it
  /// (IsolationPileResult::engine_*); the skill still uses extraction's own stereo.
  bool score_stereo_engines = false;
};

/// A stereo matcher scored beside the skill's own on the same pairs.
struct StereoEngineSetting {
  std::string key, label;
  stereo::BlockMatchingOptions options;  ///< search range, window and check as the skill's
};
/// The matchers the experiment compares ([Diss]'s SAD, OpenCV's StereoBM and StereoSGBM, with and without their
/// filters), each with `base`'s window, range, gain matching and left-right check.
std::vector<StereoEngineSetting> stereo_engine_settings(const stereo::BlockMatchingOptions& base);

/// What happened to one pile.
struct IsolationPileResult {
  int items = 0;                                        ///< garments in the pile
  int extracted = 0;                                    ///< garments off the table at the end (ground truth)
  int left_on_table = 0;                                ///< garments still on the table at the end
  bool cleared = false;                                 ///< nothing left on the table
  std::string stop_reason;                              ///< the loop's ("cleared", "failed_rounds", "max_items")
  int rounds = 0, attempts = 0;                         ///< analyses that led to bobbing, bobbing attempts in all
  std::vector<isolation::ExtractionRound> loop_rounds;  ///< the loop's own record of every round
  std::vector<int> attempts_per_item;        ///< attempts of each round that ended in a success the world confirms
  int multi_picks = 0;                       ///< grasps that lifted more than one garment out of the pile
  int false_success = 0;                     ///< frame differencing said yes, no garment came out
  int missed = 0;                            ///< a garment came out, frame differencing said no
  std::vector<double> grasp_height_error_m;  ///< estimated minus true height at each grasp point [m]
  long long fg_px = 0, fg_valid_px = 0, fg_bad_px = 0;  ///< stereo on true foreground, summed over analyses
  /// With score_stereo_engines: fg_valid_px and fg_bad_px of each of stereo_engine_settings() on the same pixels.
  std::vector<long long> engine_valid_px, engine_bad_px;
  /// Fig. 3.20 per extracted item: overhead image, segmentation, top region + grasp point, side view.
  std::vector<std::vector<cv::Mat>> figure_columns;
  double simulate_s = 0, skill_s = 0;  ///< wall time building the pile, running the loop [s]
};

/// The experiment's settings of a pile: coarse garments for `quick`, the aside point beyond the cell's table edge.
IsolationPileOptions isolation_pile_defaults(bool quick);

/// Builds (or reads from the cache) pile `pile_seed` and clears it with the skill.
IsolationPileResult run_isolation_pile(std::uint64_t pile_seed, const IsolationPileOptions& options);

/// The experiment's own options (beside ExperimentContext).
struct IsolationExperimentOptions {
  std::optional<int> piles;  ///< piles to clear, in [1, 1000]; unset = 20 as the protocol, 2 with --quick
  std::optional<std::string> validate() const;  ///< nullopt = valid
  nlohmann::json to_json() const;
  std::string flags() const;  ///< the options that were set, as command-line flags
};

/// `clothsense experiment isolation`: full = 20 piles of 5–8 garments, quick = 2 piles of 3.
/// Writes DIR/isolation.json (results.variants.<diss|guarded>: {piles, items, extracted, cleared_fraction,
/// piles_cleared, piles_cleared_interval_95 (Wilson, [low, high]), attempts_mean, attempts_max, multi_picks,
/// false_success, stereo_bad_pixel_rate, stereo_density, ...}; results.stereo_engines.<key>: {label,
/// stereo_bad_pixel_rate, stereo_density} of each of stereo_engine_settings() on the [Diss] loop's pairs),
/// DIR/isolation.md and the figures.
void run_isolation_experiment(const ExperimentContext& ctx, const IsolationExperimentOptions& options = {});

}  // namespace clothsense::experiments
