// clothsense experiment pose: [Diss §5.5.6, Table 5.1] on the simulated track sequences.

#include <cstdio>
#include <memory>

#include "clothsense/experiments/pose.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct PoseArgs {
  std::string out;
  std::uint64_t seed = 1;
  bool quick = false, quiet = false;
  int articles = 0;
};
}  // namespace

Command register_experiment_pose(CLI::App& app) {
  auto a = std::make_shared<PoseArgs>();
  CLI::App* sub = group_command(app, "experiment").add_subcommand(
      "pose",
      "Tracking of a held garment [Diss §5.5.6, Table 5.1]: generates (or reuses, under OUT/data/track) the world's\n"
      "track sequences, tracks each with S+D+C, S+D+B and S+D+C+B (regrasp also without reinitialisation) and\n"
      "scores MSE of projected vertices [px^2] (all and boundary), vertices viewed [%] and 3-D RMSE [mm].\n"
      "Writes OUT/pose.json, OUT/pose.md and figures.");
  sub->add_option("--out", a->out, "output folder")->required();
  sub->add_option("--seed", a->seed, "seed of the generated data (default 1)");
  sub->add_flag("--quick", a->quick, "the small version (2 articles, short coarse sequences)");
  sub->add_option("--articles", a->articles, "track-dataset articles (0 = default: 12 as [Diss §5.5], 2 with --quick)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--quiet", a->quiet, "no progress bar");
  auto run = [a]() -> int {
    experiments::ExperimentContext ctx;
    ctx.out_dir = a->out;
    ctx.seed = a->seed;
    ctx.quick = a->quick;
    ctx.progress = progress_bar(a->quiet);
    experiments::PoseExperimentOptions po;
    po.articles = a->articles;
    experiments::run_pose_experiment(ctx, po);
    end_progress();
    std::printf("wrote %s/pose.json and pose.md\n", a->out.c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app
