// `clothsense demo`: the whole process of [Diss Fig. 1.1] as one simulated robot, end to end (demo.hpp). This file
// runs the stages (demo_*.cpp) in order, gathers report.json and writes the page (demo_page.cpp).

#include "clothsense/demo/demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/staged_folder.hpp"
#include "clothsense/report/report.hpp"
#include "clothsense/version.hpp"
#include "demo_page.hpp"
#include "demo_stages.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace clothsense::demo {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

DemoOptions DemoOptions::quick() {
  // The small version for tests (well under a minute on an idle machine): the washcloth and one shirt, coarse
  // garments, one training article per category, one grasp per item, a few pulls, a short held sequence.
  DemoOptions o;
  o.garments = 2;
  o.rest_spacing_m = 0.04;
  o.settle_max_time_s = 2.0;
  o.training_articles = 1;
  o.hanging_training_grasps = 1;
  o.hanging_query_grasps = 1;
  o.lying_instances = 2;
  o.unfolding_max_pulls = 3;
  o.unfolding_rest_spacing_m = 0.03;
  o.hold_phase_s = 0.3;
  o.hold_keyframe_dt_s = 0.15;
  return o;
}

std::optional<std::string> DemoOptions::validate() const {
  if (out_dir.empty()) return "out_dir must not be empty";
  if (garments < 1 || garments > 12) return "garments must be in 1..12";
  if (!(rest_spacing_m >= 0.01 && rest_spacing_m <= 0.08)) return "rest_spacing_m must be in [0.01, 0.08] m";
  if (!(texture_px_per_m >= 50)) return "texture_px_per_m must be >= 50";
  if (!(size_scale > 0.2 && size_scale <= 1.5)) return "size_scale must be in (0.2, 1.5]";
  if (!(settle_max_time_s > 0)) return "settle_max_time_s must be > 0";
  if (training_articles < 1) return "training_articles must be >= 1";
  if (hanging_training_grasps < 1 || hanging_query_grasps < 1) return "hanging grasps must be >= 1";
  if (lying_instances < 1) return "lying_instances must be >= 1";
  if (unfolding_max_pulls < 0) return "unfolding_max_pulls must be >= 0";
  if (!(unfolding_rest_spacing_m >= 0.01 && unfolding_rest_spacing_m <= 0.08))
    return "unfolding_rest_spacing_m must be in [0.01, 0.08] m";
  if (!(hold_phase_s > 0) || !(hold_keyframe_dt_s > 0) || hold_keyframe_dt_s > hold_phase_s)
    return "hold_phase_s and hold_keyframe_dt_s must be > 0, the frame spacing at most one phase";
  return std::nullopt;
}

const std::vector<std::string>& demo_stage_names() {
  static const std::vector<std::string> k = {"training", "pile",      "isolation", "hanging",
                                             "lying",    "unfolding", "tracking",  "report"};
  return k;
}

namespace {

using Clock = std::chrono::steady_clock;

/// The demo's steps on the terminal and their wall times under DemoReport::timing_s (stage names of
/// demo_stage_names(); "pile" and "isolation" are one step, so there is one step fewer than stages).
class StageClock {
 public:
  StageClock(const core::ProgressFn& progress, DemoReport& rep)
      : progress_(progress), rep_(rep), n_steps_(demo_stage_names().size() - 1) {}
  void begin(const std::string& what) {
    t_stage_ = Clock::now();
    core::report(progress_, "demo " + std::to_string(step_no_ + 1) + "/" + std::to_string(n_steps_) + ": " + what,
                 step_no_, n_steps_);
  }
  void end() {
    rep_.timing_s[demo_stage_names()[stage_no_++]] = seconds_since(t_stage_);
    ++step_no_;
  }
  /// Ends the step of the two stages "pile" (`first_s`) and "isolation" (the rest).
  void end_two(double first_s) {
    rep_.timing_s[demo_stage_names()[stage_no_]] = first_s;
    rep_.timing_s[demo_stage_names()[stage_no_ + 1]] = seconds_since(t_stage_) - first_s;
    stage_no_ += 2;
    ++step_no_;
  }
  /// A stage's own progress, prefixed with its step number so the terminal shows where the run is.
  core::ProgressFn sub() const {
    if (!progress_) return core::ProgressFn();
    return [this](const core::Progress& p) {
      core::report(progress_, "  " + std::to_string(step_no_ + 1) + "/" + std::to_string(n_steps_) + " " + p.stage,
                   p.done, p.total);
    };
  }
  double stage_s() const { return seconds_since(t_stage_); }
  double total_s() const { return seconds_since(t_total_); }
  void done() const { core::report(progress_, "demo done", n_steps_, n_steps_); }

