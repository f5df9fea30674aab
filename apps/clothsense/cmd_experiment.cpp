// clothsense experiment <name>|all --out DIR [--seed N] [--quick]: reproduce [Diss]'s experiments.

#include <cstdio>

#include "clothsense/experiments/registry.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct ExperimentArgs {
  std::string out;
  std::uint64_t seed = 1;
  bool quick = false;
  bool no_progress = false;
};

void add_common_flags(CLI::App* sub, ExperimentArgs& a) {
  sub->add_option("--out", a.out, "output folder: <name>.json, <name>.md, figures, data/ cache")->required();
  sub->add_option("--seed", a.seed, "seed of every random choice (default 1)");
  sub->add_flag("--quick", a.quick, "small version for tests and CI (not the [Diss] protocol)");
  sub->add_flag("--no-progress", a.no_progress, "no progress bar");
}

experiments::ExperimentContext context(const ExperimentArgs& a) {
  return {a.out, a.seed, a.quick, progress_bar(a.no_progress)};
}
}  // namespace

std::vector<Command> register_experiment(CLI::App& app) {
  CLI::App& group = group_command(app, "experiment");
  std::vector<Command> commands;
  auto all_args = std::make_shared<ExperimentArgs>();
  CLI::App* all = group.add_subcommand("all", "Run every experiment and write DIR/index.md with every table and figure.");
  add_common_flags(all, *all_args);
  commands.push_back({all, [all_args]() -> int {
                        experiments::run_all_experiments(context(*all_args));
                        end_progress();
                        std::printf("wrote %s/index.md\n", all_args->out.c_str());
                        return 0;
                      }});
  // One leaf command per registry entry that has no command of its own.
  for (const auto& e : experiments::experiment_registry()) {
    if (e.has_own_command) continue;
    auto args = std::make_shared<ExperimentArgs>();
    CLI::App* sub = group.add_subcommand(e.name, e.summary);
    add_common_flags(sub, *args);
    const experiments::ExperimentEntry* entry = &e;
    commands.push_back({sub, [args, entry]() -> int {
                          entry->run(context(*args));
                          end_progress();
                          std::printf("wrote %s/%s.json, %s.md and figures\n", args->out.c_str(), entry->name.c_str(),
                                      entry->name.c_str());
                          return 0;
                        }});
  }
  return commands;
}

}  // namespace clothsense::app
