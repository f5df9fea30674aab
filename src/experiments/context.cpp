#include "clothsense/experiments/context.hpp"

#include <filesystem>

#include "clothsense/core/atomic_file.hpp"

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

nlohmann::json optional_json(const std::optional<int>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

}  // namespace clothsense::experiments
