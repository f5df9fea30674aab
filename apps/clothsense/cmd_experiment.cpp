// clothsense experiment <name>|all --out DIR [--seed N] [--quick]: reproduce [Diss]'s experiments.
// One leaf command per registry entry (experiments/registry.hpp); each experiment's own flags fill its typed
// options struct (IsolationExperimentOptions, ...), which the driver validates.

#include <cstdio>
#include <functional>
#include <map>
#include <memory>

#include "clothsense/core/task_pool.hpp"
#include "clothsense/experiments/context.hpp"
#include "clothsense/experiments/hanging.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/experiments/registry.hpp"
#include "clothsense/experiments/unfolding.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
namespace ex = clothsense::experiments;

struct ExperimentArgs {
  std::string out;
  std::uint64_t seed = 1;
  bool quick = false;
  bool quiet = false;
  int threads = 1;
  std::string shard;  // "i/n", empty = unsharded
};

void add_common_flags(CLI::App* sub, ExperimentArgs& a, const std::string& quick_help) {
  sub->add_option("--out", a.out, "output folder (created): <name>.json, <name>.md, figures, data/ cache")->required();
  add_seed_option(sub, a.seed, "seed of the generated data and of every random choice (default 1)");
  sub->add_flag(
      "--quick", a.quick,
      "small version for tests and CI, not the [Diss] protocol" + (quick_help.empty() ? "" : ": " + quick_help));
  sub->add_flag("--quiet,--no-progress", a.quiet, "no progress bar");
  add_threads_option(sub, a.threads);
}

ex::ExperimentContext context(const ExperimentArgs& a, core::TaskPool& pool) {
  ex::ExperimentContext ctx;
  ctx.out_dir = a.out;
  ctx.seed = a.seed;
  ctx.quick = a.quick;
  ctx.progress = progress_bar(a.quiet);
  ctx.pool = &pool;
  if (!a.shard.empty()) parse_shard(a.shard, ctx.shard_index, ctx.shard_count);
  return ctx;
}

/// --<name> N into `target` (unset when the flag is not given: the experiment's default).
void add_int(CLI::App* sub, const std::string& name, std::optional<int>& target, const std::string& help) {
  sub->add_option_function<int>(
      "--" + name, [&target](const int& v) { target = v; }, help);
}

using Runner = std::function<void(const ex::ExperimentContext&)>;

// One binder per experiment: adds the experiment's own flags to `sub` and returns what runs it with them.
Runner bind_isolation(CLI::App* sub) {
  auto o = std::make_shared<ex::IsolationExperimentOptions>();
  add_int(sub, "piles", o->piles, "piles to clear (default 20 as the protocol; 2 with --quick)");
  return [o](const ex::ExperimentContext& ctx) { ex::run_isolation_experiment(ctx, *o); };
}

Runner bind_hanging(CLI::App* sub) {
  auto o = std::make_shared<ex::HangingExperimentOptions>();
  sub->add_option("--data", o->data, "use this existing hanging dataset folder instead of generating OUT/data/hanging");
  add_int(sub, "items", o->items,
          "items per category of the generated dataset (default 5 as [Diss]; a reduced protocol)");
  add_int(sub, "grasps", o->grasps,
          "grasps per item of the generated dataset (default 10 as [Diss]; a reduced protocol)");
  add_int(sub, "train-items", o->train_items,
          "beyond [Diss]: items per category of a separate training set of other articles (its own seed), on which "
          "the shape SVM is trained and scored on every protocol view (default 40, quick 2; 0 = none)");
  add_int(sub, "train-grasps", o->train_grasps, "grasps per item of that training set (default 2, quick 1)");
  return [o](const ex::ExperimentContext& ctx) { ex::run_hanging_experiment(ctx, *o); };
}

Runner bind_lying(CLI::App* sub) {
  auto o = std::make_shared<ex::LyingExperimentOptions>();
  add_int(sub, "articles", o->articles,
          "articles of the generated dataset (default 202 as [Diss Table 3.1]; a reduced protocol)");
  add_int(sub, "instances", o->instances, "instances per article (default 5 as [Diss]; a reduced protocol)");
  add_int(sub, "train-articles", o->train_articles,
          "beyond [Diss]: articles of a separate training set of other articles (its own seed, the seven categories "
          "in equal numbers), added to every fold's training articles of the outline SVM (default 140, quick 14; "
          "0 = none)");
  add_int(sub, "train-instances", o->train_instances, "instances per article of that training set (default 2, quick 1)");
  return [o](const ex::ExperimentContext& ctx) { ex::run_lying_experiment(ctx, *o); };
}

