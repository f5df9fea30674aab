#include <cmath>
#include <cstdio>
#include <map>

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

}  // namespace clothsense::app
