// clothsense experiment lying: [Diss §3.6] lying classification (Tables 3.4-3.9, 6.1, Fig. 3.25).

#include <cstdio>
#include <memory>

#include "clothsense/experiments/lying.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct ExperimentLyingArgs {
  std::string out;
  std::uint64_t seed = 1;
  bool quick = false;
  bool quiet = false;
};
}  // namespace

Command register_experiment_lying(CLI::App& app) {
  auto args = std::make_shared<ExperimentLyingArgs>();
  CLI::App* sub = group_command(app, "experiment")
                      .add_subcommand("lying",
                                      "Lying classification [Diss 3.6]: baseline SVMs, L-C-H and L-C-S-H on 3, 4 and 7\n"
                                      "categories with local, global and local+global features, 5-fold article-disjoint\n"
                                      "cross-validation on the simulated lying dataset (generated and cached under\n"
                                      "OUT/data/). Writes OUT/lying.json, OUT/lying.md (our Table 6.1 beside [Diss]'s)\n"
                                      "and the figures (confusion matrices, selection-mask curves as Fig. 3.25).");
  sub->add_option("--out", args->out, "output folder (created if needed)")->required();
  sub->add_option("--seed", args->seed, "seed of the dataset, folds and SVM inner folds");
  sub->add_flag("--quick", args->quick,
                "small version: 3 articles per category x 2 instances, small codebook fits (well under 2 minutes\n"
                "once built); without it the full [Diss] protocol, 202 articles x 5 instances");
  sub->add_flag("--quiet", args->quiet, "no progress bar");
  auto run = [args]() -> int {
    experiments::ExperimentContext ctx;
    ctx.out_dir = args->out;
    ctx.seed = args->seed;
    ctx.quick = args->quick;
    ctx.progress = progress_bar(args->quiet);
    experiments::run_lying_experiment(ctx);
    end_progress();
    std::printf("wrote %s/lying.json and %s/lying.md\n", args->out.c_str(), args->out.c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app
