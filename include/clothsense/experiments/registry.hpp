#pragma once
/// \file registry.hpp
/// Every experiment driver, in [Diss] order, and `experiment all`.

#include <string>
#include <vector>

#include "clothsense/experiments/report.hpp"

namespace clothsense::experiments {

/// One extra option an experiment takes beside the common ones (--out, --seed, --quick, --quiet):
/// `clothsense experiment <name> --<name> VALUE` puts VALUE into ExperimentContext::options[name].
struct ExperimentOption {
  std::string name;  ///< flag name without dashes, e.g. "data"
  std::string help;  ///< one line for --help, saying the default
};

struct ExperimentEntry {
  std::string name;     ///< CLI name and file stem: "isolation", "hanging", "lying", "unfolding", "pose"
  std::string summary;  ///< one line for --help and the index
  void (*run)(const ExperimentContext& ctx) = nullptr;
  std::string quick_help;                ///< what --quick runs (its sizes); empty = a generic line
  std::vector<ExperimentOption> options; ///< extra options (read by `run` from ctx.options)
};

/// The experiments clothsense reproduces, in the order of [Diss].
const std::vector<ExperimentEntry>& experiment_registry();

/// Runs every experiment (each into ctx.out_dir), then writes ctx.out_dir/index.md gathering each
/// experiment's Markdown report (figure links kept relative), with a status line per experiment.
/// An experiment that throws is reported as failed in the index and the others still run; the
/// function then throws clothsense::Error naming the failed ones.
void run_all_experiments(const ExperimentContext& ctx);

}  // namespace clothsense::experiments
