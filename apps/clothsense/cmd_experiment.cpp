// clothsense experiment <name>|all --out DIR [--seed N] [--quick]: reproduce [Diss]'s experiments.
// One leaf command per registry entry (experiments/registry.hpp), with the entry's extra options.

#include <cstdio>
#include <memory>

#include "clothsense/experiments/registry.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct ExperimentArgs {
  std::string out;
  std::uint64_t seed = 1;
  bool quick = false;
  bool quiet = false;
  std::map<std::string, std::string> options;
};

void add_common_flags(CLI::App* sub, ExperimentArgs& a, const std::string& quick_help) {
  sub->add_option("--out", a.out, "output folder (created): <name>.json, <name>.md, figures, data/ cache")->required();
  sub->add_option("--seed", a.seed, "seed of the generated data and of every random choice (default 1)");
  sub->add_flag("--quick", a.quick,
                "small version for tests and CI, not the [Diss] protocol" + (quick_help.empty() ? "" : ": " + quick_help));
  sub->add_flag("--quiet,--no-progress", a.quiet, "no progress bar");
}

experiments::ExperimentContext context(const ExperimentArgs& a) {
  experiments::ExperimentContext ctx;
  ctx.out_dir = a.out;
  ctx.seed = a.seed;
  ctx.quick = a.quick;
  ctx.progress = progress_bar(a.quiet);
  ctx.options = a.options;
  return ctx;
}
}  // namespace

std::vector<Command> register_experiment(CLI::App& app) {
  CLI::App& group = group_command(app, "experiment");
  std::vector<Command> commands;
  for (const auto& e : experiments::experiment_registry()) {
    auto args = std::make_shared<ExperimentArgs>();
    CLI::App* sub = group.add_subcommand(e.name, e.summary);
    add_common_flags(sub, *args, e.quick_help);
    for (const auto& option : e.options) sub->add_option("--" + option.name, args->options[option.name], option.help);
    const experiments::ExperimentEntry* entry = &e;
    commands.push_back({sub, [args, entry]() -> int {
                          // Options left unset on the command line mean the experiment's default.
                          for (auto it = args->options.begin(); it != args->options.end();)
                            it = it->second.empty() ? args->options.erase(it) : std::next(it);
                          entry->run(context(*args));
                          end_progress();
                          std::printf("wrote %s/%s.json, %s.md and figures\n", args->out.c_str(), entry->name.c_str(),
                                      entry->name.c_str());
                          return 0;
                        }});
  }
  auto all_args = std::make_shared<ExperimentArgs>();
  CLI::App* all = group.add_subcommand("all", "Run every experiment and write DIR/index.md with every table and figure.");
  add_common_flags(all, *all_args, "every experiment's small version (the CI smoke test)");
  commands.push_back({all, [all_args]() -> int {
                        experiments::run_all_experiments(context(*all_args));
                        end_progress();
                        std::printf("wrote %s/index.md\n", all_args->out.c_str());
                        return 0;
                      }});
  return commands;
}

}  // namespace clothsense::app
