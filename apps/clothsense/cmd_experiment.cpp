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

Command register_experiment(CLI::App& app) {
  CLI::App& group = group_command(app, "experiment");
  auto all_args = std::make_shared<ExperimentArgs>();
  CLI::App* all = group.add_subcommand("all", "Run every experiment and write DIR/index.md with every table and figure.");
  add_common_flags(all, *all_args);
  struct Child {
    CLI::App* app;
    const experiments::ExperimentEntry* entry;
    std::shared_ptr<ExperimentArgs> args;
  };
  auto children = std::make_shared<std::vector<Child>>();
  for (const auto& e : experiments::experiment_registry()) {
    auto args = std::make_shared<ExperimentArgs>();
    CLI::App* sub = group.add_subcommand(e.name, e.summary);
    add_common_flags(sub, *args);
    children->push_back({sub, &e, args});
  }
  auto run = [all, all_args, children]() -> int {
    if (all->parsed()) {
      experiments::run_all_experiments(context(*all_args));
      end_progress();
      std::printf("wrote %s/index.md\n", all_args->out.c_str());
      return 0;
    }
    for (const Child& c : *children) {
      if (!c.app->parsed()) continue;
      c.entry->run(context(*c.args));
      end_progress();
      std::printf("wrote %s/%s.json, %s.md and figures\n", c.args->out.c_str(), c.entry->name.c_str(),
                  c.entry->name.c_str());
      return 0;
    }
    return 2;
  };
  return {&group, run};
}

}  // namespace clothsense::app
