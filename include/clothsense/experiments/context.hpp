#pragma once
/// \file context.hpp
/// What every experiment driver is handed, and the helpers all drivers share: the data cache folder, the
/// report's run description, and the seed of each episode.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/report/report.hpp"

namespace clothsense::experiments {

/// The settings every experiment shares (`--out`, `--seed`, `--quick`); each experiment's own options are a
/// typed struct beside it (IsolationExperimentOptions, ...).
struct ExperimentContext {
  std::string out_dir;        ///< created if needed
  std::uint64_t seed = 1;     ///< every random choice of the experiment derives from it
  bool quick = false;         ///< the small version tests and CI run; false = the full [Diss] protocol
  core::ProgressFn progress;  ///< may be empty
  /// Episodes, piles, articles and dataset units in parallel on its threads; null = one thread. The results are
  /// the same bytes whatever the thread count (each item takes its seed from its index).
  core::TaskPool* pool = nullptr;
  /// Scale-out (README, "Scaling out"): with shard_count > 1 the run makes only its share of the experiment's
  /// data (dataset units and cached episodes k with k % shard_count == shard_index) into out_dir/data and writes
  /// no report; the shards' folders merged (merge_experiment_shards) and run once unsharded give the report of
  /// one unsharded run.
  int shard_index = 0;
  int shard_count = 1;
  bool sharded() const { return shard_count > 1; }
  /// Whether item k of a sharded loop is this run's.
  bool mine(std::size_t k) const { return static_cast<int>(k % static_cast<std::size_t>(shard_count)) == shard_index; }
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
/// Merges the output folders of sharded runs of one experiment (`shard_dirs`, each OUT_i of
/// `clothsense experiment NAME --shard i/n --out OUT_i`) into `out_dir`: every dataset under data/ with
/// simulation::merge_dataset_shards, every other cached file of data/ copied when `out_dir` lacks it. Throws
/// clothsense::Error (before copying anything of that dataset) when a dataset's shards differ or miss units.
void merge_experiment_shards(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// `value` as JSON: the number, or null when unset (= the experiment's default).
nlohmann::json optional_json(const std::optional<int>& value);

}  // namespace clothsense::experiments
