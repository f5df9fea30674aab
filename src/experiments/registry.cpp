#include "clothsense/experiments/registry.hpp"

#include <chrono>
#include <filesystem>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/experiments/hanging.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/experiments/lying.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/experiments/unfolding.hpp"

namespace fs = std::filesystem;

namespace clothsense::experiments {

namespace {
// The entries' wrappers turn ctx.options (strings from the command line) into each driver's options.

void run_hanging(const ExperimentContext& ctx) {
  const auto data = ctx.options.find("data");
  if (data == ctx.options.end() || data->second.empty()) run_hanging_experiment(ctx);
  else run_hanging_experiment_on(data->second, ctx);
}

void run_pose(const ExperimentContext& ctx) {
  PoseExperimentOptions po;
  po.articles = option_int(ctx, "pose", "articles", po.articles, 0, 1000);
  if (const auto m = ctx.options.find("motion"); m != ctx.options.end()) po.motion = m->second;
  po.frame_log = option_int(ctx, "pose", "frame-log", 0, 0, 1) == 1;
  run_pose_experiment(ctx, po);
}
}  // namespace

const std::vector<ExperimentEntry>& experiment_registry() {
  static const std::vector<ExperimentEntry> entries = {
      {"isolation", "take simulated piles apart one item at a time ([Diss] §3.2, §3.4, Fig. 3.20)",
       run_isolation_experiment, "2 piles of 3 coarse garments",
       {{"piles", "piles to clear (default 20 as the protocol; 2 with --quick)"}}},
      {"hanging",
       "classify hanging items from silhouettes: leave-one-out (as [Diss]), train-and-test, multi-view and "
       "article-disjoint, the eight tests of [Diss Table 3.3], accuracy against views ([Diss] §3.5, Figs. 3.21-3.24)",
       run_hanging, "small dataset (6 categories x 2 items x 3 grasps x 2 views)",
       {{"data", "use this existing hanging dataset folder instead of generating OUT/data/hanging"},
        {"items", "items per category of the generated dataset (default 5 as [Diss]; a reduced protocol)"},
        {"grasps", "grasps per item of the generated dataset (default 10 as [Diss]; a reduced protocol)"}}},
      {"lying",
       "classify lying items: baseline SVMs, L-C-H and L-C-S-H on 3, 4 and 7 categories, 5-fold article-disjoint "
       "cross-validation ([Diss] §3.6, Tables 3.4-3.9, 6.1, Fig. 3.25)",
       run_lying_experiment,
       "3 articles per category x 2 instances, small codebook fits; without it [Diss]'s 202 articles x 5 instances",
       {{"articles", "articles of the generated dataset (default 202 as [Diss Table 3.1]; a reduced protocol)"},
        {"instances", "instances per article (default 5 as [Diss]; a reduced protocol)"}}},
      {"unfolding",
       "two-phase unfolding of a washcloth: pulls in eight directions, phase 1 from three starts, both phases, "
       "statistics over seeded starts ([Diss] §4.4, Figs. 4.6-4.11)",
       run_unfolding_experiment, "coarse cloth, 2 starts per type, at most 10 pulls",
       {{"starts", "seeded starts per start type for the statistics (default 20; 2 with --quick)"},
        {"max-pulls", "pull limit of an episode (default 100 as [Diss]'s runs; 10 with --quick)"}}},
      {"pose",
       "track a held garment's mesh in RGB-D video with S+D+C, S+D+B and S+D+C+B: MSE of projected vertices, "
       "vertices viewed, 3-D RMSE ([Diss] §5.5.6, Table 5.1)",
       run_pose, "2 articles, short coarse sequences",
       {{"articles", "track-dataset articles (0 = default: 12 as [Diss §5.5], 2 with --quick)"},
        {"motion", "track only the sequences of this motion (translate, scale, in_plane, out_of_plane, regrasp); "
                   "the report says it is a filtered run"},
        {"frame-log", "1 = write per-frame diagnostics (JSON + mask/mesh strips) to OUT/pose_frames"}}},
  };
  return entries;
}

void run_all_experiments(const ExperimentContext& ctx) {
  core::ensure_directory(ctx.out_dir);
  std::string index = "# clothsense: every experiment of [Diss]\n\n";
  index += std::string("Seed ") + std::to_string(ctx.seed) + (ctx.quick ? ", quick runs (smoke test: small data, not the [Diss] protocol)." : ", full [Diss] protocols.") + "\n\n";
  std::vector<std::vector<std::string>> status;
  std::string bodies, failed;
  const auto& reg = experiment_registry();
  for (std::size_t i = 0; i < reg.size(); ++i) {
    const ExperimentEntry& e = reg[i];
    core::report(ctx.progress, "experiment " + e.name, i, reg.size());
    const auto start = std::chrono::steady_clock::now();
    try {
      e.run(ctx);
      status.push_back({e.name, e.summary, "ok", fixed(seconds_since(start), 1) + " s"});
      const fs::path md = fs::path(ctx.out_dir) / (e.name + ".md");
      std::string text = fs::exists(md) ? core::read_text_file(md.string()) : std::string("(no report written)\n");
      // Demote the report's headings one level under the index.
      std::string demoted;
      bool line_start = true;
      for (char c : text) {
        if (line_start && c == '#') demoted += '#';
        demoted += c;
        line_start = c == '\n';
      }
      bodies += demoted + "\n";
    } catch (const std::exception& ex) {
      status.push_back({e.name, e.summary, std::string("FAILED: ") + ex.what(), fixed(seconds_since(start), 1) + " s"});
      failed += (failed.empty() ? "" : ", ") + e.name;
    }
  }
  core::report(ctx.progress, "experiments", reg.size(), reg.size());
  index += markdown_table({"experiment", "what", "status", "time"}, status) + "\n" + bodies;
  core::write_text_file((fs::path(ctx.out_dir) / "index.md").string(), index);
  if (!failed.empty()) throw Error("experiment all", "failed: " + failed + " (see " + ctx.out_dir + "/index.md)");
}

}  // namespace clothsense::experiments
