// The unfolding experiments of [Diss §4.4] in the simulated world, closed loop through SimRobot.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/depth_colormap.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/experiments/unfolding.hpp"
#include "clothsense/groundtruth/table_observation.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/statistics.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/simulation/sim_robot.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/plan_overlay.hpp"
#include "clothsense/unfolding/unfolding_loop.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace clothsense::experiments {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

using Clock = std::chrono::steady_clock;

struct Setup {
  double rest_spacing_m = 0.01;
  int starts_per_type = 20;  ///< the issue's statistics: 20 seeded starts per start type (quick: 2)
  int max_pulls = 100;       ///< the issue's limit
  unfolding::UnfoldingLoopOptions loop;
  simulation::SceneOptions scene;
  simulation::SimRobotOptions robot;
};

const std::vector<std::string> kStartTypes = {"dropped", "folded", "placed"};
/// Beyond [Diss] (issue 19): the start types of the extended protocol, per cloth. "folded" is [Diss]'s fold over the
/// table's edge; "two_folds" and "crumpled" are simulation::fold_twice_scene and crumple_scene.
const std::vector<std::string> kExtendedStartTypes = {"dropped", "folded", "two_folds", "crumpled"};

/// A planner the episodes run: [Diss]'s two phases, or (beyond [Diss], issue 19) the flap planner alone.
struct Method {
  std::string name;                    ///< "diss", "flap": results.methods' keys
  std::string label;                   ///< for the tables
  unfolding::UnfoldingLoopOptions loop;
  std::string cache_prefix;            ///< "" for [Diss]'s (the cache of earlier runs), else "<name>_"
};

std::vector<Method> methods_of(const unfolding::UnfoldingLoopOptions& diss) {
  unfolding::UnfoldingLoopOptions flap = diss;
  flap.plan.planner = unfolding::Planner::kFlap;  // no phase 1: the flap pulls from the first observation on
  return {{"diss", "[Diss] (phases 1 and 2)", diss, ""}, {"flap", "flap planner (ours)", flap, "flap_"}};
}

// The simulated cloth's thickness: its collision distance (0.8 x the particle spacing when unset).
double thickness_m(const Setup& s) {
  return s.scene.cloth.collision_distance_m > 0 ? s.scene.cloth.collision_distance_m : 0.8 * s.rest_spacing_m;
}

