#include "clothsense/experiments/context.hpp"

#include <algorithm>
#include <filesystem>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/simulation/datasets.hpp"

namespace fs = std::filesystem;

namespace clothsense::experiments {

std::string data_dir(const ExperimentContext& ctx, const std::string& kind) {
  std::string d = (fs::path(ctx.out_dir) / "data" / kind).string();
  core::ensure_directory(d);
  return d;
}

report::RunInfo run_info(const ExperimentContext& ctx, nlohmann::json options, std::string flags) {
  report::RunInfo run;
  run.out_dir = ctx.out_dir;
  run.seed = ctx.seed;
  run.quick = ctx.quick;
  run.options = std::move(options);
  run.flags = std::move(flags);
  return run;
}

std::optional<std::string> check_range(const std::string& flag, const std::optional<int>& value, int lo, int hi) {
  if (!value || (*value >= lo && *value <= hi)) return std::nullopt;
  return "--" + flag + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
         std::to_string(*value);
}

std::string flag_text(const std::string& flag, const std::optional<int>& value) {
  return value ? " --" + flag + " " + std::to_string(*value) : std::string();
}

namespace {
// Copies `from` to `to` when `to` is missing, written beside it and renamed, so an interrupted merge leaves no
// half file.
void copy_if_missing(const fs::path& from, const fs::path& to) {
  if (fs::exists(to)) return;
  const fs::path tmp = to.string() + ".merge-tmp";
  std::error_code ec;
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(tmp, to, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(to.string(), "cannot copy from " + from.string() + ": " + ec.message());
  }
}

// The same folder of several shards merged into `out`: a dataset (it has generator.json) as one dataset, any
// other folder file by file (cached episodes, features), its subfolders likewise.
void merge_folders(const std::vector<fs::path>& parts, const fs::path& out) {
  for (const fs::path& p : parts)
    if (fs::exists(p / "generator.json")) {
      std::vector<std::string> dirs;
      for (const fs::path& q : parts) dirs.push_back(q.string());
      simulation::merge_dataset_shards(dirs, out.string());
      return;
    }
  core::ensure_directory(out.string());
  std::vector<std::string> subfolders;
  for (const fs::path& p : parts)
    for (const auto& e : fs::directory_iterator(p)) {
      if (e.is_directory()) subfolders.push_back(e.path().filename().string());
      else if (e.is_regular_file()) copy_if_missing(e.path(), out / e.path().filename());
    }
  std::sort(subfolders.begin(), subfolders.end());
  subfolders.erase(std::unique(subfolders.begin(), subfolders.end()), subfolders.end());
  for (const std::string& name : subfolders) {
    std::vector<fs::path> sub;
    for (const fs::path& p : parts)
      if (fs::is_directory(p / name)) sub.push_back(p / name);
    merge_folders(sub, out / name);
  }
}
}  // namespace

void merge_experiment_shards(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw Error("experiment merge", "no shard folders given");
  std::vector<fs::path> parts;
  for (const std::string& d : shard_dirs) {
    if (!fs::is_directory(fs::path(d) / "data")) throw Error(d, "not an experiment output folder (no data/ in it)");
    parts.push_back(fs::path(d) / "data");
  }
  merge_folders(parts, fs::path(out_dir) / "data");
}

nlohmann::json optional_json(const std::optional<int>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

}  // namespace clothsense::experiments
