// `clothsense demo`, stage 2: the laundry pile and its isolation, item by item, by the isolation module's extraction
// loop [Diss §3.2] driving SimRobot and looking through the simulated overhead stereo pair. The cell (table,
// overhead rig, disparity range) and its ground-truth observer are groundtruth/'s, shared with the isolation
// experiment.

#include <chrono>
#include <cmath>
#include <set>

#include "clothsense/core/error.hpp"
#include "clothsense/groundtruth/isolation_cell.hpp"
#include "clothsense/groundtruth/isolation_observer.hpp"
#include "clothsense/isolation/extraction.hpp"
#include "clothsense/report/report.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/simulation/sim_robot.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

using Clock = std::chrono::steady_clock;

using namespace groundtruth;  // the isolation cell: table, overhead rig, disparity range, ground-truth tests

/// Watches the loop: the shared ground-truth counts (IsolationObserver), which garment each round lifted, and the
/// pictures of each round.
class PileWatcher : public IsolationObserver {
 public:
  PileWatcher(const simulation::ClothWorld& world, const simulation::WorldCameras& cams, IsolationOutcome& out,
              const core::ProgressFn& progress, std::uint64_t seed)
      : IsolationObserver(world), cams_(cams), out_(out), progress_(progress), rng_(seed) {}
  void on_analysis(const isolation::OverheadImages& images, const isolation::PileAnalysis& a) override {
    if (out_.pile_overhead.empty()) out_.pile_overhead = images.left.clone();
    overhead_ = images.left.clone();
    analysis_ = isolation::draw_pile_analysis(images.left, a);
    core::report(progress_, "isolating items from the pile", static_cast<std::size_t>(off_table().size()),
                 static_cast<std::size_t>(world().garment_count()));
  }

 protected:
  void on_lifted(const isolation::ExtractionRound&, const isolation::BobAttempt&,
                 const std::vector<int>& lifted) override {
    side_ =
        lifted.empty() ? cv::Mat() : cams_.capture_side_view(world(), lifted.front(), 1.5707963267948966, rng_).color;
  }
  void on_scored(const isolation::ExtractionRound& round, const isolation::BobAttempt& at,
                 const std::vector<int>& lifted) override {
    if (at.extracted || !lifted.empty()) {
      IsolationRoundRecord r;
      r.round = static_cast<int>(out_.rounds.size());
      r.attempts = static_cast<int>(round.attempts.size());
      r.extracted = at.extracted;
      r.lifted = lifted;
      r.estimated_height_m = round.estimated_height_m;
      r.overhead = overhead_;
      r.analysis = analysis_;
      r.side = side_;
      out_.rounds.push_back(r);
      for (int g : lifted) out_.extraction_order.push_back(g);
    }
    side_ = cv::Mat();
  }

 private:
  const simulation::WorldCameras& cams_;
  IsolationOutcome& out_;
  const core::ProgressFn& progress_;
  core::Rng rng_;
  cv::Mat overhead_, analysis_, side_;
};

}  // namespace

IsolationOutcome isolate_pile(const DemoOptions& o, const core::ProgressFn& progress) {
  IsolationOutcome out;
  const std::uint64_t pile_seed = core::derive_seed(o.seed, 0x9113);
  const auto& cats = demo_categories();
  std::vector<simulation::Garment> garments;
  for (int g = 0; g < o.garments; ++g) {
    // A washcloth first (it ends up at the bottom), then the other categories in turn.
    const core::Category c = cats[static_cast<std::size_t>(g) % cats.size()];
    garments.push_back(make_demo_garment(c, core::derive_seed(pile_seed, 10 + static_cast<std::uint64_t>(g)), o));
    out.garment_seeds.push_back(garments.back().seed);
  }
  out.garments = garments;

  core::report(progress, "dropping the pile", 0, 1);
  const auto t0 = Clock::now();
  simulation::SceneOptions so;
  so.table = table();
  so.settle.max_time_s = o.settle_max_time_s;
  simulation::Scene scene = simulation::pile_scene(garments, core::derive_seed(pile_seed, 1), so);
  simulation::ClothWorld& world = scene.world;
  for (int g = 0; g < world.garment_count(); ++g) world.set_garment_positions(g, world.garment_positions(g));
  out.simulate_s = seconds_since(t0);
  core::report(progress, "dropping the pile", 1, 1);

  const simulation::WorldCameras cams(camera_options());
  simulation::SimRobotOptions ro;
  ro.speed_m_s = 0.5;
  ro.settle.max_time_s = o.settle_max_time_s;
  // The jaws span about one particle cell: a gripper closed on the cloth between particles still catches it.
  ro.grasp_radius_m = std::max(0.02, 0.8 * o.rest_spacing_m);
  ro.home_m = Eigen::Vector3d(0.0, world.table().y_max + 0.5, 1.0);  // beside the table, out of the overhead view
  simulation::SimRobot robot(world, ro);
  OverheadStereo sensor(world, cams, core::derive_seed(pile_seed, 2));
  PileWatcher watcher(world, cams, out, progress, core::derive_seed(pile_seed, 3));

  isolation::ExtractionOptions ex;                                          // the defaults (the best measured)
  ex.aside_point_m = Eigen::Vector3d(world.table().x_max + 0.4, 0.0, 0.5);  // over the floor, out of view
  ex.lift_height_m = 0.5;
  ex.max_items = o.garments + 2;
  const auto t1 = Clock::now();
  const isolation::ExtractionResult er = isolation::clear_pile(robot, sensor, ex, &watcher);
  out.skill_s = seconds_since(t1);
  out.stop_reason = er.stop_reason;
  out.loop_rounds = static_cast<int>(er.rounds.size());
  out.attempts = watcher.counts().attempts;
  out.multi_picks = watcher.counts().multi_picks;
  out.false_success = watcher.counts().false_success;
  out.missed = watcher.counts().missed;
  for (int g = 0; g < world.garment_count(); ++g)
    if (on_table(world, g)) out.left_on_table.push_back(g);
  core::report(progress, "isolating items from the pile", static_cast<std::size_t>(world.garment_count()),
               static_cast<std::size_t>(world.garment_count()));
  return out;
}

}  // namespace clothsense::demo
