// clothsense unfold plan: the next unfolding pull from a height image (or a depth image whose
// table plane is removed), as JSON, with an optional overlay picture [Diss ch. 4].

#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/plan_overlay.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"
#include "command.hpp"

namespace clothsense::app {

namespace {

struct UnfoldPlanArgs {
  std::string height, depth, camera, overlay;
  double camera_height_m = 0;  // 0 = not given
  double pixel_size_m = 0.001;
  double height_units = unfolding::kHeightPngUnitsPerMetre;
  int phase = 2;
  int direction = 0;
  std::uint64_t seed = 1;
  std::string preset = "default";
  OptionEdits<unfolding::UnfoldOptions> edits;  // over the preset's options
  unfolding::UnfoldOptions options;             // the preset with the edits (run_plan)
};

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The height image of the input: a height PNG (orthographic top view, or a camera looking straight down), or a depth
/// PNG whose table plane is fitted and removed (the hysteresis cloth mask; [Diss]'s 5 mm threshold under --preset diss).
/// `stats` receives what the depth mask measured (depth input only).
unfolding::HeightImage read_input(const UnfoldPlanArgs& a, std::optional<unfolding::HeightMaskStats>& stats) {
  std::optional<core::CameraInfo> info;
  if (!a.camera.empty()) info = core::read_camera_json(a.camera);
  if (!a.height.empty()) {
    std::optional<unfolding::TableView> view;
    if (info) view = unfolding::TableView::overhead(info->camera, a.camera_height_m > 0 ? a.camera_height_m : 1.0);
    if (!info) {
      // the image size is known only after reading; read once to learn it
      const auto probe = unfolding::read_height_png(a.height, std::nullopt, a.height_units);
      view = unfolding::TableView::orthographic(probe.width(), probe.rows(), a.pixel_size_m);
    }
    return unfolding::read_height_png(a.height, view, a.height_units);
  }
  const core::CameraInfo ci = info.value_or(core::CameraInfo{});
  const cv::Mat depth = core::read_depth_png(a.depth, ci.depth_scale);
  if (depth.cols != ci.camera.width || depth.rows != ci.camera.height)
    throw Error(a.depth, "depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                             " does not match the camera " + std::to_string(ci.camera.width) + "x" +
                             std::to_string(ci.camera.height));
  const auto mask_options =
      a.preset == "diss" ? unfolding::HeightFromDepthOptions::diss() : unfolding::HeightFromDepthOptions{};
  stats.emplace();
  return unfolding::height_image_from_depth(depth, ci.camera, unfolding::TablePlaneOptions{}, mask_options, &*stats);
}

/// The plan as the command prints it (docs/formats.md).
nlohmann::json plan_json(const UnfoldPlanArgs& a, const unfolding::HeightImage& image, const unfolding::PlanResult& plan,
                         const std::optional<unfolding::HeightMaskStats>& stats) {
  nlohmann::json j;
  j["input"] = a.height.empty() ? a.depth : a.height;
  if (stats)
    j["mask"] = {{"method", a.preset == "diss" ? "threshold" : "hysteresis"},
                 {"floor_sigma_m", stats->floor_sigma_m},
                 {"low_threshold_m", stats->low_threshold_m},
                 {"high_threshold_m", stats->high_threshold_m},
                 {"holes_filled_px", stats->holes_filled_px}};
  j["phase"] = a.phase;
  j["planner"] = a.phase == 1 ? "diss" : unfolding::to_string(a.options.planner);
  j["note"] = plan.note;
  j["pc_flat"] = unfolding::pc_flat(image, a.options.pc_flat_mu_m);
  j["coverage_m2"] = unfolding::coverage_m2(image);
  j["cloth_pixels"] = plan.analysis.cloth_area_px;
  j["corners"] = plan.analysis.corners.size();
  j["peak_corners"] = plan.analysis.peak_corners.size();
  if (plan.analysis.ridge.found()) {
    const auto& r = plan.analysis.ridge;
    j["peak_ridge"] = {{"peak_height_m", r.peak_height_m},
                       {"area_px", r.area_px},
                       {"centroid_px", {r.centroid_px.x(), r.centroid_px.y()}},
                       {"major_axis", {r.major_axis.x(), r.major_axis.y()}},
                       {"minor_axis", {r.minor_axis.x(), r.minor_axis.y()}}};
  }
  if (plan.action) {
    const auto& p = *plan.action;
    j["pull"] = {{"grasp_px", {p.grasp_px.x, p.grasp_px.y}},
                 {"grasp_point_m", vec(p.grasp_point_m)},
                 {"direction_deg", p.direction_rad * 180.0 / M_PI},
                 {"direction_world", vec(p.direction_world)},
                 {"distance_m", p.distance_m},
                 {"target_point_m", vec(p.target_point_m)},
                 {"target_px", {p.target_px.x, p.target_px.y}},
                 {"lift_height_m", p.lift_height_m},
                 {"toward_centroid", p.toward_centroid}};
  } else {
    j["pull"] = nullptr;
  }
  return j;
}

int run_plan(UnfoldPlanArgs& a) {
  if (a.height.empty() == a.depth.empty()) throw Error("unfold plan", "give exactly one of --height and --depth");
  a.options = a.edits.apply(a.preset == "diss" ? unfolding::UnfoldOptions::diss() : unfolding::UnfoldOptions{});
  if (auto e = a.options.validate()) throw Error("unfold plan", *e);
  std::optional<unfolding::HeightMaskStats> stats;
  const unfolding::HeightImage image = read_input(a, stats);
  unfolding::PlanResult plan = a.phase == 1 ? unfolding::plan_phase1(image, a.direction, a.options)
                                            : unfolding::plan_next(image, a.seed, a.options);
  if (a.phase == 1 && !a.overlay.empty()) plan.analysis = unfolding::analyse_folds(image, a.options);  // shown too
  const nlohmann::json j = plan_json(a, image, plan, stats);
  if (!a.overlay.empty()) core::write_image(a.overlay, unfolding::draw_plan_overlay(image, plan));
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

// The planner's thresholds and pull parameters, over --preset's.
void add_planner_options(CLI::App* sub, UnfoldPlanArgs& a) {
  using unfolding::UnfoldOptions;
  auto& e = a.edits;
  add_preset_option(sub, a.preset,
                    "the flap planner, the best measured: a flap's free corner put down across its fold line; diss: "
                    "[Diss]'s six steps");
  e.value<std::string>(sub, "--planner",
                       [](UnfoldOptions& o, const std::string& v) {
                         o.planner = v == "flap" ? unfolding::Planner::kFlap : unfolding::Planner::kDiss;
                       },
                       "the --phase 2 planner: flap (default) or diss ([Diss §4.3])")
      ->check(CLI::IsMember({"flap", "diss"}));
  e.value<double>(sub, "--peak-fraction", [](UnfoldOptions& o, double v) { o.peak_fraction = v; },
                  "P_R threshold, fraction of max height [Diss Eq. 4.1] (default 0.9)")
      ->check(CLI::Range(0.0, 1.0));
  e.value<double>(sub, "--th", [](UnfoldOptions& o, double v) { o.discontinuity_th_m = v; },
                  "th of B_3x3 / B_5x5 [m] [Diss Eq. 4.2] (default 0.005)")
      ->check(in_range(0, 1, true));
  e.value<double>(sub, "--mu", [](UnfoldOptions& o, double v) { o.pc_flat_mu_m = v; },
                  "mu of PC_flat [m] [Diss Eq. 4.4] (default 0.008)")
      ->check(in_range(0, 1, true));
  e.value<double>(sub, "--fold-layer-ratio", [](UnfoldOptions& o, double v) { o.fold_layer_ratio = v; },
                  "flap planner: the second layer rises above min(mu, this x the single layer's height); 0 = mu\n"
                  "alone (default 1.5; beyond [Diss])")
      ->check(in_range(0, 10));
  e.value<double>(sub, "--smooth", [](UnfoldOptions& o, double v) { o.height_smoothing_sigma_px = v; },
                  "Gaussian smoothing of E before steps 1 and 3 [px] (default 0 = none, as [Diss])")
      ->check(in_range(0, 50));
  e.value<std::string>(sub, "--rule",
                       [](UnfoldOptions& o, const std::string& v) {
                         o.direction_rule = v == "ridge" ? unfolding::DirectionRule::kCandidatesOnPeakRidge
                                                         : unfolding::DirectionRule::kAllCornersOnPeakSurface;
                       },
                       "step-six direction rule: all-corners ([Diss App. A.4]: away iff every corner is on the peak's\n"
                       "surface) or ridge (away iff every corner of C_C is on the peak ridge) (default all-corners)")
      ->check(CLI::IsMember({"all-corners", "ridge"}));
  e.value<double>(sub, "--away-distance", [](UnfoldOptions& o, double v) { o.away_distance_m = v; },
                  "pull length away from the centroid [m] (default 0.05)")
      ->check(in_range(0, 10, true));
  e.value<double>(sub, "--toward-fraction", [](UnfoldOptions& o, double v) { o.toward_fraction = v; },
                  "pull toward the centroid: fraction of the grasp's distance to it (default 1 = onto it)")
      ->check(in_range(0, 10, true));
  e.value<double>(sub, "--lift", [](UnfoldOptions& o, double v) { o.lift_height_m = v; },
                  "lift height of the pull [m] (default 0.05)")
      ->check(in_range(0, 5));
}

}  // namespace

Command register_unfold(CLI::App& app) {
  auto args = std::make_shared<UnfoldPlanArgs>();
  CLI::App& group = group_command(app, "unfold");
  CLI::App* sub = group.add_subcommand(
      "plan",
      "Plan the next pull and print it as JSON. --phase 2 (default): the flap planner (a flap's free corner put\n"
      "down across its fold line; beyond [Diss]), or with --preset diss step six of [Diss ch. 4]; --phase 1: one\n"
      "of [Diss]'s eight phase-1 pulls. The JSON gives the planner, the\n"
      "grasp pixel and 3-D point (world frame: table z = 0, z up), direction (image angle, 0 = toward\n"
      "the image bottom, counter-clockwise), distance, and whether it goes toward the cloth's centroid.\n"
      "Input: a height PNG (docs/formats.md, \"Height images\") or a 16-bit depth PNG of an overhead\n"
      "camera, whose table plane is fitted and removed. The cloth mask of a depth PNG (default, beyond [Diss]):\n"
      "heights smoothed (sigma 3 px), the floor's residual shape removed, hysteresis thresholds at 2.5 and 5\n"
      "floor-noise sigmas (at least 1 and 1.5 mm), a 3 px opening, the largest region, its holes filled; a single\n"
      "layer 2 mm above a table at 1 m is kept. Corners come from the outer contour only. The flap's second layer\n"
      "is what rises above min(mu, 1.5 x the single layer's height); the flap is the largest such region that meets\n"
      "the outline along a straight fold line (a folded corner) or whose edge inside the cloth is straight (a\n"
      "folded band, a cuff: the fold line lies parallel to that hem). --preset diss: the 5 mm threshold mask and\n"
      "[Diss]'s planner. The JSON's \"mask\" says what the depth mask measured.");
  sub->add_option("--height", args->height, "height PNG: 16-bit, height above the table in 0.1 mm, 0 = table");
  sub->add_option("--depth", args->depth, "instead of --height: 16-bit depth PNG (units of camera.json's depth_scale)");
  sub->add_option("--camera", args->camera,
                  "camera.json: intrinsics of the view (with --height, a camera looking straight down from\n"
                  "--camera-height; default for --height: an orthographic top view of --pixel-size pixels;\n"
                  "default for --depth: Kinect 525 px)");
  sub->add_option("--camera-height", args->camera_height_m, "with --height and --camera: camera height above the table [m] (default 1.0)")
      ->check(in_range(0, 100, true));
  sub->add_option("--pixel-size", args->pixel_size_m, "with --height and no --camera: pixel size of the top view [m] (default 0.001)")
      ->check(in_range(0, 1, true));
  sub->add_option("--height-units", args->height_units, "height PNG units per metre (default 10000 = 0.1 mm)")->check(in_range(0, 1000000.0, true));
  sub->add_option("--overlay", args->overlay, "write a picture of the plan: peak ridge, corners on/off the peak's fold, discontinuities, the pull");
  sub->add_option("--phase", args->phase, "1 = phase-1 pull number --direction [Diss §4.2]; 2 = phase-2 pull [Diss §4.3] (default 2)")
      ->check(CLI::IsMember({1, 2}));
  sub->add_option("--direction", args->direction, "phase 1: which of the eight directions d = 45°·k, k = 0..7 (default 0)")
      ->check(CLI::Range(0, 7));
  add_seed_option(sub, args->seed, "seed of the phase-2 choice among the peak's corners (default 1)");
  add_planner_options(sub, *args);
  return {sub, [args]() -> int { return run_plan(*args); }};
}

}  // namespace clothsense::app
