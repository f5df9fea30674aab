// clothsense demo: the whole process of [Diss Fig. 1.1] end to end on a simulated laundry pile (demo/demo.hpp).

#include <cstdio>
#include <memory>

#include "clothsense/demo/demo.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct DemoArgs {
  std::string out = "clothsense-demo";
  std::uint64_t seed = 1;
  bool quick = false, quiet = false;
  int garments = 0, pulls = -1;
};
}  // namespace

Command register_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* sub = app.add_subcommand(
      "demo",
      "The whole process of [Diss Fig. 1.1] as one simulated robot: drops a seeded laundry pile (about six garments,\n"
      "a washcloth among them), isolates the items one by one (stereo, segmentation, bobbing), classifies each while\n"
      "hanging (multi-view by re-grasping) and lying on the table (L-C-S-H) with classifiers trained on the fly on a\n"
      "small separately seeded set, flattens the washcloth with the unfolding planner, and tracks a shirt held up by\n"
      "two hands. Writes DIR/report.json and DIR/index.html (one self-contained page; open it in a browser).\n"
      "About 2-5 minutes on two cores, depending on their load; --quick takes well under a minute.");
  sub->add_option("--out", a->out, "output folder (default clothsense-demo); created if missing");
  add_seed_option(sub, a->seed, "seed of the pile, the training set and every simulation (default 1)");
  sub->add_flag("--quick", a->quick,
                "the small version: 2 garments (washcloth, shirt), coarse cloth, 1 training article per category, "
                "3 pulls, a short held sequence");
  sub->add_option("--garments", a->garments, "garments in the pile (default 6, with --quick 2)")->check(CLI::Range(1, 12));
  sub->add_option("--pulls", a->pulls, "most unfolding pulls per cloth (default 30, with --quick 3)")
      ->check(in_range(0, 1000));
  sub->add_flag("--quiet", a->quiet, "no progress bar");
  auto run = [a]() -> int {
    demo::DemoOptions o = a->quick ? demo::DemoOptions::quick() : demo::DemoOptions();
    o.out_dir = a->out;
    o.seed = a->seed;
    if (a->garments > 0) o.garments = a->garments;
    if (a->pulls >= 0) o.unfolding_max_pulls = a->pulls;
    const demo::DemoReport r = demo::run_demo(o, progress_bar(a->quiet));
    end_progress();
    const auto& s = r.json.at("summary");
    const int lying = s.at("lying_classified").get<int>();
    std::printf("isolated %d of %d items; hanging right %d/%d; lying right %d/%d ([Diss] settings), %d/%d (*), "
                "%d/%d (outline SVM); %.0f s\n",
                s.at("isolated").get<int>(), s.at("items").get<int>(), s.at("hanging_correct").get<int>(),
                s.at("hanging_classified").get<int>(), s.at("lying_correct").get<int>(), lying,
                s.at("lying_correct_improved").get<int>(), lying, s.at("lying_outline_correct").get<int>(), lying,
                r.timing_s.count("total") ? r.timing_s.at("total") : 0.0);
    std::printf("wrote %s and %s\n", r.report_path.c_str(), r.page_path.c_str());
    return 0;
  };
  return {sub, run};
}

}  // namespace clothsense::app