// The washcloth of [Diss ch. 4] (about 30 x 30 cm): the first cloth of the seeded sequence whose
// sides both lie in 25-35 cm (the world's cloth category draws washcloths and towels).
simulation::Garment washcloth(std::uint64_t seed, double spacing) {
  simulation::GarmentOptions go;
  go.rest_spacing_m = spacing;
  for (std::uint64_t j = 0; j < 1000; ++j) {
    simulation::Garment g = simulation::make_garment(core::Category::kCloth, core::derive_seed(seed, 50'000 + j), go);
    if (g.width_m >= 0.25 && g.width_m <= 0.35 && g.height_m >= 0.25 && g.height_m <= 0.35) return g;
  }
  throw Error("unfolding experiment", "no washcloth among 1000 seeded cloths");
}

// Beyond [Diss] (issue 19): a bath towel, the largest of the world's towels (their widths run 50-90 cm, heights
// 30-55 cm): the first cloth of the seeded sequence at least 60 x 40 cm. A real bath towel (70 x 140 cm) would not fit
// the overhead view with room to pull.
simulation::Garment towel(std::uint64_t seed, double spacing) {
  simulation::GarmentOptions go;
  go.rest_spacing_m = spacing;
  for (std::uint64_t j = 0; j < 1000; ++j) {
    simulation::Garment g = simulation::make_garment(core::Category::kCloth, core::derive_seed(seed, 60'000 + j), go);
    if (std::max(g.width_m, g.height_m) >= 0.6 && std::min(g.width_m, g.height_m) >= 0.4) return g;
  }
  throw Error("unfolding experiment", "no towel among 1000 seeded cloths");
}

// Beyond [Diss] (issue 19): a T-shirt, the first short-sleeve shirt of the seeded sequence that has sleeves (the
// category also draws sleeveless tops). Two panels: it lies flat in two layers.
simulation::Garment tshirt(std::uint64_t seed, double spacing) {
  simulation::GarmentOptions go;
  go.rest_spacing_m = spacing;
  for (std::uint64_t j = 0; j < 1000; ++j) {
    simulation::Garment g =
        simulation::make_garment(core::Category::kShortSleeveShirt, core::derive_seed(seed, 70'000 + j), go);
    if (core::has(g.characteristics, core::Characteristic::kBicepHem)) return g;
  }
  throw Error("unfolding experiment", "no T-shirt with sleeves among 1000 seeded shirts");
}

// A start configuration, simulated once and cached as the garment's particle positions (PLY). The
// world always starts from the cached positions at rest, so a first and a second run are the same.
simulation::ClothWorld start_world(const std::string& type, std::uint64_t seed, const simulation::Garment& cloth,
                                   const Setup& s, const std::string& cache_dir) {
  const fs::path cache = fs::path(cache_dir) / (type + "_" + std::to_string(seed) + ".ply");
  bool have = false;
  if (fs::exists(cache)) have = core::read_ply(cache.string()).vertices.size() == cloth.particle_count();
  if (!have) {
    simulation::Scene sc = type == "dropped"     ? simulation::drop_scene(cloth, seed, s.scene)
                           : type == "folded"    ? simulation::fold_over_edge_scene(cloth, seed, s.scene)
                           : type == "placed"    ? simulation::place_scene(cloth, seed, s.scene)
                           : type == "two_folds" ? simulation::fold_twice_scene(cloth, seed, s.scene)
                           : type == "crumpled"  ? simulation::crumple_scene(cloth, seed, s.scene)
                                                 : simulation::flat_scene(cloth, seed, s.scene);
    // The start is moved (rigidly, in x and y) to the middle of the table, so that outward pulls do
    // not drag the cloth over the table's edge (the folded start is made at the table's corner).
    std::vector<Eigen::Vector3f> pos = sc.world.garment_positions(0);
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (const auto& p : pos) c += p;
    c /= static_cast<float>(pos.size());
    const Eigen::Vector3f to_mid(static_cast<float>(0.5 * (s.scene.table.x_min + s.scene.table.x_max)) - c.x(),
                                 static_cast<float>(0.5 * (s.scene.table.y_min + s.scene.table.y_max)) - c.y(), 0.0f);
    for (auto& p : pos) p += to_mid;
    sc.world.set_garment_positions(0, pos);
    sc.world.settle(s.scene.settle);
    core::Mesh m;
    for (const auto& p : sc.world.garment_positions(0)) m.vertices.push_back(p);
    core::write_ply(cache.string(), m);
  }
  const core::Mesh m = core::read_ply(cache.string());
  simulation::ClothWorld w(s.scene.cloth, s.scene.table);
  w.add_garment(cloth, m.vertices);
  return w;
}

// The overhead Kinect's view of the world as a height image: heights from the noisy depth, the
// cloth mask from the sensor's segmentation (the simulator's instance mask: [Diss] plans on the
// "depth image of segmented cloth", App. A.4). Holes in the depth inside the cloth are filled from
// their neighbours.
unfolding::HeightImage observe(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                               core::Rng& rng) {
  return groundtruth::observe_cloth_on_table(world, cams, rng);
}

// A small picture of a height image for panels: heights 0..max_m in the Turbo map, table black.
cv::Mat height_picture(const unfolding::HeightImage& img, double max_m, const cv::Rect& crop) {
  core::DepthColormapOptions o;
  o.min_m = 0.0005;
  o.max_m = max_m;
  o.legend = false;
  cv::Mat h = img.height_m.clone();
  h.setTo(0.0004f, img.cloth_mask & (h < 0.0005f));  // the flattest cloth still shows
  cv::Mat vis = core::colorize_depth(h, o);
  return vis(crop).clone();
}

// The pixels of the view between two table points (world z = 0), clipped to the image (the whole image if nothing
// is left).
cv::Rect view_crop(const unfolding::HeightImage& img, const Eigen::Vector3d& corner_a,
                   const Eigen::Vector3d& corner_b) {
  const Eigen::Vector2d a = img.view.world_to_pixel(corner_a), b = img.view.world_to_pixel(corner_b);
  cv::Rect r(cv::Point(static_cast<int>(std::min(a.x(), b.x())), static_cast<int>(std::min(a.y(), b.y()))),
             cv::Point(static_cast<int>(std::max(a.x(), b.x())), static_cast<int>(std::max(a.y(), b.y()))));
  r &= cv::Rect(0, 0, img.width(), img.rows());
  return r.area() > 0 ? r : cv::Rect(0, 0, img.width(), img.rows());
}

// The middle of the table (where the starts are put), 0.7 m x 0.5 m, for the panels.
cv::Rect table_crop(const unfolding::HeightImage& img, const simulation::Table& t) {
  const double cx = 0.5 * (t.x_min + t.x_max), cy = 0.5 * (t.y_min + t.y_max);
  return view_crop(img, {cx - 0.35, cy + 0.25, 0}, {cx + 0.35, cy - 0.25, 0});
}

// The whole table top in the view.
cv::Rect whole_table_crop(const unfolding::HeightImage& img, const simulation::Table& t) {
  return view_crop(img, {t.x_min, t.y_max, 0}, {t.x_max, t.y_min, 0});
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// [Diss §4.4]'s reported numbers, in one place: Fig. 4.9 (PC_flat before / after phase 1 per start) and the
// both-phases run of Figs. 4.10/4.11.
struct DissPhase1 {
  const char* start;
  double initial, final;
};
constexpr DissPhase1 kDissPhase1[] = {{"dropped", 0.048, 0.181}, {"folded", 0.111, 0.835}, {"placed", 0.306, 0.562}};
constexpr double kDissBothPhasesFinalPcFlat = 0.9557;
constexpr int kDissBothPhasesPulls = 49;

const DissPhase1& diss_phase1(const std::string& start) {
  for (const auto& d : kDissPhase1)
    if (start == d.start) return d;
  throw Error("unfolding experiment", "no [Diss] phase-1 numbers for start '" + start + "'");
}

json diss_json() {
  json phase1 = json::object();
  for (const auto& d : kDissPhase1) phase1[d.start] = {{"initial", d.initial}, {"final", d.final}};
  return {{"phase1", phase1},
          {"folded_phase1", phase1.at("folded")},
          {"both_phases_final_pc_flat", kDissBothPhasesFinalPcFlat},
          {"both_phases_pulls", kDissBothPhasesPulls}};
}

/// The seed of start `k` of start type `type`: derive_seed(seed, cloth_offset + 2000 | 3000 | 4000 | 5000 | 6000 + k)
/// for dropped, folded, placed, two_folds, crumpled (cloth_offset: 0 for the washcloth).
std::uint64_t episode_seed(std::uint64_t seed, const std::string& type, int k, std::uint64_t cloth_offset = 0) {
  const std::uint64_t base = type == "dropped"     ? 2000
                             : type == "folded"    ? 3000
                             : type == "placed"    ? 4000
                             : type == "two_folds" ? 5000
                                                   : 6000;
  return core::derive_seed(seed, cloth_offset + base + static_cast<std::uint64_t>(k));
}

/// One episode: both phases from one seeded start.
struct Episode {
  std::string type;
  std::uint64_t seed = 0;
  unfolding::UnfoldingRun run;  ///< of the pulls only their number is kept in the cache
  double initial_coverage = 0, final_nc = 0;
  int pulls_to_95 = -1;           // first pull after which PC_flat >= 0.95; -1 = never
  std::vector<cv::Mat> pictures;  // after each observation (only for the figure episodes)
  std::vector<double> curve;      // PC_flat at the start and after every pull
  std::vector<double> coverage;   // coverage [m²] at the start and after every pull (empty in an older cache)

  /// Per pull: grasp x, y, target x, y [px], toward the centroid, phase 1, grasped (for the picture strips).
  json pulls_px() const {
    json a = json::array();
    for (const unfolding::PullRecord& p : run.pulls)
      a.push_back({p.action.grasp_px.x, p.action.grasp_px.y, p.action.target_px.x, p.action.target_px.y,
                   p.action.toward_centroid ? 1 : 0, p.action.phase == unfolding::PullPhase::kPhase1 ? 1 : 0,
                   p.grasped ? 1 : 0});
    return a;
  }
  /// The numbers of the episode (the cache's record; the pictures are PNG files beside it).
  json to_json() const {
    return {{"seed", seed},
            {"initial_pc_flat", run.initial_pc_flat},
            {"initial_coverage_m2", run.initial_coverage_m2},
            {"pc_flat_after_phase1", run.pc_flat_after_phase1},
            {"final_pc_flat", run.final_pc_flat},
            {"final_coverage_m2", run.final_coverage_m2},
            {"stop_reason", run.stop_reason},
            {"pulls", run.pulls.size()},
            {"curve", curve},
            {"coverage_curve", coverage},
            {"pull_px", pulls_px()},
            {"pulls_to_95", pulls_to_95},
            {"final_nc", std::isfinite(final_nc) ? json(final_nc) : json(nullptr)}};
  }
  /// The numbers back from to_json (type and pictures are not in the record).
  static Episode from_json(const json& j) {
    Episode e;
    e.seed = j.at("seed");
    e.run.initial_pc_flat = j.at("initial_pc_flat");
    e.run.initial_coverage_m2 = j.at("initial_coverage_m2");
    e.run.pc_flat_after_phase1 = j.at("pc_flat_after_phase1");
    e.run.final_pc_flat = j.at("final_pc_flat");
    e.run.final_coverage_m2 = j.at("final_coverage_m2");
    e.run.stop_reason = j.at("stop_reason");
    e.run.pulls.resize(j.at("pulls").get<std::size_t>());
    e.curve = j.at("curve").get<std::vector<double>>();
    e.coverage = j.value("coverage_curve", std::vector<double>());
    const json px = j.value("pull_px", json::array());
    for (std::size_t i = 0; i < px.size() && i < e.run.pulls.size(); ++i) {
      unfolding::PullRecord& p = e.run.pulls[i];
      p.action.grasp_px = {px[i].at(0).get<int>(), px[i].at(1).get<int>()};
      p.action.target_px = {px[i].at(2).get<double>(), px[i].at(3).get<double>()};
      p.action.toward_centroid = px[i].at(4).get<int>() != 0;
      p.action.phase = px[i].at(5).get<int>() != 0 ? unfolding::PullPhase::kPhase1 : unfolding::PullPhase::kPhase2;
      p.grasped = px[i].at(6).get<int>() != 0;
    }
    e.initial_coverage = e.run.initial_coverage_m2;
    e.pulls_to_95 = j.at("pulls_to_95");
    e.final_nc = j.at("final_nc").is_null() ? std::nan("") : j.at("final_nc").get<double>();
    return e;
  }
};

/// The settings of a run: [Diss]'s protocol, or the quick one; PC_flat's mu and th in metres.
Setup make_setup(const ExperimentContext& ctx, int starts_per_type, int max_pulls) {
  Setup s;
  if (ctx.quick) {
    // Quick: a coarse cloth, 2 starts per type, few pulls (a smoke test, not the protocol).
    s.rest_spacing_m = 0.02;
    s.scene.settle.max_time_s = 2.0;
  }
  s.starts_per_type = starts_per_type;
  s.max_pulls = max_pulls;
  // After each release the world settles; a pull takes a few seconds of simulated time.
  s.robot.settle.max_time_s = ctx.quick ? 1.5 : 3.0;
  s.robot.grasp_radius_m = 0.6 * s.rest_spacing_m + 0.005;
  // The gripper pinches the top layer: the particles it reaches no lower than half a layer below the highest (a
  // sphere of the grasp radius reached a second layer under a flap too, one collision distance lower).
  s.robot.pinch_depth_m = 0.5 * thickness_m(s);
  // A flat layer of the simulated cloth lies at the particles' table offset; a second layer sits one collision
  // distance (the simulated thickness) higher. [Diss]: mu = 20, th = 5 in its depth units; here mu is half way
  // between one and two layers, th = 5 mm (below one layer's step, above the sensor noise).
  // [Diss]'s planner (the `diss` preset); methods_of adds the flap planner (the defaults) beside it.
  s.loop.plan = unfolding::UnfoldOptions::diss();
  s.loop.plan.pc_flat_mu_m = s.scene.cloth.table_offset_m + 0.5 * thickness_m(s);
  s.loop.plan.discontinuity_th_m = 0.005;
  s.loop.plan.away_distance_m = 0.05;
  // The arm keeps its pulls on the table, 15 cm (half a washcloth) inside its edges.
  s.loop.plan.clip_to_workspace = true;
  s.loop.plan.workspace_x_min_m = s.scene.table.x_min + 0.15;
  s.loop.plan.workspace_x_max_m = s.scene.table.x_max - 0.15;
  s.loop.plan.workspace_y_min_m = s.scene.table.y_min + 0.15;
  s.loop.plan.workspace_y_max_m = s.scene.table.y_max - 0.15;
  s.loop.max_pulls = s.max_pulls;
  s.loop.seed = ctx.seed;
  return s;
}

json config_json(const Setup& s, const simulation::Garment& cloth) {
  const auto& plan = s.loop.plan;
  return {
      {"cloth",
       {{"width_m", cloth.width_m},
        {"height_m", cloth.height_m},
        {"particles", cloth.particle_count()},
        {"rest_spacing_m", s.rest_spacing_m},
        {"thickness_m", thickness_m(s)}}},
      {"starts_per_type", s.starts_per_type},
      {"max_pulls", s.max_pulls},
      {"target_pc_flat", s.loop.target_pc_flat},
      {"unchanged_pulls_to_stop", s.loop.unchanged_pulls_to_stop},
      {"pc_flat_mu_m", plan.pc_flat_mu_m},
      {"discontinuity_th_m", plan.discontinuity_th_m},
      {"peak_fraction", plan.peak_fraction},
      {"direction_rule", unfolding::to_string(plan.direction_rule)},
      {"away_distance_m", plan.away_distance_m},
      {"toward_fraction", plan.toward_fraction},
      {"lift_height_m", plan.lift_height_m},
      {"workspace_m", {plan.workspace_x_min_m, plan.workspace_x_max_m, plan.workspace_y_min_m, plan.workspace_y_max_m}},
      {"grasp_radius_m", s.robot.grasp_radius_m},
      {"pinch_depth_m", s.robot.pinch_depth_m},
      {"height_source", "overhead Kinect depth (noisy), simulator instance mask"}};
}

std::string setup_markdown(const Setup& s, const simulation::Garment& cloth, bool quick) {
  const double thick = thickness_m(s), one_layer_m = s.scene.cloth.table_offset_m;
  return "Washcloth " + fixed(cloth.width_m * 100, 1) + " x " + fixed(cloth.height_m * 100, 1) + " cm, " +
         std::to_string(cloth.particle_count()) + " particles at " + fixed(s.rest_spacing_m * 100, 1) +
         " cm; simulated thickness (collision distance) " + fixed(thick * 1000, 1) +
         " mm. Overhead Kinect at 1.1 m (noisy depth); the cloth mask is the simulator's segmentation. "
         "PC_flat (Eq. 4.4) uses mu = " +
         fixed(s.loop.plan.pc_flat_mu_m * 1000, 1) + " mm: half way between one layer lying on the table (" +
         fixed(one_layer_m * 1000, 1) + " mm) and two layers (" + fixed((one_layer_m + thick) * 1000, 1) +
         " mm), so a double layer (a fold) counts as not flat while sensor noise (about 1.7 mm at 1.1 m) "
         "on a single layer does not; [Diss]'s mu = 20 is in the units of its own simulated depth image. "
         "th of Eq. 4.2 = 5 mm (below one layer's step, above the noise). Pulls: away pulls " +
         fixed(s.loop.plan.away_distance_m * 100, 0) + " cm, toward pulls onto the cloth's centroid, lift " +
         fixed(s.loop.plan.lift_height_m * 100, 0) +
         " cm ([Diss] gives no distances); pull targets are kept 15 cm inside the table's edges (not in [Diss]). "
         "Cloth hanging below the table top is not counted as cloth. Each start is moved rigidly to the middle of the "
         "table before the first pull, so outward pulls do not drag it over the edge. " +
         (quick ? "**Quick run**: coarse cloth, " + std::to_string(s.starts_per_type) + " starts per type, at most " +
                      std::to_string(s.max_pulls) + " pulls: a smoke test, not the protocol."
          : s.starts_per_type == Setup{}.starts_per_type && s.max_pulls == Setup{}.max_pulls
              ? std::string("Full protocol.")
              : "**Reduced protocol**: " + std::to_string(s.starts_per_type) +
                    " starts per type (protocol: " + std::to_string(Setup{}.starts_per_type) + "), at most " +
                    std::to_string(s.max_pulls) + " pulls (protocol: " + std::to_string(Setup{}.max_pulls) + ").");
}

/// Everything a stage of the run needs: the settings, the cloth, the caches and the progress count.
struct Run {
  const ExperimentContext& ctx;
  Setup s;
  simulation::Garment cloth;
  std::string start_cache, episode_cache;
  simulation::WorldCameras cams;
  std::size_t total_units = 0, done_units = 0;
  double flat_cov = 0;  ///< coverage of the cloth lying flat: NC's cov_flat
  cv::Rect crop;        ///< the panels' crop (it depends on the view only), set by flat_reference
  cv::Rect whole_table; ///< the whole table top in the view (the failure panels: a failing cloth wanders)
  json config;          ///< report.config
  std::string cloth_name = "washcloth";                ///< results.methods' cloth key
  std::vector<std::string> start_types = kStartTypes;  ///< the start types run
  std::uint64_t seed_offset = 0;                       ///< episode_seed's cloth_offset (0: [Diss]'s washcloth)
  bool extended = false;  ///< issue 19's extended protocol: pictures of every method's first starts, whole table
};

// Coverage of the cloth lying flat: NC's cov_flat.
void flat_reference(Run& r, Report& report) {
  const simulation::ClothWorld flat =
      start_world("flat", core::derive_seed(r.ctx.seed, 9 + r.seed_offset), r.cloth, r.s, r.start_cache);
  core::Rng rng(core::derive_seed(r.ctx.seed, 19 + r.seed_offset));
  const unfolding::HeightImage img = observe(flat, r.cams, rng);
  r.flat_cov = unfolding::coverage_m2(img);
  r.crop = table_crop(img, r.s.scene.table);
  r.whole_table = whole_table_crop(img, r.s.scene.table);
  if (r.extended) r.crop = r.whole_table;
  const json ref = {{"coverage_m2", r.flat_cov}, {"pc_flat", unfolding::pc_flat(img, r.s.loop.plan.pc_flat_mu_m)}};
  if (r.seed_offset == 0 && !r.extended) report.results["flat_reference"] = ref;
  else report.results["flat_references"][r.cloth_name] = ref;
  ++r.done_units;
}

void write_directions(Report& report, const Run& r, const std::vector<double>& diff, const std::vector<cv::Mat>& pics,
                      const std::vector<std::string>& caps) {
  report.add_markdown(
      "## Pulling one grasp point in eight directions ([Diss §4.4.1], Figs. 4.6/4.7)\n\n"
      "The folded start, grasped at one point (red) and pulled " +
      fixed(r.s.loop.plan.away_distance_m * 100, 0) +
      " cm in each of the eight directions (0° toward the image bottom, counter-clockwise). "
      "Difference = pixels whose cloth/table label differs from the start (binary-mask XOR).");
  report.add_figure("unfolding_directions.png", image_strip(pics, caps, 160),
                    "Start I_C and the eight results ([Diss Fig. 4.6]).");
  BarChart bc;
  bc.title = "Mask difference from the start per pull direction (Fig. 4.7)";
  bc.y_label = "pixels";
  bc.series = {"difference"};
  bc.values = {diff};
  for (std::size_t k = 1; k < caps.size(); ++k) bc.groups.push_back(caps[k]);
  report.add_figure("unfolding_directions_difference.png", draw_bar_chart(bc), "[Diss Fig. 4.7] on our washcloth.");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < diff.size(); ++k) rows.push_back({caps[k + 1], fixed(diff[k], 0)});
  report.add_markdown(markdown_table({"direction", "mask difference [px]"}, rows));
}

// [Diss §4.4.1, Figs. 4.6/4.7] one start, one grasp point, eight directions.
void eight_directions(Run& r, Report& report) {
  const Setup& s = r.s;
  const simulation::ClothWorld start =
      start_world("folded", core::derive_seed(r.ctx.seed, 1000), r.cloth, s, r.start_cache);
  core::Rng rng(core::derive_seed(r.ctx.seed, 1001));
  const unfolding::HeightImage img0 = observe(start, r.cams, rng);
  const cv::Rect crop = table_crop(img0, s.scene.table);
  // (x_G, y_G): the grasp of the first phase-1 pull (the corner nearest the bottom of the cloth).
  const auto p0 = unfolding::plan_phase1(img0, 0, s.loop.plan);
  if (!p0.action) throw Error("unfolding experiment", "no grasp point on the direction start");
  const cv::Point g = p0.action->grasp_px;
  std::vector<double> diff;
  std::vector<cv::Mat> pics;
  std::vector<std::string> caps;
  cv::Mat first = height_picture(img0, 0.06, crop);
  cv::circle(first, g - crop.tl(), 5, {0, 0, 255}, cv::FILLED, cv::LINE_AA);
  pics.push_back(first);
  caps.push_back("I_C");
  const auto angles = unfolding::phase1_angles_rad(s.loop.plan);
  for (std::size_t k = 0; k < angles.size(); ++k) {
    simulation::ClothWorld w = start;
    simulation::SimRobot robot(w, s.robot);
    const unfolding::PullAction a = unfolding::make_pull(img0, g, angles[k], s.loop.plan.away_distance_m, s.loop.plan);
    unfolding::execute_pull(robot, a);
    core::Rng r2(core::derive_seed(r.ctx.seed, 1100 + k));
    const unfolding::HeightImage img = observe(w, r.cams, r2);
    diff.push_back(unfolding::mask_difference_px(img0.cloth_mask, img.cloth_mask));
    pics.push_back(height_picture(img, 0.06, crop));
    caps.push_back(std::to_string(static_cast<int>(std::lround(angles[k] * 180 / M_PI))) + " deg");
    core::report(r.ctx.progress, "unfolding: eight directions", ++r.done_units, r.total_units);
  }
  report.results["directions_difference"] = diff;
  report.results["directions_grasp_px"] = {g.x, g.y};
  write_directions(report, r, diff, pics, caps);
}

fs::path episode_file(const Run& r, const Method& m, const std::string& type, int k) {
  return fs::path(r.episode_cache) / (m.cache_prefix + type + "_" + std::to_string(k) + ".json");
}
fs::path picture_file(const Run& r, const Method& m, const std::string& type, int k, std::size_t i) {
  return fs::path(r.episode_cache) / (m.cache_prefix + type + "_" + std::to_string(k) + "_" + std::to_string(i) + ".png");
}
// The cache's record of the settings: the run's config, and the planner when it is not [Diss]'s.
json method_config(const Run& r, const Method& m) {
  json c = r.config;
  if (!m.cache_prefix.empty()) c["planner"] = m.name;
  return c;
}

// A finished episode is cached (its numbers, and for the figure episodes its pictures), so a second run, or one
// that was interrupted, continues where it was. The episode depends on every setting but the number of starts:
// a run with more starts reuses it.
std::optional<Episode> load_episode(const Run& r, const Method& m, const std::string& type, int k, std::uint64_t seed,
                                    bool keep) {
  const fs::path file = episode_file(r, m, type, k);
  if (!fs::exists(file)) return std::nullopt;
  // A cache entry that does not parse (written by something else: ours are written atomically) is recomputed.
  const json j = json::parse(core::read_text_file(file.string()), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  auto episode_config = [](json c) {
    if (c.is_object()) c.erase("starts_per_type");
    return c;
  };
  if (j.value("seed", std::uint64_t{0}) != seed ||
      episode_config(j.value("config", json())) != episode_config(method_config(r, m)))
    return std::nullopt;
  Episode e = Episode::from_json(j);
  e.type = type;
  for (std::size_t i = 0; keep; ++i) {
    const fs::path pic = picture_file(r, m, type, k, i);
    if (!fs::exists(pic)) break;
    try {
      e.pictures.push_back(core::read_image_file(pic.string(), cv::IMREAD_COLOR));
    } catch (const Error&) {
      return std::nullopt;  // an unreadable picture: the episode is recomputed
    }
  }
  if (keep && e.pictures.size() != e.curve.size()) return std::nullopt;
  return e;
}

void save_episode(const Run& r, const Method& m, const Episode& e, int k) {
  json cached = e.to_json();
  cached["config"] = method_config(r, m);
  for (std::size_t i = 0; i < e.pictures.size(); ++i)
    core::write_image(picture_file(r, m, e.type, k, i).string(), e.pictures[i]);
  core::write_text_file(episode_file(r, m, e.type, k).string(), cached.dump() + "\n");
}

// Both phases from one seeded start in the simulated world; `keep` = keep a picture after every observation (of
// `panel`, else of r.crop).
Episode run_episode(const Run& r, const Method& m, const std::string& type, std::uint64_t seed, bool keep,
                    const std::optional<cv::Rect>& panel = std::nullopt) {
  Episode e;
  e.type = type;
  e.seed = seed;
  simulation::ClothWorld w = start_world(type, e.seed, r.cloth, r.s, r.start_cache);
  simulation::SimRobot robot(w, r.s.robot);
  core::Rng rng(core::derive_seed(e.seed, 77));
  auto obs = [&]() {
    unfolding::HeightImage img = observe(w, r.cams, rng);
    if (keep) e.pictures.push_back(height_picture(img, 0.06, panel.value_or(r.crop)));
    return img;
  };
  unfolding::UnfoldingLoopOptions lo = m.loop;
  lo.seed = e.seed;
  e.run = unfolding::run_unfolding(robot, obs, lo);
  e.initial_coverage = e.run.initial_coverage_m2;
  e.curve.push_back(e.run.initial_pc_flat);
  e.coverage.push_back(e.run.initial_coverage_m2);
  if (e.run.initial_pc_flat >= lo.target_pc_flat) e.pulls_to_95 = 0;
  for (std::size_t i = 0; i < e.run.pulls.size(); ++i) {
    e.curve.push_back(e.run.pulls[i].pc_flat);
    e.coverage.push_back(e.run.pulls[i].coverage_m2);
    if (e.pulls_to_95 < 0 && e.run.pulls[i].pc_flat >= lo.target_pc_flat) e.pulls_to_95 = static_cast<int>(i) + 1;
  }
  e.final_nc = std::abs(r.flat_cov - e.initial_coverage) > 1e-9
                   ? unfolding::normalised_coverage(e.run.final_coverage_m2, e.initial_coverage, r.flat_cov)
                   : std::nan("");
  return e;
}

// Both phases from every start ([Diss §4.4.2-4.4.4] and the statistics), each from the cache when it is there.
// Episodes run in parallel on the context's pool (each from its own seeded start, writing its own cache files) and
// are combined in start order; a sharded run makes only its share (ctx.mine) and returns none.
// The method with the run's cloth settings (its PC_flat mu and pull lengths; the washcloth's: the method itself).
Method method_for(const Run& r, const Method& m) {
  for (const Method& x : methods_of(r.s.loop))
    if (x.name == m.name) return x;
  return m;
}

std::vector<Episode> run_episodes(Run& r, const Method& method) {
  const Method m = method_for(r, method);
  std::vector<std::pair<std::string, int>> jobs;
  for (const std::string& type : r.start_types)
    for (int k = 0; k < r.s.starts_per_type; ++k) jobs.emplace_back(type, k);
  std::vector<std::optional<Episode>> slots(jobs.size());
  const std::size_t done_before = r.done_units;
  core::parallel_for(
      r.ctx.pool, jobs.size(),
      [&](std::size_t j) {
        if (!r.ctx.mine(j)) return;
        const auto& [type, k] = jobs[j];
        const std::uint64_t seed = episode_seed(r.ctx.seed, type, k, r.seed_offset);
        // The figures show [Diss]'s first starts (the extended protocol: every method's).
        const bool keep = k == 0 && (m.cache_prefix.empty() || r.extended);
        std::optional<Episode> e = load_episode(r, m, type, k, seed, keep);
        if (!e) {
          e = run_episode(r, m, type, seed, keep);
          save_episode(r, m, *e, k);
        }
        slots[j] = std::move(e);
      },
      [&](std::size_t done) {
        core::report(r.ctx.progress, "unfolding: episodes (" + m.name + ")", done_before + done, r.total_units);
      });
  r.done_units = done_before + jobs.size();
  std::vector<Episode> episodes;
  if (r.ctx.sharded()) return episodes;
  for (auto& e : slots) episodes.push_back(std::move(*e));
  return episodes;
}

// Fig. 4.9: phase 1 from each start type (the first start of each).
void write_phase1(Report& report, const Run& r, const std::vector<Episode>& episodes) {
  json phase1 = json::object();
  std::vector<std::vector<std::string>> p1rows;
  std::vector<cv::Mat> p1pics;
  std::vector<std::string> p1caps;
  for (const Episode& e : episodes) {
    if (e.seed != episode_seed(r.ctx.seed, e.type, 0)) continue;
    const double after = e.run.pc_flat_after_phase1 >= 0 ? e.run.pc_flat_after_phase1 : e.run.final_pc_flat;
    phase1[e.type] = {{"initial", e.run.initial_pc_flat}, {"final", after}};
    const DissPhase1& d = diss_phase1(e.type);
    p1rows.push_back({e.type, percent(e.run.initial_pc_flat), percent(after), percent(d.initial), percent(d.final)});
    const std::size_t after_idx = std::min<std::size_t>(8, e.pictures.size() - 1);
    p1pics.push_back(e.pictures.front());
    p1caps.push_back(e.type + " initial " + percent(e.run.initial_pc_flat));
    p1pics.push_back(e.pictures[after_idx]);
    p1caps.push_back(e.type + " after phase 1 " + percent(after));
  }
  report.results["phase1"] = phase1;
  report.add_markdown("## Phase 1 from three starts ([Diss §4.4.3], Fig. 4.9)\n\nPC_flat (Eq. 4.4, mu = " +
                      fixed(r.s.loop.plan.pc_flat_mu_m * 1000, 1) +
                      " mm) before and after the eight pulls of phase 1.");
  report.add_markdown(markdown_table({"start", "initial", "after phase 1", "[Diss] initial", "[Diss] final"}, p1rows));
  report.add_figure("unfolding_phase1.png", image_strip(p1pics, p1caps, 180),
                    "Before/after phase 1 per start type ([Diss Fig. 4.9]).");
}

// Figs. 4.10/4.11: both phases from the folded start, and the flatness curve of every figure episode.
void write_folded_run(Report& report, const std::vector<Episode>& episodes) {
  const Episode* fig = nullptr;
  for (const Episode& e : episodes)
    if (e.type == "folded" && !fig) fig = &e;
  if (fig) {
    report.results["curve"] = fig->curve;
    report.results["curve_stop_reason"] = fig->run.stop_reason;
    std::vector<cv::Mat> pics;
    std::vector<std::string> caps;
    const std::size_t n = fig->pictures.size();
    const std::size_t step = std::max<std::size_t>(1, (n + 8) / 9);
    for (std::size_t i = 0; i < n; i += step) {
      pics.push_back(fig->pictures[i]);
      caps.push_back("pull " + std::to_string(i) + ": " + percent(fig->curve[i]));
    }
    if ((n - 1) % step) {
      pics.push_back(fig->pictures.back());
      caps.push_back("pull " + std::to_string(n - 1) + ": " + percent(fig->curve.back()));
    }
    report.add_markdown(
        "## Both phases from the folded start ([Diss §4.4.4], Figs. 4.10/4.11)\n\nStopped: " + fig->run.stop_reason +
        " after " + std::to_string(fig->run.pulls.size()) + " pulls, final PC_flat " + percent(fig->run.final_pc_flat) +
        " ([Diss]: " + percent(kDissBothPhasesFinalPcFlat, 2) + " after " + std::to_string(kDissBothPhasesPulls) +
        " pulls).");
    report.add_figure("unfolding_folded_run.png", image_strip(pics, caps, 160),
                      "Selected configurations ([Diss Fig. 4.10]).");
  }
  LineChart lc;
  lc.title = "PC_flat per pull (Fig. 4.11), first start of each type";
  lc.x_label = "pull";
  lc.y_label = "PC_flat";
  lc.y_min = 0;
  lc.y_max = 1;
  for (const Episode& e : episodes) {
    if (!e.pictures.size()) continue;
    LineSeries ls;
    ls.name = e.type;
    for (std::size_t i = 0; i < e.curve.size(); ++i) ls.x.push_back(static_cast<double>(i)), ls.y.push_back(e.curve[i]);
    lc.series.push_back(ls);
  }
  report.add_figure("unfolding_flatness_curves.png", draw_line_chart(lc), "Flatness per pull ([Diss Fig. 4.11]).");
}

// Beyond [Diss] (issue 19): the episodes that never reached 95 % flat, run again with their pictures (the run is
// deterministic: the same seed gives the same pulls), each picture with the pull planned on it: a circle at the
// grasp and an arrow to the target, white toward the centroid, magenta away; phase-1 pulls grey.
cv::Mat picture_with_pull(const cv::Mat& picture, const unfolding::PullRecord& pull, const cv::Rect& crop) {
  cv::Mat out = picture.clone();
  const cv::Point g = pull.action.grasp_px - crop.tl();
  const cv::Point t(static_cast<int>(std::lround(pull.action.target_px.x)) - crop.x,
                    static_cast<int>(std::lround(pull.action.target_px.y)) - crop.y);
  const cv::Scalar colour = pull.action.phase == unfolding::PullPhase::kPhase1 ? cv::Scalar(160, 160, 160)
                            : pull.action.toward_centroid                     ? cv::Scalar(255, 255, 255)
                                                                              : cv::Scalar(255, 0, 255);
  cv::circle(out, g, 5, colour, 2, cv::LINE_AA);
  cv::arrowedLine(out, g, t, colour, 3, cv::LINE_AA, 0, 0.25);
  if (!pull.grasped) cv::drawMarker(out, g, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 12, 2);
  return out;
}

// What the planner did in one failing episode, for its table row.
std::vector<std::string> failure_row(const Episode& e) {
  int phase2 = 0, toward = 0, missed = 0;
  std::map<std::string, int> notes;
  for (const unfolding::PullRecord& p : e.run.pulls) {
    if (!p.grasped) ++missed;
    if (p.action.phase != unfolding::PullPhase::kPhase2) continue;
    ++phase2;
    toward += p.action.toward_centroid ? 1 : 0;
    ++notes[p.note];
  }
  std::string top;
  for (const auto& [note, n] : notes)
    if (top.empty() || n > notes[top]) top = note;
  return {e.type, std::to_string(e.seed), percent(e.run.initial_pc_flat),
          e.run.pc_flat_after_phase1 < 0 ? std::string("—") : percent(e.run.pc_flat_after_phase1),
          percent(e.run.final_pc_flat), std::to_string(e.run.pulls.size()) + " (" + e.run.stop_reason + ")",
          std::to_string(toward) + " / " + std::to_string(phase2), std::to_string(missed),
          top.empty() ? "—" : top + " (" + std::to_string(notes[top]) + ")"};
}

void write_failures(Report& report, const Run& r, const Method& m, const std::vector<Episode>& episodes) {
  constexpr std::size_t kShown = 4;
  std::vector<const Episode*> failed;
  for (const Episode& e : episodes)
    if (e.pulls_to_95 < 0 && failed.size() < kShown) failed.push_back(&e);
  if (failed.empty()) return;
  std::vector<Episode> again(failed.size());  // the panels show the whole table: a failing cloth wanders
  core::parallel_for(r.ctx.pool, failed.size(), [&](std::size_t i) {
    again[i] = run_episode(r, m, failed[i]->type, failed[i]->seed, true, r.whole_table);
  });
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < again.size(); ++k) {
    const Episode& e = again[k];
    rows.push_back(failure_row(e));
    rows.back().push_back(e.curve == failed[k]->curve ? "yes" : "no");  // same seed, same pulls (or an old cache)
    // Eight panels: the start, after phase 1, then evenly to the last observation.
    const std::size_t n = e.pictures.size();
    std::vector<std::size_t> at = {0};
    if (n > 9) at.push_back(8);
    const std::size_t from = at.back();
    for (int j = 1; j <= 6 && n > 1; ++j) {
      const std::size_t i = from + (n - 1 - from) * static_cast<std::size_t>(j) / 6;
      if (i != at.back()) at.push_back(i);
    }
    std::vector<cv::Mat> pics;
    std::vector<std::string> caps;
    for (std::size_t i : at) {
      pics.push_back(i < e.run.pulls.size() ? picture_with_pull(e.pictures[i], e.run.pulls[i], r.whole_table) : e.pictures[i]);
      caps.push_back("pull " + std::to_string(i) + ": " + percent(e.curve[i]));
    }
    report.add_figure("unfolding_" + m.cache_prefix + "failure_" + std::to_string(k) + ".png",
                      image_strip(pics, caps, 160),
                      "A " + e.type + " start that never reached 95 % flat (seed " + std::to_string(e.seed) +
                          "): the pull planned on each picture (grey: phase 1; white: toward the centroid; magenta: "
                          "away; a red cross: the gripper closed on nothing).");
  }
  report.add_markdown(
      "## Where the " + m.label + " fails (not in [Diss]; issue 19)\n\nThe first " + std::to_string(again.size()) +
      " episodes that never reached 95 % flat, run again with their pictures (figures `unfolding_" + m.cache_prefix +
      "failure_*.png`).\n\n" +
      markdown_table({"start", "seed", "initial", "after phase 1", "final", "pulls", "phase 2 toward centroid",
                      "empty grasps", "most frequent plan", "rerun = recorded run"},
                     rows));
}

// Beyond [Diss]: Wilson 95% interval of a success rate (episodes are independent: one seed each).
std::string interval_text(int successes, int n) {
  if (n <= 0) return std::string();
  const Interval i = wilson_interval(successes, n);
  return " [" + fixed(100 * i.low, 0) + "–" + fixed(100 * i.high, 0) + "]";
}

// The per-type table of the statistics: episodes, median final PC_flat, reached 95 %, median final NC.
// The numbers of a set of episodes (issue 19's keys).
json method_stats(const std::vector<const Episode*>& eps) {
  std::vector<double> finals, ncs, pulls95;
  int success = 0;
  for (const Episode* e : eps) {
    finals.push_back(e->run.final_pc_flat);
    if (std::isfinite(e->final_nc)) ncs.push_back(e->final_nc);
    if (e->pulls_to_95 >= 0) ++success, pulls95.push_back(e->pulls_to_95);
  }
  const int n = static_cast<int>(eps.size());
  const Interval i = wilson_interval(success, std::max(1, n));
  return {{"episodes", n},
          {"median_final_nc", ncs.empty() ? json(nullptr) : json(median(ncs))},
          {"median_final_pc_flat", median(finals)},
          {"success_rate_95", n ? static_cast<double>(success) / n : 0.0},
          {"episodes_reaching_95", success},
          {"success_rate_95_interval_95", {i.low, i.high}},
          {"median_pulls_to_95", pulls95.empty() ? json(nullptr) : json(median(pulls95))}};
}

// The statistics table's row of each start type.
std::vector<std::vector<std::string>> per_type_rows(const std::vector<Episode>& episodes) {
  std::vector<std::vector<std::string>> erows;
  for (const std::string& t : kStartTypes) {
    std::vector<const Episode*> of_type;
    for (const Episode& e : episodes)
      if (e.type == t) of_type.push_back(&e);
    const json st = method_stats(of_type);
    const int n = st.at("episodes"), success = st.at("episodes_reaching_95");
    const double nc = st.at("median_final_nc").is_null() ? std::nan("") : st.at("median_final_nc").get<double>();
    erows.push_back({t, std::to_string(n), percent(st.at("median_final_pc_flat").get<double>()),
                     percent(st.at("success_rate_95").get<double>()) + interval_text(success, n), fixed(nc, 2)});
  }
  return erows;
}

std::string stats_cell(const json& j, const std::string& key, bool pct) {
  if (j.at(key).is_null()) return "—";
  return pct ? percent(j.at(key).get<double>()) : fixed(j.at(key).get<double>(), key == "median_final_nc" ? 2 : 0);
}

// Beyond [Diss] (issue 19): every method on the same starts. results.methods[method]["washcloth"][start], the best
// method (the most episodes reaching 95 %, then the fewest median pulls) and its numbers pooled over the starts.
void write_methods(Report& report, const std::vector<Method>& methods, const std::vector<std::vector<Episode>>& runs) {
  json jm = json::object(), pooled = json::object();
  std::vector<std::vector<std::string>> rows;
  std::string best;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    std::vector<const Episode*> all;
    for (const std::string& t : kStartTypes) {
      std::vector<const Episode*> of_type;
      for (const Episode& e : runs[i])
        if (e.type == t) of_type.push_back(&e), all.push_back(&e);
      const json st = method_stats(of_type);
      jm[methods[i].name]["washcloth"][t] = st;
      rows.push_back({methods[i].label, t, std::to_string(st.at("episodes").get<int>()),
                      stats_cell(st, "median_final_pc_flat", true),
                      std::to_string(st.at("episodes_reaching_95").get<int>()) +
                          interval_text(st.at("episodes_reaching_95").get<int>(), st.at("episodes").get<int>()),
                      stats_cell(st, "median_pulls_to_95", false), stats_cell(st, "median_final_nc", true)});
    }
    pooled[methods[i].name] = method_stats(all);
    const json& p = pooled[methods[i].name];
    auto key = [](const json& j) {
      return std::make_pair(j.at("episodes_reaching_95").get<int>(),
                            -(j.at("median_pulls_to_95").is_null() ? 1e9 : j.at("median_pulls_to_95").get<double>()));
    };
    if (best.empty() || key(p) > key(pooled[best])) best = methods[i].name;
  }
  report.results["methods"] = jm;
  report.results["best"] = best;
  report.results["best_pooled"] = pooled[best];
  report.results["pooled"] = pooled;
  report.add_markdown(
      "## Planners on the same starts (not in [Diss]; issue 19)\n\nEach method from the same seeded starts of the "
      "washcloth. The flap planner (`unfolding/flap_planner.hpp`) reads the depth image alone: the cloth raised above "
      "PC_flat's mu is a second layer, where it meets the outline is the fold line, and its pixel farthest from that "
      "line is the free corner, which is put down mirrored across the fold line; where no raised region meets the "
      "outline it pulls as [Diss]'s phase 2. It has no phase 1. None of its parameters was tuned on these seeds.\n\n" +
      markdown_table({"method", "start", "episodes", "median final PC_flat", "reached 95% [Wilson 95%]",
                      "median pulls to 95%", "median final NC"},
                     rows) +
      "\nBest (most episodes reaching 95 %, then fewest pulls): " + best + ".");
}

// Statistics over seeded starts (not in [Diss]).
void write_statistics(Report& report, const Setup& s, const std::vector<Episode>& episodes) {
  json eps = json::array();
  std::vector<const Episode*> all;
  for (const Episode& e : episodes) {
    eps.push_back({{"type", e.type},
                   {"seed", e.seed},
                   {"pulls", e.run.pulls.size()},
                   {"initial_pc_flat", e.run.initial_pc_flat},
                   {"pc_flat_after_phase1", e.run.pc_flat_after_phase1},
                   {"final_pc_flat", e.run.final_pc_flat},
                   {"final_nc", std::isfinite(e.final_nc) ? json(e.final_nc) : json(nullptr)},
                   {"pulls_to_95", e.pulls_to_95 >= 0 ? json(e.pulls_to_95) : json(nullptr)},
                   {"stop_reason", e.run.stop_reason}});
    all.push_back(&e);
  }
  report.results["episodes"] = eps;
  const json st = method_stats(all);
  for (const char* key : {"median_final_pc_flat", "success_rate_95", "episodes_reaching_95", "median_pulls_to_95",
                          "median_final_nc"})
    report.results[key] = st.at(key);
  if (!episodes.empty()) report.results["success_rate_95_interval_95"] = st.at("success_rate_95_interval_95");
  report.results["diss"] = diss_json();
  // `unfold plan` with --preset diss and without: results.methods' keys.
  report.results["presets"] = {{"diss", "diss"}, {"default", unfolding::to_string(unfolding::UnfoldOptions{}.planner)}};
  report.add_markdown("## Statistics over seeded starts (not in [Diss])\n\n" + std::to_string(s.starts_per_type) +
                      " starts per type, both phases, up to " + std::to_string(s.max_pulls) +
                      " pulls; stop when PC_flat >= 95% or the mask stops changing. NC = SoftGym normalised coverage "
                      "(cov - cov0)/(cov_flat - cov0).");
  report.add_markdown(markdown_table({"start", "episodes", "median final PC_flat", "reached 95%", "median final NC"},
                                     per_type_rows(episodes)));
  const json& pulls = st.at("median_pulls_to_95");
  const json& nc = st.at("median_final_nc");
  report.add_markdown("Overall: median final PC_flat " + percent(st.at("median_final_pc_flat").get<double>()) + ", " +
                      percent(st.at("success_rate_95").get<double>()) +
                      interval_text(st.at("episodes_reaching_95").get<int>(), static_cast<int>(episodes.size())) +
                      " of episodes reach 95% (bracketed: Wilson 95% interval), median pulls to 95% " +
                      (pulls.is_null() ? std::string("n/a") : fixed(pulls.get<double>(), 0)) + ", median final NC " +
                      (nc.is_null() ? std::string("n/a") : fixed(nc.get<double>(), 2)) + ".");
}


// ---- Beyond [Diss] (issue 19): the extended protocol, three cloths x four start types ----

// The cloths --cloths names, in the order washcloth, towel, tshirt.
std::vector<std::string> cloth_list(const std::string& cloths) {
  std::vector<std::string> out;
  for (const char* name : {"washcloth", "towel", "tshirt"})
    if (cloths == "all" || ("," + cloths + ",").find(std::string(",") + name + ",") != std::string::npos)
      out.push_back(name);
  return out;
}

// A cloth of the extended protocol with its settings: the washcloth as [Diss]'s protocol runs it; the towel and the
// T-shirt at a 2 cm particle spacing (at the washcloth's 1 cm they would have four and eight times its particles),
// with the grasp and the layer threshold of that spacing: PC_flat's mu half a layer above the top layer of the
// garment's own flat spread (the T-shirt lies in two layers, its front panel one spacing above its back), and
// [Diss]'s away pulls a sixth of the cloth's longer side as on the washcloth. Seeds: their own (cloth_offset).
std::unique_ptr<Run> cloth_run(const Run& protocol, const std::string& name, int layers, std::uint64_t offset,
                               const std::string& suffix) {
  // The towel and the T-shirt lie on a 2.0 m x 1.5 m table under the overhead Kinect at 1.5 m (its view, 1.8 m x
  // 1.4 m, holds the table less its 15 cm margin): on the washcloth's 1.6 m x 1.2 m table a 90 cm towel pulled
  // toward the margin hangs over the edge and slides off.
  const bool large = name != "washcloth";
  simulation::WorldCameraOptions co;
  if (large) co.overhead_position_m = {0.0, 0.0, 1.5};
  std::unique_ptr<Run> run(new Run{protocol.ctx, protocol.s, protocol.cloth, protocol.start_cache, protocol.episode_cache,
                                   simulation::WorldCameras(co), 0, 0, protocol.flat_cov, protocol.crop,
                                   protocol.whole_table, protocol.config});
  Run& r = *run;
  r.cloth_name = name;
  r.extended = true;
  r.seed_offset = offset;
  r.start_types = kExtendedStartTypes;
  r.total_units = r.done_units = 0;
  if (name == "washcloth") {
    r.start_types = {"two_folds", "crumpled"};  // dropped and folded are the protocol's own episodes
    return run;
  }
  Setup& s = r.s;
  s.scene.table.x_min = -1.0, s.scene.table.x_max = 1.0, s.scene.table.y_min = -0.75, s.scene.table.y_max = 0.75;
  s.loop.plan.workspace_x_min_m = s.scene.table.x_min + 0.15;
  s.loop.plan.workspace_x_max_m = s.scene.table.x_max - 0.15;
  s.loop.plan.workspace_y_min_m = s.scene.table.y_min + 0.15;
  s.loop.plan.workspace_y_max_m = s.scene.table.y_max - 0.15;
  s.rest_spacing_m = 0.02;
  s.robot.grasp_radius_m = 0.6 * s.rest_spacing_m + 0.005;
  s.robot.pinch_depth_m = 0.5 * thickness_m(s);
  r.cloth = name == "towel" ? towel(r.ctx.seed, s.rest_spacing_m) : tshirt(r.ctx.seed, s.rest_spacing_m);
  s.loop.plan.pc_flat_mu_m = s.scene.cloth.table_offset_m + (layers - 1) * s.rest_spacing_m + 0.5 * thickness_m(s);
  s.loop.plan.away_distance_m = std::max(r.cloth.width_m, r.cloth.height_m) / 6;
  r.start_cache = data_dir(r.ctx, "unfolding-starts-" + name + suffix);
  r.episode_cache = data_dir(r.ctx, "unfolding-episodes-" + name + suffix);
  r.config = config_json(r.s, r.cloth);
  r.config["cloth"]["name"] = name;
  r.config["table_m"] = {s.scene.table.x_min, s.scene.table.x_max, s.scene.table.y_min, s.scene.table.y_max};
  r.config["camera_height_m"] = co.overhead_position_m.z();
  return run;
}

// The episodes of one cloth and start type, per method (in methods' order).
struct Cell {
  std::string cloth, start;
  double flat_cov = 0;
  std::vector<std::vector<const Episode*>> by_method;
};

// One row of pictures of an episode: up to seven observations from the start to the last, each with the pull planned
// on it (failure_row's arrows), padded on the right to `width` when given.
cv::Mat episode_strip(const Episode& e, const cv::Rect& crop, const std::string& label) {
  const std::size_t n = e.pictures.size();
  std::vector<std::size_t> at;
  for (int j = 0; j <= 6 && n > 0; ++j) {
    const std::size_t i = (n - 1) * static_cast<std::size_t>(j) / 6;
    if (at.empty() || i != at.back()) at.push_back(i);
  }
  std::vector<cv::Mat> pics;
  std::vector<std::string> caps;
  for (std::size_t i : at) {
    pics.push_back(i < e.run.pulls.size() ? picture_with_pull(e.pictures[i], e.run.pulls[i], crop) : e.pictures[i]);
    caps.push_back((i == 0 ? label + ", " : std::string()) + "pull " + std::to_string(i) + ": " + percent(e.curve[i]));
  }
  return image_strip(pics, caps, 150);
}

cv::Mat stack_rows(const std::vector<cv::Mat>& rows) {
  int width = 0;
  for (const cv::Mat& m : rows) width = std::max(width, m.cols);
  std::vector<cv::Mat> padded;
  for (const cv::Mat& m : rows) {
    cv::Mat p;
    cv::copyMakeBorder(m, p, 0, 4, 0, width - m.cols, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
    padded.push_back(p);
  }
  cv::Mat out;
  cv::vconcat(padded, out);
  return out;
}

// Median of coverage / the flat spread's coverage after pull i, over episodes (one that stopped keeps its last value).
LineSeries coverage_series(const std::string& name, const std::vector<const Episode*>& eps, double flat_cov, int upto) {
  LineSeries ls;
  ls.name = name;
  for (int i = 0; i <= upto; ++i) {
    std::vector<double> v;
    for (const Episode* e : eps)
      if (!e->coverage.empty()) v.push_back(e->coverage[std::min<std::size_t>(i, e->coverage.size() - 1)] / flat_cov);
    if (v.empty()) break;
    ls.x.push_back(i);
    ls.y.push_back(median(v));
  }
  return ls;
}

/// The extended part's tables and keys (methods, extended_pooled, best, best_pooled, ...); returns the best method's
/// name.
std::string write_extended_tables(Report& report, const std::vector<Method>& methods, const std::vector<Cell>& cells) {
  json& jm = report.results["methods"];
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<const Episode*>> pooled_eps(methods.size());
  std::vector<std::vector<double>> pooled_ratio(methods.size());
  // Final coverage over the flat spread's: NC's (cov - cov0) / (cov_flat - cov0) is ill-conditioned for a start that
  // already covers nearly the flat area (a coarse T-shirt often lands so), this is not.
  auto ratios = [](const std::vector<const Episode*>& eps, double flat_cov) {
    std::vector<double> v;
    for (const Episode* e : eps) v.push_back(e->run.final_coverage_m2 / flat_cov);
    return v;
  };
  for (const Cell& c : cells)
    for (std::size_t i = 0; i < methods.size(); ++i) {
      json st = method_stats(c.by_method[i]);
      const std::vector<double> ratio = ratios(c.by_method[i], c.flat_cov);
      st["median_final_coverage_ratio"] = median(ratio);
      pooled_ratio[i].insert(pooled_ratio[i].end(), ratio.begin(), ratio.end());
      jm[methods[i].name][c.cloth][c.start] = st;
      pooled_eps[i].insert(pooled_eps[i].end(), c.by_method[i].begin(), c.by_method[i].end());
      rows.push_back({methods[i].label, c.cloth, c.start, std::to_string(st.at("episodes").get<int>()),
                      stats_cell(st, "median_final_pc_flat", true),
                      std::to_string(st.at("episodes_reaching_95").get<int>()) +
                          interval_text(st.at("episodes_reaching_95").get<int>(), st.at("episodes").get<int>()),
                      stats_cell(st, "median_pulls_to_95", false), stats_cell(st, "median_final_nc", true),
                      percent(st.at("median_final_coverage_ratio").get<double>())});
    }
  json pooled = json::object();
  std::string best;
  std::vector<std::vector<std::string>> prow;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    pooled[methods[i].name] = method_stats(pooled_eps[i]);
    pooled[methods[i].name]["median_final_coverage_ratio"] = median(pooled_ratio[i]);
    const json& p = pooled[methods[i].name];
    auto key = [](const json& j) {
      return std::make_pair(j.at("episodes_reaching_95").get<int>(),
                            -(j.at("median_pulls_to_95").is_null() ? 1e9 : j.at("median_pulls_to_95").get<double>()));
    };
    if (best.empty() || key(p) > key(pooled[best])) best = methods[i].name;
    prow.push_back({methods[i].label, std::to_string(p.at("episodes").get<int>()),
                    stats_cell(p, "median_final_pc_flat", true),
                    std::to_string(p.at("episodes_reaching_95").get<int>()) +
                        interval_text(p.at("episodes_reaching_95").get<int>(), p.at("episodes").get<int>()),
                    stats_cell(p, "median_pulls_to_95", false), stats_cell(p, "median_final_nc", true),
                    percent(p.at("median_final_coverage_ratio").get<double>())});
  }
  json over = json::array();
  for (const Cell& c : cells) over.push_back(c.cloth + "/" + c.start);
  report.results["protocol_best"] = report.results["best"];
  report.results["extended_pooled"] = pooled;
  report.results["best"] = best;
  report.results["best_pooled"] = pooled[best];
  report.results["best_pooled_over"] = over;
  const json& b = pooled[best];
  const bool nc_ok = !b.at("median_final_nc").is_null() && b.at("median_final_nc").get<double>() >= 0.95;
  const bool rate_ok = b.at("success_rate_95").get<double>() >= 0.9;
  const bool pulls_ok = !b.at("median_pulls_to_95").is_null() && b.at("median_pulls_to_95").get<double>() <= 10;
  report.results["best_meets_issue_19"] = {{"median_final_nc_ge_0_95", nc_ok},
                                           {"success_rate_95_ge_0_9", rate_ok},
                                           {"median_pulls_to_95_le_10", pulls_ok}};
  report.add_markdown(
      "## Three cloths, four start types (not in [Diss]; issue 19)\n\nThe washcloth, a towel and a T-shirt from 20 (quick: "
      "2) seeded starts each of dropped, folded over the table's edge ([Diss]'s folded), folded twice "
      "(`fold_twice_scene`) and crumpled (`crumple_scene`: four random pick-and-place moves toward the middle). The "
      "washcloth's dropped and folded episodes are the protocol's above. NC and PC_flat are against each cloth's own "
      "flat spread (the T-shirt's: two layers, so its mu lies half a layer above the second). Towel and T-shirt: 2 cm "
      "particle spacing.\n\n" +
      markdown_table({"method", "cloth", "start", "episodes", "median final PC_flat", "reached 95% [Wilson 95%]",
                      "median pulls to 95%", "median final NC", "median final coverage / flat"},
                     rows) +
      "\nPooled over every cloth and start above:\n\n" +
      markdown_table({"method", "episodes", "median final PC_flat", "reached 95% [Wilson 95%]", "median pulls to 95%",
                      "median final NC", "median final coverage / flat"},
                     prow) +
      "\nBest (most episodes reaching 95 %, then fewest pulls): " + best + ". Issue 19's targets for it: median final NC "
      ">= 0.95 " + (nc_ok ? "met" : "not met") + ", >= 90 % reaching 95 % " + (rate_ok ? "met" : "not met") +
      ", median <= 10 pulls " + (pulls_ok ? "met" : "not met") + ".");
  return best;
}

/// The extended part's figures: coverage against pulls per cloth, one picture strip per start type (of `best`).
void write_extended_figures(Report& report, const std::vector<Method>& methods, const std::vector<Cell>& cells,
                            const std::vector<std::unique_ptr<Run>>& runs, int max_pulls, const std::string& best) {
  // Coverage against pulls, per cloth: each method's median over the cloth's episodes.
  for (const auto& run : runs) {
    const Run& r = *run;
    LineChart lc;
    lc.title = "Coverage / flat coverage per pull, " + r.cloth_name + " (median over its episodes)";
    lc.x_label = "pull";
    lc.y_label = "coverage / flat";
    lc.y_min = 0;
    lc.y_max = 1.1;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      std::vector<const Episode*> eps;
      for (const Cell& c : cells)
        if (c.cloth == r.cloth_name) eps.insert(eps.end(), c.by_method[i].begin(), c.by_method[i].end());
      lc.series.push_back(coverage_series(methods[i].label, eps, r.flat_cov, std::min(max_pulls, 40)));
    }
    report.add_figure("unfolding_coverage_" + r.cloth_name + ".png", draw_line_chart(lc),
                      "Coverage against pulls on the " + r.cloth_name + ", per method (issue 19).");
  }
  // One picture strip per start type: the best method's first start of each cloth (where its pictures were kept).
  std::size_t bi = 0;
  for (std::size_t i = 0; i < methods.size(); ++i)
    if (methods[i].name == best) bi = i;
  for (const std::string& t : kExtendedStartTypes) {
    std::vector<cv::Mat> strips;
    for (const Cell& c : cells) {
      if (c.start != t) continue;
      const Run* run = nullptr;
      for (const auto& r : runs)
        if (r->cloth_name == c.cloth) run = r.get();
      for (const Episode* e : c.by_method[bi])
        if (run && !e->pictures.empty() && e->seed == episode_seed(run->ctx.seed, t, 0, run->seed_offset)) {
          strips.push_back(episode_strip(*e, run->crop, c.cloth));
          break;
        }
    }
    if (strips.empty()) continue;
    report.add_figure("unfolding_strip_" + t + ".png", stack_rows(strips),
                      "The " + methods[bi].label + " from the first " + t +
                          " start of each cloth: the pull planned on each picture (white: toward the centroid; "
                          "magenta: away or a flap pull; a red cross: the gripper closed on nothing).");
  }
}

}  // namespace

void run_unfolding_experiment(const ExperimentContext& ctx, const UnfoldingExperimentOptions& options) {
  // Options first: a bad one fails before anything is written.
  if (auto e = options.validate()) throw Error("experiment unfolding", *e);
  const int starts_per_type = options.starts.value_or(ctx.quick ? 2 : Setup{}.starts_per_type);
  const int max_pulls = options.max_pulls.value_or(ctx.quick ? 10 : Setup{}.max_pulls);
  Report report("unfolding", run_info(ctx, options.to_json(), options.flags()));
  // Set-up: the settings, the washcloth, the caches.
  const Setup s = make_setup(ctx, starts_per_type, max_pulls);
  Run r{ctx, s, washcloth(ctx.seed, s.rest_spacing_m), {}, {}, simulation::WorldCameras(), 0, 0, 0, {}, {}};
  r.config = report.config = config_json(r.s, r.cloth);
  report.add_markdown(setup_markdown(r.s, r.cloth, ctx.quick));
  const std::string suffix = ctx.quick ? "-quick" : "";
  r.start_cache = data_dir(ctx, "unfolding-starts" + suffix);
  r.episode_cache = data_dir(ctx, "unfolding-episodes" + suffix);
  const std::vector<Method> methods = methods_of(r.s.loop);
  r.total_units = 1 + 8 + methods.size() * kStartTypes.size() * static_cast<std::size_t>(r.s.starts_per_type);
  core::report(ctx.progress, "unfolding: flat reference", r.done_units, r.total_units);

  // Run: the flat reference, the eight directions, the episodes.
  auto t0 = Clock::now();
  flat_reference(r, report);
  report.add_timing("flat_reference", seconds_since(t0));
  // Beyond [Diss] (issue 19): the extended protocol's cloths, each with its flat reference.
  std::vector<std::unique_ptr<Run>> extra;
  for (const std::string& name : cloth_list(options.cloths)) {
    const std::uint64_t offset = name == "washcloth" ? 0 : name == "towel" ? 10'000 : 20'000;
    extra.push_back(cloth_run(r, name, name == "tshirt" ? 2 : 1, offset, suffix));
    r.total_units += 1 + methods.size() * extra.back()->start_types.size() * static_cast<std::size_t>(r.s.starts_per_type);
  }
  for (auto& x : extra) {
    x->total_units = r.total_units;
    if (x->cloth_name != "washcloth") flat_reference(*x, report);
    else x->flat_cov = r.flat_cov, x->crop = r.whole_table;
  }
  if (ctx.sharded()) {  // a shard makes its episodes' cache entries only; the unsharded run writes the report
    for (const Method& m : methods) run_episodes(r, m);
    for (auto& x : extra)
      for (const Method& m : methods) run_episodes(*x, m);
    return;
  }
  t0 = Clock::now();
  eight_directions(r, report);
  report.add_timing("directions", seconds_since(t0));
  t0 = Clock::now();
  std::vector<std::vector<Episode>> runs;
  for (const Method& m : methods) {
    runs.push_back(run_episodes(r, m));
    report.add_timing(m.cache_prefix.empty() ? "episodes" : "episodes_" + m.name, seconds_since(t0));
    t0 = Clock::now();
  }
  const std::vector<Episode>& episodes = runs.front();  // [Diss]'s
  std::vector<std::vector<std::vector<Episode>>> extra_runs;  // [cloth][method]
  std::size_t done = r.done_units;
  for (auto& x : extra) {
    x->done_units = done;
    extra_runs.emplace_back();
    for (const Method& m : methods) extra_runs.back().push_back(run_episodes(*x, m));
    done = x->done_units;
    report.add_timing("episodes_extended_" + x->cloth_name, seconds_since(t0));
    t0 = Clock::now();
  }

  // Score and write.
  write_phase1(report, r, episodes);
  write_folded_run(report, episodes);
  write_statistics(report, r.s, episodes);
  write_methods(report, methods, runs);
  if (!extra.empty()) {
    std::vector<Cell> cells;
    for (std::size_t c = 0; c < extra.size(); ++c)
      for (const std::string& t : kExtendedStartTypes) {
        Cell cell{extra[c]->cloth_name, t, extra[c]->flat_cov, std::vector<std::vector<const Episode*>>(methods.size())};
        for (std::size_t i = 0; i < methods.size(); ++i) {
          const bool from_protocol = extra[c]->cloth_name == "washcloth" && (t == "dropped" || t == "folded");
          for (const Episode& e : from_protocol ? runs[i] : extra_runs[c][i])
            if (e.type == t) cell.by_method[i].push_back(&e);
        }
        cells.push_back(std::move(cell));
      }
    const std::string best = write_extended_tables(report, methods, cells);
    write_extended_figures(report, methods, cells, extra, r.s.max_pulls, best);
  }
  for (std::size_t i = 0; i < methods.size(); ++i) write_failures(report, r, methods[i], runs[i]);
  report.write();
}

}  // namespace clothsense::experiments
