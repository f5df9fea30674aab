#pragma once
// A subcommand of the clothsense tool: its CLI11 node and what to run when it was parsed.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::app {

struct Command {
  CLI::App* app = nullptr;   ///< the subcommand's parser node (owned by the main App)
  std::function<int()> run;  ///< returns the exit code; throws clothsense::Error on bad input
};

/// Adds every subcommand to `app` (commands.cpp: the one place they are registered).
std::vector<Command> register_commands(CLI::App& app);

/// The group command `name` ("simulate", "classify", "experiment", "unfold", ...) under `app`,
/// created on first use with its description from commands.cpp; it requires one child command.
CLI::App& group_command(CLI::App& app, const std::string& name);

/// --seed on `sub`: a whole number in 0 .. 2^64 - 1, checked as written (CLI11 alone wraps -1 and saturates 2^64 to
/// 18446744073709551615 without a word).
CLI::Option* add_seed_option(CLI::App* sub, std::uint64_t& seed, const std::string& help);

/// A number in [lo, hi] (or (lo, hi] with `open_low`): a CLI11 check whose message names the bounds as written
/// ("must be in (0, 50], got 1e+06"); CLI11's own PositiveNumber printed 1.79e308 as the upper bound. Every option
/// a user can size has an upper bound, so no value makes a command run without end or fill the memory.
CLI::Validator in_range(double lo, double hi, bool open_low = false);

/// --threads on `sub`: worker threads in [1, 256] for work that runs item by item (episodes, articles, dataset
/// units), default the machine's hardware threads. The output does not depend on it.
CLI::Option* add_threads_option(CLI::App* sub, int& threads);

/// --shard i/n on `sub` (scale-out, README "Scaling out"), parsed by parse_shard.
CLI::Option* add_shard_option(CLI::App* sub, std::string& shard, const std::string& help);
/// "i/n" into (index, count); throws clothsense::Error naming --shard unless 0 <= i < n <= 100000.
void parse_shard(const std::string& text, int& index, int& count);

/// --preset on `sub`: "default" (the best method measured, docs/results.md) or "diss" ([Diss]'s method, with the
/// departures that stay marked in the options' documentation). Options given beside it change the preset's values.
CLI::Option* add_preset_option(CLI::App* sub, std::string& preset, const std::string& what_default_is);

/// A colour and a depth file as one frame (isolate, convert): the depth (`depth_scale` units per metre) resampled into
/// the colour image when `registration` is given (core::DepthRegistration::parse: "kinect-sxga" or "SX,SY,OX,OY"),
/// else the two must be the same size. Intrinsics: `camera_json`'s (of the colour image), else a Kinect's (fx = fy =
/// 525 px per 640 px of width, centred). `who` names the command in errors.
core::RgbdFrame read_color_depth_files(const std::string& color, const std::string& depth, double depth_scale,
                                       const std::string& registration, const std::string& camera_json,
                                       const std::string& who);

/// Values given on the command line, applied over a preset's options: `--preset diss --lambda-c 2` is [Diss]'s method
/// with lambda_C = 2, and an option not given keeps the preset's value. `Options` is a skill's options struct; the
/// object must outlive the parse (commands keep their arguments in a shared_ptr).
template <class Options>
class OptionEdits {
 public:
  /// An option taking a value of type T: `set(options, value)` writes it (and may throw clothsense::Error, at run).
  template <class T, class Set>
  CLI::Option* value(CLI::App* sub, const std::string& name, Set set, const std::string& help) {
    return sub->add_option_function<T>(
        name, [this, set](const T& v) { edits_.push_back([set, v](Options& o) { set(o, v); }); }, help);
  }
  /// A flag: `set(options)` applies it.
  template <class Set>
  CLI::Option* flag(CLI::App* sub, const std::string& name, Set set, const std::string& help) {
    return sub->add_flag_callback(name, [this, set] { edits_.push_back(set); }, help);
  }
  /// `preset` with every value given applied.
  Options apply(Options preset) const {
    for (const auto& e : edits_) e(preset);
    return preset;
  }

 private:
  std::vector<std::function<void(Options&)>> edits_;
};

// One function per subcommand file (cmd_<name>.cpp), each adding its node under `app`
// (or under group_command(app, "<group>")).
Command register_convert(CLI::App& app);
Command register_isolate(CLI::App& app);
/// experiment <name> for every registry entry, and experiment all.
std::vector<Command> register_experiment(CLI::App& app);
Command register_classify_hanging(CLI::App& app);
/// simulate <pile|lying|hanging|unfold|track>: one command per dataset kind.
std::vector<Command> register_simulate_dataset(CLI::App& app);
Command register_unfold(CLI::App& app);
Command register_track(CLI::App& app);
Command register_simulate_scene(CLI::App& app);
std::vector<Command> register_classify_lying(CLI::App& app);  // classify lying train|eval|predict
Command register_demo(CLI::App& app);  // clothsense demo

}  // namespace clothsense::app
