#pragma once
/// \file unfolding.hpp
/// The unfolding experiments of [Diss §4.4] on a simulated washcloth: eight pull directions from one
/// grasp (Figs. 4.6/4.7), phase 1 from the dropped, folded and placed starts (Fig. 4.9), both phases
/// from the folded start until PC_flat > 95% (Figs. 4.10/4.11), and seeded statistics over many starts.

#include "clothsense/experiments/report.hpp"

namespace clothsense::experiments {

/// Writes DIR/unfolding.json (results: directions_difference, phase1, curve, episodes,
/// median_final_pc_flat, success_rate_95, median_pulls_to_95, median_final_nc, diss), DIR/unfolding.md
/// and the figures. Start configurations are cached under DIR/data/unfolding-starts.
void run_unfolding_experiment(const ExperimentContext& ctx);

}  // namespace clothsense::experiments
