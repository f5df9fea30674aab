#pragma once
/// \file context.hpp
/// What every experiment driver is handed, and the helpers all drivers share: the data cache folder, the
/// report's run description, and the seed of each episode.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "clothsense/core/progress.hpp"
#include "clothsense/report/report.hpp"

namespace clothsense::experiments {

/// The settings every experiment shares (`--out`, `--seed`, `--quick`); each experiment's own options are a
/// typed struct beside it (IsolationExperimentOptions, ...).
struct ExperimentContext {
  std::string out_dir;        ///< created if needed
  std::uint64_t seed = 1;     ///< every random choice of the experiment derives from it
  bool quick = false;         ///< the small version tests and CI run; false = the full [Diss] protocol
  core::ProgressFn progress;  ///< may be empty
};

/// DIR/data/<kind>, created if needed: where an experiment caches the data it generates, so a second
/// run reuses it.
std::string data_dir(const ExperimentContext& ctx, const std::string& kind);

/// The report's description of the run: ctx's folder, seed and size, the experiment's options as JSON, and
/// the flags that were given (named in the Markdown header).
report::RunInfo run_info(const ExperimentContext& ctx, nlohmann::json options, std::string flags);

/// "--<flag> must be in [lo, hi], got v" when `value` is set and out of range; nullopt otherwise.
std::optional<std::string> check_range(const std::string& flag, const std::optional<int>& value, int lo, int hi);
/// " --<flag> v" when `value` is set, "" otherwise (for RunInfo::flags).
std::string flag_text(const std::string& flag, const std::optional<int>& value);
/// `value` as JSON: the number, or null when unset (= the experiment's default).
nlohmann::json optional_json(const std::optional<int>& value);

}  // namespace clothsense::experiments
