// `clothsense demo`, stage 5: a cloth-type item lying crumpled on the table is flattened by the unfolding planner's
// closed loop [Diss ch. 4] through SimRobot, with the settings of the unfolding experiment
// (src/experiments/unfolding_experiment.cpp) and fewer pulls.

#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/simulation/sim_robot.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/plan_overlay.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

UnfoldOutcome unfold_cloth(const simulation::Garment& cloth, double flat_coverage_m2, std::uint64_t seed,
                           const DemoOptions& o, const core::ProgressFn& progress) {
  UnfoldOutcome out;
  core::report(progress, "folding the cloth over the table corner", 0, 1);
  simulation::SceneOptions sco;
  sco.settle.max_time_s = o.settle_max_time_s;
  DemoOptions fine = o;
  fine.rest_spacing_m = o.unfolding_rest_spacing_m;
  const simulation::Garment fine_cloth = make_demo_garment(cloth.category, cloth.seed, fine);
  simulation::Scene start = simulation::fold_over_edge_scene(fine_cloth, core::derive_seed(seed, 1), sco);
  simulation::ClothWorld& world = start.world;
  // The cloth is moved (rigidly, in x and y) to the middle of the table, so that outward pulls do not drag it over
  // the table's edge, and settled (as the unfolding experiment's starts).
  {
    std::vector<Eigen::Vector3f> pos = world.garment_positions(0);
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (const auto& p : pos) c += p;
    c /= static_cast<float>(std::max<std::size_t>(1, pos.size()));
    const simulation::Table& t = world.table();
    const Eigen::Vector3f to_mid(static_cast<float>(0.5 * (t.x_min + t.x_max)) - c.x(),
                                 static_cast<float>(0.5 * (t.y_min + t.y_max)) - c.y(), 0.0f);
    for (auto& p : pos) p += to_mid;
    world.set_garment_positions(0, pos);
    simulation::SettleOptions so;
    so.max_time_s = o.settle_max_time_s;
    world.settle(so);
  }
  simulation::WorldCameraOptions co;
  co.render.threads = 2;
  const simulation::WorldCameras cams(co);
  core::Rng rng(core::derive_seed(seed, 3));

  unfolding::UnfoldingLoopOptions loop;  // the default planner, the best measured (the flap planner)
  // PC_flat's mu half way between one and two layers of the simulated cloth (a flat layer rests at the particles'
  // table offset, a second one collision distance higher); th = 5 mm ([Diss]: mu = 20, th = 5 in its depth units),
  // as the unfolding experiment.
  const double spacing = world.garment(0).rest_spacing_m;
  const double thickness_m =
      world.options().collision_distance_m > 0 ? world.options().collision_distance_m : 0.8 * spacing;
  loop.plan.pc_flat_mu_m = world.options().table_offset_m + 0.5 * thickness_m;
  loop.plan.discontinuity_th_m = 0.005;
  loop.plan.away_distance_m = 0.05;
  // The arm keeps its pulls on the table, 15 cm (half a washcloth) inside its edges.
  const simulation::Table& t = world.table();
  loop.plan.clip_to_workspace = true;
  loop.plan.workspace_x_min_m = t.x_min + 0.15;
  loop.plan.workspace_x_max_m = t.x_max - 0.15;
  loop.plan.workspace_y_min_m = t.y_min + 0.15;
  loop.plan.workspace_y_max_m = t.y_max - 0.15;
  loop.max_pulls = o.unfolding_max_pulls;
  loop.seed = core::derive_seed(seed, 4);
  out.pc_flat_mu_m = loop.plan.pc_flat_mu_m;

  simulation::SimRobotOptions ro;
  ro.settle.max_time_s = std::min(3.0, o.settle_max_time_s);
  ro.grasp_radius_m = 0.6 * spacing + 0.005;
  ro.pinch_depth_m = 0.5 * thickness_m;  // the top layer, as the unfolding experiment's gripper
  simulation::SimRobot robot(world, ro);

  const unfolding::HeightImage img0 = observe_table(world, cams, rng, &out.before);
  out.plan = unfolding::draw_plan_overlay(img0, unfolding::plan_next(img0, loop.seed, loop.plan));
  const double cov0 = unfolding::coverage_m2(img0);
  auto nc = [&](double cov) {
    return std::abs(flat_coverage_m2 - cov0) > 1e-9 ? unfolding::normalised_coverage(cov, cov0, flat_coverage_m2)
                                                    : std::nan("");
  };
  out.pc_flat_curve.push_back(unfolding::pc_flat(img0, loop.plan.pc_flat_mu_m));
  out.coverage_curve.push_back(cov0);
  out.nc_curve.push_back(nc(cov0));

  bool first = true;
  auto observe = [&]() {
    if (first) {  // the loop's first look is the image already taken
      first = false;
      return img0;
    }
    return observe_table(world, cams, rng, nullptr);
  };
  core::ProgressFn pulls;
  if (progress)
    pulls = [&](const core::Progress& p) { core::report(progress, "flattening the cloth", p.done, p.total); };
  out.run = unfolding::run_unfolding(robot, observe, loop, pulls);
  for (const unfolding::PullRecord& r : out.run.pulls) {
    out.pc_flat_curve.push_back(r.pc_flat);
    out.coverage_curve.push_back(r.coverage_m2);
    out.nc_curve.push_back(nc(r.coverage_m2));
  }
  core::Rng rng_after(core::derive_seed(seed, 5));
  observe_table(world, cams, rng_after, &out.after);
  return out;
}

}  // namespace clothsense::demo
