// The unfolding experiments of [Diss §4.4] in the simulated world, closed loop through SimRobot.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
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

// A start configuration, simulated once and cached as the garment's particle positions (PLY). The
// world always starts from the cached positions at rest, so a first and a second run are the same.
simulation::ClothWorld start_world(const std::string& type, std::uint64_t seed, const simulation::Garment& cloth,
                                   const Setup& s, const std::string& cache_dir) {
  const fs::path cache = fs::path(cache_dir) / (type + "_" + std::to_string(seed) + ".ply");
  bool have = false;
  if (fs::exists(cache)) have = core::read_ply(cache.string()).vertices.size() == cloth.particle_count();
  if (!have) {
    simulation::Scene sc = type == "dropped"  ? simulation::drop_scene(cloth, seed, s.scene)
                           : type == "folded" ? simulation::fold_over_edge_scene(cloth, seed, s.scene)
                           : type == "placed" ? simulation::place_scene(cloth, seed, s.scene)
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

/// The seed of start `k` of start type `type`: derive_seed(seed, 2000 | 3000 | 4000 + k).
std::uint64_t episode_seed(std::uint64_t seed, const std::string& type, int k) {
  return core::derive_seed(seed, (type == "dropped" ? 2000 : type == "folded" ? 3000 : 4000) + k);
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
};

// Coverage of the cloth lying flat: NC's cov_flat.
void flat_reference(Run& r, Report& report) {
  const simulation::ClothWorld flat =
      start_world("flat", core::derive_seed(r.ctx.seed, 9), r.cloth, r.s, r.start_cache);
  core::Rng rng(core::derive_seed(r.ctx.seed, 19));
  const unfolding::HeightImage img = observe(flat, r.cams, rng);
  r.flat_cov = unfolding::coverage_m2(img);
  r.crop = table_crop(img, r.s.scene.table);
  r.whole_table = whole_table_crop(img, r.s.scene.table);
  report.results["flat_reference"] = {{"coverage_m2", r.flat_cov},
                                      {"pc_flat", unfolding::pc_flat(img, r.s.loop.plan.pc_flat_mu_m)}};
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
  if (e.run.initial_pc_flat >= lo.target_pc_flat) e.pulls_to_95 = 0;
  for (std::size_t i = 0; i < e.run.pulls.size(); ++i) {
    e.curve.push_back(e.run.pulls[i].pc_flat);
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
std::vector<Episode> run_episodes(Run& r, const Method& m) {
  std::vector<std::pair<std::string, int>> jobs;
  for (const std::string& type : kStartTypes)
    for (int k = 0; k < r.s.starts_per_type; ++k) jobs.emplace_back(type, k);
  std::vector<std::optional<Episode>> slots(jobs.size());
  const std::size_t done_before = r.done_units;
  core::parallel_for(
      r.ctx.pool, jobs.size(),
      [&](std::size_t j) {
        if (!r.ctx.mine(j)) return;
        const auto& [type, k] = jobs[j];
        const std::uint64_t seed = episode_seed(r.ctx.seed, type, k);
        const bool keep = k == 0 && m.cache_prefix.empty();  // the figures show [Diss]'s first starts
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
  if (ctx.sharded()) {  // a shard makes its episodes' cache entries only; the unsharded run writes the report
    for (const Method& m : methods) run_episodes(r, m);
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

  // Score and write.
  write_phase1(report, r, episodes);
  write_folded_run(report, episodes);
  write_statistics(report, r.s, episodes);
  write_methods(report, methods, runs);
  for (std::size_t i = 0; i < methods.size(); ++i) write_failures(report, r, methods[i], runs[i]);
  report.write();
}

}  // namespace clothsense::experiments
