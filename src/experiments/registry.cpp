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
#include "clothsense/report/report.hpp"

namespace fs = std::filesystem;

namespace clothsense::experiments {

using namespace clothsense::report;  // markdown_table, fixed, seconds_since

const std::vector<ExperimentEntry>& experiment_registry() {
  static const std::vector<ExperimentEntry> entries = {
      {"isolation", "take simulated piles apart one item at a time ([Diss] §3.2, §3.4, Fig. 3.20)",
       [](const ExperimentContext& ctx) { run_isolation_experiment(ctx); }, "2 piles of 3 coarse garments"},
      {"hanging",
       "classify hanging items from silhouettes: leave-one-out (as [Diss]), train-and-test, multi-view and "
       "article-disjoint, the eight tests of [Diss Table 3.3], accuracy against views ([Diss] §3.5, Figs. 3.21-3.24)",
       [](const ExperimentContext& ctx) { run_hanging_experiment(ctx); },
       "small dataset (6 categories x 2 items x 3 grasps x 2 views)"},
      {"lying",
       "classify lying items: baseline SVMs, L-C-H and L-C-S-H on 3, 4 and 7 categories, 5-fold article-disjoint "
       "cross-validation ([Diss] §3.6, Tables 3.4-3.9, 6.1, Fig. 3.25)",
       [](const ExperimentContext& ctx) { run_lying_experiment(ctx); },
       "3 articles per category x 2 instances, small codebook fits; without it [Diss]'s 202 articles x 5 instances"},
      {"unfolding",
       "two-phase unfolding of a washcloth: pulls in eight directions, phase 1 from three starts, both phases, "
       "statistics over seeded starts ([Diss] §4.4, Figs. 4.6-4.11)",
       [](const ExperimentContext& ctx) { run_unfolding_experiment(ctx); },
       "coarse cloth, 2 starts per type, at most 10 pulls"},
      {"pose",
       "track a held garment's mesh in RGB-D video with S+D+C, S+D+B and S+D+C+B: MSE of projected vertices, "
       "vertices viewed, 3-D RMSE ([Diss] §5.5.6, Table 5.1)",
       [](const ExperimentContext& ctx) { run_pose_experiment(ctx); }, "2 articles, short coarse sequences"},
  };
  return entries;
}

void run_all_experiments(const ExperimentContext& ctx, const std::vector<ExperimentEntry>& entries) {
  core::ensure_directory(ctx.out_dir);
  std::string index = "# clothsense: every experiment of [Diss]\n\n";
  index +=
      std::string("Seed ") + std::to_string(ctx.seed) +
      (ctx.quick ? ", quick runs (smoke test: small data, not the [Diss] protocol)." : ", full [Diss] protocols.") +
      "\n\n";
  std::vector<std::vector<std::string>> status;
  std::string bodies, failed;
  const auto& reg = entries;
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