 private:
  const core::ProgressFn& progress_;
  DemoReport& rep_;
  std::size_t n_steps_, stage_no_ = 0, step_no_ = 0;
  Clock::time_point t_total_ = Clock::now(), t_stage_ = Clock::now();
};

/// The items of the pile (in pile order) with what isolation found; returns the garments in the order the robot
/// isolated them.
std::vector<int> gather_items(const DemoRun& run, DemoReport& rep) {
  // The items, in the order the robot isolated them, then those it left on the table.
  for (std::size_t g = 0; g < run.isolation.garments.size(); ++g) {
    DemoItem it;
    it.garment = static_cast<int>(g);
    const simulation::Garment& gar = run.isolation.garments[g];
    it.true_category = core::category_name(gar.category);
    it.true_lying_category = core::lying_category(gar.category).value_or("");
    it.garment_seed = gar.seed;
    rep.items.push_back(it);
  }
  for (const IsolationRoundRecord& r : run.isolation.rounds)
    for (int g : r.lifted) {
      DemoItem& it = rep.items[static_cast<std::size_t>(g)];
      if (it.isolated) continue;
      it.isolated = true;
      it.isolation_round = r.round;
      it.attempts = r.attempts;
    }
  std::vector<int> order;
  for (int g : run.isolation.extraction_order)
    if (std::find(order.begin(), order.end(), g) == order.end()) order.push_back(g);

  return order;
}

/// The seed of garment g's stage `salt`: derive_seed(garment seed, salt).
std::uint64_t stage_seed(const DemoRun& run, int g, std::uint64_t salt) {
  return core::derive_seed(run.isolation.garment_seeds[static_cast<std::size_t>(g)], salt);
}

void classify_hanging_items(DemoRun& run, DemoReport& rep, const std::vector<int>& order,
                            const core::ProgressFn& subp) {
  const DemoOptions& o = run.options;
  for (std::size_t k = 0; k < order.size(); ++k) {
    core::report(subp, "hanging item " + std::to_string(k + 1), k, order.size());
    const int g = order[k];
    HangingOutcome h = classify_hanging(run.isolation.garments[static_cast<std::size_t>(g)], stage_seed(run, g, 0xa9),
                                        o, *run.classifiers.hanging);
    rep.items[static_cast<std::size_t>(g)].hanging_predicted = h.predicted;
    rep.items[static_cast<std::size_t>(g)].hanging_view_predictions = h.view_predictions;
    run.hanging[g] = std::move(h);
  }
  core::report(subp, "hanging items", order.size(), order.size());
}

void classify_lying_items(DemoRun& run, DemoReport& rep, const std::vector<int>& order, const core::ProgressFn& subp) {
  const DemoOptions& o = run.options;
  for (std::size_t k = 0; k < order.size(); ++k) {
    core::report(subp, "lying item " + std::to_string(k + 1), k, order.size());
    const int g = order[k];
    const simulation::Garment& gar = run.isolation.garments[static_cast<std::size_t>(g)];
    LyingOutcome l = classify_lying(gar, stage_seed(run, g, 0x1a), o, run.classifiers);
    DemoItem& it = rep.items[static_cast<std::size_t>(g)];
    it.lying_predicted = l.predicted;
    it.lying_predicted_lch = l.predicted_lch;
    it.lying_predicted_baseline = l.predicted_baseline;
    it.lying_improved = l.improved;
    it.lying_improved_baseline = l.improved_baseline;
    it.lying_outline = l.outline;
    run.lying[g] = std::move(l);
  }
  core::report(subp, "lying items", order.size(), order.size());
}

void unfold_cloths(DemoRun& run, DemoReport& rep, const std::vector<int>& order, const core::ProgressFn& subp) {
  const DemoOptions& o = run.options;
  for (int g : order) {
    const simulation::Garment& gar = run.isolation.garments[static_cast<std::size_t>(g)];
    if (!is_cloth_type(gar.category)) continue;
    UnfoldOutcome u = unfold_cloth(gar, run.lying[g].flat_coverage_m2, stage_seed(run, g, 0xf1), o, subp);
    DemoItem& it = rep.items[static_cast<std::size_t>(g)];
    it.unfolded = true;
    it.pc_flat_curve = u.pc_flat_curve;
    it.nc_curve = u.nc_curve;
    run.unfolding[g] = std::move(u);
  }
}

void track_shirt(DemoRun& run, const std::vector<int>& order, const core::ProgressFn& subp) {
  const DemoOptions& o = run.options;
  // The first shirt the robot isolated; if it isolated none, the pile's first shirt (said so in the report).
  int shirt = -1;
  for (int g : order)
    if (run.isolation.garments[static_cast<std::size_t>(g)].category == core::Category::kShortSleeveShirt ||
        run.isolation.garments[static_cast<std::size_t>(g)].category == core::Category::kLongSleeveShirt) {
      shirt = g;
      break;
    }
  run.shirt_isolated = shirt >= 0;
  if (shirt < 0)
    for (std::size_t g = 0; g < run.isolation.garments.size() && shirt < 0; ++g)
      if (run.isolation.garments[g].category == core::Category::kShortSleeveShirt ||
          run.isolation.garments[g].category == core::Category::kLongSleeveShirt)
        shirt = static_cast<int>(g);
  run.shirt = shirt;
  if (shirt >= 0)
    run.tracking = track_held_shirt(run.isolation.garments[static_cast<std::size_t>(shirt)],
                                    stage_seed(run, shirt, 0x7c), o, run.classifiers.skin, subp);
}

// report.json and index.html. Wall times under one key, so that two runs can be compared without them. The page
// shows the times up to its own rendering; report.json (written after it) also has the time of the report stage
// and the total.
void write_report(const DemoRun& run, DemoReport& rep, const StageClock& clock, core::StagedFolder& out) {
  rep.json = report_json(run, rep.items);
  auto timing_json = [&]() {
    json t = json::object();
    for (const auto& [k, v] : rep.timing_s) t[k] = v;
    t["total"] = clock.total_s();
    return t;
  };
  json with_times = rep.json;
  with_times["timing_s"] = timing_json();
  const std::string page = render_page(run, rep.items, with_times);
  rep.timing_s["report"] = clock.stage_s();
  rep.timing_s["total"] = clock.total_s();
  with_times["timing_s"] = timing_json();
  with_times["timing_s"]["total"] = rep.timing_s["total"];
  core::write_text_file(out.file("report.json"), with_times.dump(1) + "\n");
  core::write_text_file(out.file("index.html"), page);
  out.commit();  // both files appear together, and only when the run completed
  rep.report_path = out.final_file("report.json");
  rep.page_path = out.final_file("index.html");
  rep.json = with_times;
}

}  // namespace

