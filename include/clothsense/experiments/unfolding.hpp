#pragma once
/// \file unfolding.hpp
/// The unfolding experiments of [Diss §4.4] on a simulated washcloth: eight pull directions from one
/// grasp (Figs. 4.6/4.7), phase 1 from the dropped, folded and placed starts (Fig. 4.9), both phases
/// from the folded start until PC_flat > 95% (Figs. 4.10/4.11), and seeded statistics over many starts.

#include "clothsense/experiments/context.hpp"

namespace clothsense::experiments {

/// The experiment's own options (beside ExperimentContext).
struct UnfoldingExperimentOptions {
  std::optional<int> starts;     ///< seeded starts per start type, in [1, 1000]; unset = 20, 2 with --quick
  std::optional<int> max_pulls;  ///< pull limit of an episode, in [1, 10000]; unset = 100 as [Diss], 10 with --quick
  /// Beyond [Diss] (issue 19): the cloths of the extended protocol, a comma list of "washcloth", "towel", "tshirt",
  /// or "all" (the three); empty = [Diss]'s washcloth protocol alone. Each listed cloth is run from 20 (quick: 2)
  /// seeded starts each of dropped, folded (over the table's edge), two_folds and crumpled, beside [Diss]'s 60.
  std::string cloths;
  std::optional<std::string> validate() const;  ///< nullopt = valid
  nlohmann::json to_json() const;
  std::string flags() const;  ///< the options that were set, as command-line flags
};

/// Writes DIR/unfolding.json (results: directions_difference, phase1, curve, episodes,
/// median_final_pc_flat, success_rate_95, episodes_reaching_95, success_rate_95_interval_95 (Wilson, [low, high]),
/// median_pulls_to_95, median_final_nc, diss; methods[method][cloth][start], best, best_pooled), DIR/unfolding.md
/// and the figures. Start configurations are cached under DIR/data/unfolding-starts.
void run_unfolding_experiment(const ExperimentContext& ctx, const UnfoldingExperimentOptions& options = {});

}  // namespace clothsense::experiments
