// clothsense experiment hanging: [Diss §3.5, Figs. 3.21–3.24] on the simulated hanging dataset.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "clothsense/experiments/hanging.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct ExperimentHangingArgs {
  std::string out, data;
  std::uint64_t seed = 1;
  bool quick = false, quiet = false;
};
}  // namespace

Command register_experiment_hanging(CLI::App& app) {
  auto args = std::make_shared<ExperimentHangingArgs>();
  CLI::App* sub = group_command(app, "experiment").add_subcommand(
      "hanging",
      "Hanging classification [Diss §3.5]: leave-one-out (as [Diss]), train-and-test, multi-view (interactive\n"
      "perception) and article-disjoint leave-one-out, each for the eight tests of [Diss Table 3.3], plus the\n"
      "accuracy against the number of views. Writes OUT/hanging.json, OUT/hanging.md and figures.");
  sub->add_option("--out", args->out, "output folder (created); the dataset is cached in OUT/data/hanging")->required();
  sub->add_option("--seed", args->seed, "seed of the dataset and of every random choice (default 1)");
  sub->add_flag("--quick", args->quick, "small dataset (6 categories × 2 items × 3 grasps × 2 views), well under 2 minutes");
  sub->add_option("--data", args->data, "use this existing hanging dataset folder instead of OUT/data/hanging");
  sub->add_flag("--quiet", args->quiet, "no progress bar");
  auto run = [args]() -> int {
    experiments::ExperimentContext ctx;
    ctx.out_dir = args->out;
    ctx.seed = args->seed;
    ctx.quick = args->quick;
    ctx.progress = progress_bar(args->quiet);
    if (args->data.empty()) experiments::run_hanging_experiment(ctx);
    else experiments::run_hanging_experiment_on(args->data, ctx);
    end_progress();
    std::printf("wrote %s\n", (std::filesystem::path(args->out) / "hanging.md").string().c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app
