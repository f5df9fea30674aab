// clothsense simulate <pile|lying|hanging|unfold|track>: generate a labelled dataset in the
// simulated world (docs/formats.md, "Simulated datasets").

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "clothsense/core/error.hpp"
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
  bool quiet = false;
};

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
  if (count < 1 || index < 0 || index >= count)
    throw Error("--shard", "need 0 <= i < n, got \"" + s + "\"");
}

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
    sub->add_option("--shard", args->shard, "generate share i of n (0-based), e.g. 2/8; index.json is written "
                                            "by the run that completes the dataset");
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
  return commands;
}

}  // namespace clothsense::app
