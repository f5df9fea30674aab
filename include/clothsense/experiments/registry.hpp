#pragma once
/// \file registry.hpp
/// Every experiment driver, in [Diss] order, and `experiment all`.

#include <string>
#include <vector>

#include "clothsense/experiments/context.hpp"

namespace clothsense::experiments {

struct ExperimentEntry {
  std::string name;     ///< CLI name and file stem: "isolation", "hanging", "lying", "unfolding", "pose"
  std::string summary;  ///< one line for --help and the index
  void (*run)(const ExperimentContext& ctx) = nullptr;  ///< the experiment with its default options
  std::string quick_help;                               ///< what --quick runs (its sizes); empty = a generic line
};

/// The experiments clothsense reproduces, in the order of [Diss].
const std::vector<ExperimentEntry>& experiment_registry();

/// Runs every experiment of `entries` (each into ctx.out_dir, with its default options), then writes
/// ctx.out_dir/index.md gathering each experiment's Markdown report (figure links kept relative), with a status line
/// per experiment. An experiment that throws is reported as failed in the index and the others still run; the function
/// then throws clothsense::Error naming the failed ones.
void run_all_experiments(const ExperimentContext& ctx,
                         const std::vector<ExperimentEntry>& entries = experiment_registry());

}  // namespace clothsense::experiments
