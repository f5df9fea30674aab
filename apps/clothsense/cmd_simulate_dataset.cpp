// clothsense simulate <pile|lying|hanging|unfold|track>: generate a labelled dataset in the
// simulated world (docs/formats.md, "Simulated datasets").

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "clothsense/core/error.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {

struct SimulateDatasetArgs {
  std::string out;
  std::uint64_t seed = 1;
  int count = 0;
  int instances = 0;
  int grasps = 0;
  bool quick = false;
  std::string shard;  // "i/n"
  int threads = 1;
  bool quiet = false;
};

const char* describe(const std::string& kind) {
  if (kind == "pile")
    return "Piles of 5-8 garments on the table: overhead stereo pair (left/right, true disparity) and RGB-D,\n"
           "instance masks, the top item's id. Default 20 piles; --quick 1 pile of 5 coarse garments.";
  if (kind == "lying")
    return "Articles lying on the table in [Diss Table 3.1]'s proportions (85 shirts, 30 cloths, 25 pants,\n"
           "25 shorts, 10 dresses, 22 socks, 5 jackets), 5 instances each (1 flat + 4 crumpled drops):\n"
           "overhead RGB-D, mask, true mesh, labels. --count sets the number of articles; --quick 7 articles x 2.";
  if (kind == "hanging")
    return "Hanging items seen by the side camera: 6 categories x 5 items x 10 grasps x 2 views (front, side\n"
           "after a 90 degree turn) = 600 images with silhouettes. --count sets items per category;\n"
           "--quick 2 items x 2 grasps.";
  if (kind == "unfold")
    return "A washcloth started dropped, folded over the table corner and placed [Diss 4.4.3]: overhead RGB-D,\n"
           "true and measured height images. --count sets starts per configuration (default 10, --quick 1).";
  return "Sequences of a shirt / pants / shorts / poster held by two hands: translate, scale, in-plane and\n"
         "out-of-plane rotation, release and regrasp [Diss 5.5], textured and textureless, true mesh per\n"
         "frame. --count sets articles (default 12: 7 shirts, 1 pants, 2 shorts, 2 posters; --quick 2).";
}

}  // namespace

std::vector<Command> register_simulate_dataset(CLI::App& app) {
  CLI::App& group = group_command(app, "simulate");
  std::vector<Command> commands;
  for (const std::string& k : simulation::dataset_kinds()) {
    auto args = std::make_shared<SimulateDatasetArgs>();
    CLI::App* sub = group.add_subcommand(k, describe(k));
    sub->add_option("--out", args->out, "dataset folder (created; an interrupted run resumes there)")->required();
    add_seed_option(sub, args->seed, "base seed: the same seed gives the same bytes");
    sub->add_option("--count", args->count, "dataset size (meaning per kind, see above; 0 = default)")
        ->check(in_range(0, 100000));
    if (k == "lying")
      sub->add_option("--instances", args->instances, "instances per article (default 5: 1 flat + 4 drops; quick 2)")
          ->check(in_range(1, 1000));
    if (k == "hanging")
      sub->add_option("--grasps", args->grasps, "grasps per item (default 10; quick 2)")->check(in_range(1, 1000));
    sub->add_flag("--quick", args->quick, "smallest set that exercises everything (seconds to a minute)");
    add_shard_option(sub, args->shard,
                     "generate share i of n (0-based), e.g. 2/8, into --out: shards may share one folder (index.json "
                     "is written by the run that completes the dataset) or write folders of their own, joined by "
                     "`clothsense simulate merge`");
    add_threads_option(sub, args->threads);
    sub->add_flag("--quiet", args->quiet, "no progress bar");
    auto run = [args, k]() -> int {
      simulation::DatasetOptions o;
      o.out_dir = args->out;
      o.seed = args->seed;
      o.count = args->count;
      o.quick = args->quick;
      o.instances = args->instances;
      o.grasps = args->grasps;
      if (!args->shard.empty()) parse_shard(args->shard, o.shard_index, o.shard_count);
      o.progress = progress_bar(args->quiet);
      core::TaskPool pool(args->threads);
      o.pool = &pool;
      const auto t0 = std::chrono::steady_clock::now();
      const core::DatasetIndex index = simulation::generate_dataset(k, o);
      end_progress();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int units = simulation::dataset_unit_count(k, o);
      std::printf("%s dataset in %s: %zu items present, %d simulations in all, shard %d/%d, %.1f s\n", k.c_str(),
                  o.out_dir.c_str(), index.items.size(), units, o.shard_index, o.shard_count, s);
      std::printf("%s\n", std::filesystem::exists(std::filesystem::path(o.out_dir) / "index.json")
                               ? "index.json written (dataset complete)"
                               : "index.json not written yet (other shards missing)");
      return 0;
    };
    commands.push_back({sub, run});
  }
  // simulate merge: the scale-out's last step.
  auto merge_out = std::make_shared<std::string>();
  auto merge_in = std::make_shared<std::vector<std::string>>();
  CLI::App* merge = group.add_subcommand(
      "merge",
      "Join the folders of a sharded dataset (each made by `clothsense simulate KIND --shard i/n --out DIR_i` with the\n"
      "same settings, e.g. one per Slurm array task or Kubernetes job index) into one dataset: the same bytes as one\n"
      "unsharded run. Checks every shard's settings and that every unit is there before copying anything.");
  merge->add_option("--out", *merge_out, "the merged dataset folder (created; may be one of the shards)")->required();
  merge->add_option("shards", *merge_in, "the shards' dataset folders")->required()->check(CLI::ExistingDirectory);
  commands.push_back({merge, [merge_out, merge_in]() -> int {
                        const core::DatasetIndex index = simulation::merge_dataset_shards(*merge_in, *merge_out);
                        std::printf("%s dataset in %s: %zu items from %zu shard folders, index.json written\n",
                                    index.kind.c_str(), merge_out->c_str(), index.items.size(), merge_in->size());
                        return 0;
                      }});
  return commands;
}

}  // namespace clothsense::app