Runner bind_unfolding(CLI::App* sub) {
  auto o = std::make_shared<ex::UnfoldingExperimentOptions>();
  add_int(sub, "starts", o->starts, "seeded starts per start type for the statistics (default 20; 2 with --quick)");
  add_int(sub, "max-pulls", o->max_pulls, "pull limit of an episode (default 100 as [Diss]'s runs; 10 with --quick)");
  sub->add_option("--cloths", o->cloths,
                  "beyond [Diss]: also run these cloths (washcloth,towel,tshirt as a comma list, or all) from 20 "
                  "seeded starts each of dropped, folded, two_folds and crumpled (default: [Diss]'s washcloth "
                  "protocol alone)");
  return [o](const ex::ExperimentContext& ctx) { ex::run_unfolding_experiment(ctx, *o); };
}

Runner bind_pose(CLI::App* sub) {
  auto o = std::make_shared<ex::PoseExperimentOptions>();
  sub->add_option("--articles", o->articles, "track-dataset articles (0 = default: 12 as [Diss §5.5], 2 with --quick)");
  sub->add_option("--motion", o->motion,
                  "track only the sequences of this motion (translate, scale, in_plane, out_of_plane, regrasp); "
                  "the report says it is a filtered run");
  sub->add_option_function<int>(
         "--frame-log", [o](const int& v) { o->frame_log = v == 1; },
         "1 = write per-frame diagnostics (JSON + mask/mesh strips) to OUT/pose_frames")
      ->check(CLI::Range(0, 1));
  sub->add_option("--runs", o->runs,
                  "track only the runs of these names (repeat or comma-separate, e.g. 'S+D+C+B dense'); default every "
                  "run; the report says it is a filtered run")
      ->delimiter(',');
  return [o](const ex::ExperimentContext& ctx) { ex::run_pose_experiment(ctx, *o); };
}

const std::map<std::string, Runner (*)(CLI::App*)> kBinders = {{"isolation", bind_isolation},
                                                               {"hanging", bind_hanging},
                                                               {"lying", bind_lying},
                                                               {"unfolding", bind_unfolding},
                                                               {"pose", bind_pose}};
}  // namespace

std::vector<Command> register_experiment(CLI::App& app) {
  CLI::App& group = group_command(app, "experiment");
  std::vector<Command> commands;
  for (const auto& e : ex::experiment_registry()) {
    auto args = std::make_shared<ExperimentArgs>();
    CLI::App* sub = group.add_subcommand(e.name, e.summary);
    add_common_flags(sub, *args, e.quick_help);
    add_shard_option(sub, args->shard,
                     "scale-out: make share i of n (0-based) of the experiment's data (dataset units, episodes) into "
                     "OUT/data and write no report; `clothsense experiment merge` joins the shards' folders and an "
                     "unsharded run there writes the report (every experiment: datasets, episodes, cleared piles)");
    const auto binder = kBinders.find(e.name);
    Runner run = binder != kBinders.end() ? binder->second(sub) : Runner(e.run);
    const std::string name = e.name;
    commands.push_back({sub, [args, run, name]() -> int {
                          core::TaskPool pool(args->threads);
                          const ex::ExperimentContext ctx = context(*args, pool);
                          run(ctx);
                          end_progress();
                          if (ctx.sharded())
                            std::printf("shard %d/%d of %s: its data is in %s/data (no report written)\n",
                                        ctx.shard_index, ctx.shard_count, name.c_str(), args->out.c_str());
                          else
                            std::printf("wrote %s/%s.json, %s.md and figures\n", args->out.c_str(), name.c_str(),
                                        name.c_str());
                          return 0;
                        }});
  }
  auto all_args = std::make_shared<ExperimentArgs>();
  CLI::App* all =
      group.add_subcommand("all", "Run every experiment and write DIR/index.md with every table and figure.");
  add_common_flags(all, *all_args, "every experiment's small version (the CI smoke test)");
  commands.push_back({all, [all_args]() -> int {
                        core::TaskPool pool(all_args->threads);
                        ex::run_all_experiments(context(*all_args, pool));
                        end_progress();
                        std::printf("wrote %s/index.md\n", all_args->out.c_str());
                        return 0;
                      }});
  // experiment merge: the scale-out's last step before the unsharded run.
  auto merge_out = std::make_shared<std::string>();
  auto merge_in = std::make_shared<std::vector<std::string>>();
  CLI::App* merge = group.add_subcommand(
      "merge",
      "Join the output folders of a sharded experiment (each made by `clothsense experiment NAME --shard i/n --out\n"
      "DIR_i`) into --out: its datasets merged as `clothsense simulate merge` does, its cached episodes copied. Then\n"
      "`clothsense experiment NAME --out OUT` finds everything made and writes the report of one unsharded run.");
  merge->add_option("--out", *merge_out, "the merged experiment folder (created; may be one of the shards)")->required();
  merge->add_option("shards", *merge_in, "the shards' output folders")->required()->check(CLI::ExistingDirectory);
  commands.push_back({merge, [merge_out, merge_in]() -> int {
                        ex::merge_experiment_shards(*merge_in, *merge_out);
                        std::printf("merged %zu shard folders into %s/data\n", merge_in->size(), merge_out->c_str());
                        return 0;
                      }});
  return commands;
}

}  // namespace clothsense::app
