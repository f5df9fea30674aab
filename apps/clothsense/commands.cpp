#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>

#include "clothsense/core/depth_registration.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/task_pool.hpp"
#include "command.hpp"

namespace clothsense::app {

CLI::App& group_command(CLI::App& app, const std::string& name) {
  static const std::map<std::string, std::string> kGroups = {
      {"simulate", "Generate simulated scenes and datasets with ground truth (the world)."},
      {"classify", "Train, evaluate and run the clothing classifiers (hanging and lying)."},
      {"experiment", "Reproduce an experiment of [Diss] on simulated data; writes DIR/<name>.json, .md and figures."},
      {"unfold", "Plan unfolding pulls from a height image [Diss ch. 4]."},
  };
  for (CLI::App* sub : app.get_subcommands({}))
    if (sub->get_name() == name) return *sub;
  const auto it = kGroups.find(name);
  CLI::App* group = app.add_subcommand(name, it != kGroups.end() ? it->second : name);
  group->require_subcommand(1);
  return *group;
}

std::vector<Command> register_commands(CLI::App& app) {
  std::vector<Command> commands;
  commands.push_back(register_convert(app));
  commands.push_back(register_isolate(app));
  for (Command& c : register_experiment(app)) commands.push_back(c);
  commands.push_back(register_classify_hanging(app));
  for (Command& c : register_simulate_dataset(app)) commands.push_back(c);
  commands.push_back(register_unfold(app));
  commands.push_back(register_track(app));
  commands.push_back(register_simulate_scene(app));
  for (Command& c : register_classify_lying(app)) commands.push_back(c);
  commands.push_back(register_demo(app));
  return commands;
}

CLI::Option* add_seed_option(CLI::App* sub, std::uint64_t& seed, const std::string& help) {
  const CLI::Validator whole_uint64(
      [](std::string& s) -> std::string {
        const std::string max = "18446744073709551615";
        const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || s.size() > max.size() || (s.size() == max.size() && s > max))
          return "a seed is a whole number in 0.." + max + ", got '" + s + "'";
        return "";
      },
      "UINT64");
  return sub->add_option("--seed", seed, help)->check(whole_uint64);
}

CLI::Option* add_preset_option(CLI::App* sub, std::string& preset, const std::string& what_default_is) {
  return sub
      ->add_option("--preset", preset,
                   "default (" + what_default_is + ") or diss ([Diss]'s method; docs/results.md shows both side by "
                   "side). Options given beside it change the preset's values")
      ->check(CLI::IsMember({"default", "diss"}));
}

CLI::Option* add_threads_option(CLI::App* sub, int& threads) {
  threads = core::hardware_threads();
  return sub
      ->add_option("--threads", threads,
                   "threads for the work that runs item by item (default: the machine's " +
                       std::to_string(threads) + "); the results do not depend on it")
      ->check(in_range(1, 256));
}

CLI::Option* add_shard_option(CLI::App* sub, std::string& shard, const std::string& help) {
  return sub->add_option("--shard", shard, help);
}

void parse_shard(const std::string& s, int& index, int& count) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(s);
    std::size_t a = 0, b = 0;
    index = std::stoi(s.substr(0, slash), &a);
    count = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1) throw std::invalid_argument(s);
  } catch (const std::exception&) {
    throw Error("--shard", "expected i/n (e.g. 0/4), got \"" + s + "\"");
  }
  if (count < 1 || count > 100000 || index < 0 || index >= count)
    throw Error("--shard", "need 0 <= i < n <= 100000, got \"" + s + "\"");
}

CLI::Validator in_range(double lo, double hi, bool open_low) {
  auto text = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  const std::string range = (open_low ? "(" : "[") + text(lo) + ", " + text(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) || (open_low ? v <= lo : v < lo) || v > hi)
          return "must be a number in " + range + ", got '" + s + "'";
        return "";
      },
      "in " + range);
}

core::RgbdFrame read_color_depth_files(const std::string& color, const std::string& depth_path, double depth_scale,
                                       const std::string& registration, const std::string& camera_json,
                                       const std::string& who) {
  core::RgbdFrame f;
  f.color = core::read_color_image(color);
  cv::Mat depth = core::read_depth_png(depth_path, depth_scale);
  if (!registration.empty()) {
    std::string why;
    const auto reg = core::DepthRegistration::parse(registration, &why);
    if (!reg) throw Error(who, "--registration: " + why);
    depth = core::depth_in_color(depth, f.color.size(), *reg);
  } else if (depth.size() != f.color.size()) {
    throw Error(who, "depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                         " does not match colour " + std::to_string(f.color.cols) + "x" +
                         std::to_string(f.color.rows) + ": give --registration (e.g. kinect-sxga)");
  }
  f.depth_m = depth;
  if (!camera_json.empty()) {
    f.camera = core::read_camera_json(camera_json).camera;
  } else {
    const double fx = 525.0 * f.color.cols / 640.0;
    f.camera = core::Camera{fx, fx, (f.color.cols - 1) / 2.0, (f.color.rows - 1) / 2.0, f.color.cols, f.color.rows};
  }
  f.validate(color + " + " + depth_path);
  return f;
}

}  // namespace clothsense::app