DemoReport run_demo(const DemoOptions& o, const core::ProgressFn& progress) {
  if (auto bad = o.validate()) throw Error("demo options", *bad);
  // All or nothing, checked before any work: the files are written beside the folder and move into it at the end.
  core::StagedFolder out(o.out_dir);
  DemoReport rep;
  DemoRun run;
  run.options = o;
  StageClock clock(progress, rep);
  const core::ProgressFn subp = clock.sub();

  clock.begin("training the classifiers on a generated set");
  run.classifiers = train_classifiers(o, subp);
  clock.end();

  clock.begin("dropping a laundry pile and isolating its items");
  run.isolation = isolate_pile(o, subp);
  clock.end_two(run.isolation.simulate_s);  // "pile" and "isolation" are one call: dropping the pile, the rest
  // The classifiers never saw the pile's articles: no garment seed is shared (asserted).
  {
    const std::set<std::uint64_t> train(run.classifiers.garment_seeds.begin(), run.classifiers.garment_seeds.end());
    for (std::uint64_t s : run.isolation.garment_seeds)
      if (train.count(s)) throw Error("demo", "a pile garment shares its seed with a training article");
  }
  const std::vector<int> order = gather_items(run, rep);

  clock.begin("classifying each isolated item while hanging");
  classify_hanging_items(run, rep, order, subp);
  clock.end();
  clock.begin("classifying each item lying on the table");
  classify_lying_items(run, rep, order, subp);
  clock.end();
  clock.begin("flattening the cloth-type items");
  unfold_cloths(run, rep, order, subp);
  clock.end();
  clock.begin("holding a shirt up and tracking its shape");
  track_shirt(run, order, subp);
  clock.end();
  if (run.tracking) rep.timing_s["tracking_fps"] = run.tracking->fps;

  clock.begin("writing the report");
  write_report(run, rep, clock, out);
  clock.done();
  return rep;
}

}  // namespace clothsense::demo
