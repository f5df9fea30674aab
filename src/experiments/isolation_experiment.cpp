// The extraction / isolation experiment [Diss §3.4, Fig. 3.20] on simulated piles (issue 5).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/experiments/isolation.hpp"
#include "clothsense/groundtruth/isolation_cell.hpp"
#include "clothsense/groundtruth/isolation_observer.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/statistics.hpp"
#include "clothsense/segmentation/foreground_regions.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/simulation/sim_robot.hpp"

namespace fs = std::filesystem;

namespace clothsense::experiments {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

using Clock = std::chrono::steady_clock;

using namespace groundtruth;  // the isolation cell: table, overhead rig, disparity range, ground-truth tests

simulation::SceneOptions scene_options(const IsolationPileOptions& o) {
  simulation::SceneOptions s;
  s.table = table();
  s.settle.max_time_s = o.settle_max_time_s;
  return s;
}

std::vector<simulation::Garment> pile_garments(std::uint64_t pile_seed, const IsolationPileOptions& o) {
  core::Rng rng(pile_seed);
  simulation::GarmentOptions go;
  go.rest_spacing_m = o.rest_spacing_m;
  go.texture_px_per_m = o.texture_px_per_m;
  go.size_scale = o.size_scale;
  const auto& cats = core::all_categories();
  std::vector<simulation::Garment> garments;
  for (int g = 0; g < o.garments; ++g) {
    const core::Category cat = cats[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(cats.size()) - 1))];
    garments.push_back(
        simulation::make_garment(cat, core::derive_seed(pile_seed, 10 + static_cast<std::uint64_t>(g)), go));
  }
  return garments;
}

/// The settled pile: from the cache when its files match, else simulated (and cached).
simulation::ClothWorld build_pile(std::uint64_t pile_seed, const IsolationPileOptions& o) {
  const std::vector<simulation::Garment> garments = pile_garments(pile_seed, o);
  const simulation::SceneOptions so = scene_options(o);
  std::ostringstream name;
  name << "pile_" << std::hex << pile_seed << std::dec << "_n" << o.garments << "_s"
       << std::lround(o.rest_spacing_m * 1000) << "_z" << std::lround(o.size_scale * 100);
  const fs::path dir = o.cache_dir.empty() ? fs::path() : fs::path(o.cache_dir) / name.str();
  std::vector<std::vector<Eigen::Vector3f>> positions;
  if (!dir.empty() && fs::exists(dir / "complete")) {
    for (std::size_t g = 0; g < garments.size(); ++g) {
      core::Mesh m = core::read_ply((dir / ("garment_" + std::to_string(g) + ".ply")).string());
      if (m.vertices.size() != garments[g].particle_count()) break;
      positions.push_back(std::move(m.vertices));
    }
  }
  if (positions.size() != garments.size()) {  // not cached (or not all of it): drop the pile and keep where it lies
    const simulation::Scene scene = simulation::pile_scene(garments, core::derive_seed(pile_seed, 1), so);
    positions.clear();
    for (int g = 0; g < scene.world.garment_count(); ++g) positions.push_back(scene.world.garment_positions(g));
    if (!dir.empty()) {
      core::ensure_directory(dir.string());
      for (std::size_t g = 0; g < positions.size(); ++g) {
        core::Mesh m;
        m.vertices = positions[g];  // binary float32 PLY: read back bit for bit
        core::write_ply((dir / ("garment_" + std::to_string(g) + ".ply")).string(), m);
      }
      core::write_text_file((dir / "complete").string(), "settled pile, one PLY of particle positions per garment\n");
    }
  }
  // A new world with every garment at rest at its positions, whether just dropped or read from the cache: the
  // dropped world's pair lists, schedule and history are not carried over, so both give the same bytes.
  simulation::ClothWorld world(so.cloth, so.table);
  for (std::size_t g = 0; g < garments.size(); ++g) world.add_garment(garments[g], positions[g]);
  return world;
}

/// Scores every step of the loop against the world: the shared ground-truth counts (IsolationObserver), and the
/// stereo, the grasp height and the Fig. 3.20 pictures of each analysis.
class GroundTruthObserver : public IsolationObserver {
 public:
  GroundTruthObserver(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                      const OverheadStereo& sensor, const isolation::PileAnalysisOptions& analysis, bool figures,
                      IsolationPileResult& out, std::uint64_t seed, std::vector<StereoEngineSetting> engines)
      : IsolationObserver(world),
        cams_(cams),
        sensor_(sensor),
        analysis_(analysis),
        figures_(figures),
        out_(out),
        rng_(seed),
        engines_(std::move(engines)) {
    out_.engine_valid_px.assign(engines_.size(), 0);
    out_.engine_bad_px.assign(engines_.size(), 0);
  }

  void on_analysis(const isolation::OverheadImages& images, const isolation::PileAnalysis& a) override {
    score_stereo(a);
    score_grasp_height(a);
    if (figures_) {
      pending_ = {images.left.clone(), segmentation::colorize_labels(a.segmentation.labels),
                  isolation::draw_pile_analysis(images.left, a)};
    }
  }

 protected:
  void on_lifted(const isolation::ExtractionRound&, const isolation::BobAttempt&,
                 const std::vector<int>& lifted) override {
    if (figures_ && !lifted.empty()) {
      side_ = cams_.capture_side_view(world(), lifted.front(), 1.5707963267948966, rng_).color;
    }
  }

  void on_scored(const isolation::ExtractionRound& round, const isolation::BobAttempt& at,
                 const std::vector<int>& lifted) override {
    if (at.extracted && !lifted.empty()) {
      out_.attempts_per_item.push_back(static_cast<int>(round.attempts.size()));
      if (figures_ && pending_.size() == 3) {
        std::vector<cv::Mat> col = pending_;
        col.push_back(side_.empty() ? cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)) : side_);
        out_.figure_columns.push_back(col);
      }
    }
    side_ = cv::Mat();
  }

 private:
  // Stereo against the true disparity, on true foreground (garment pixels) inside the searched area: the skill's
  // own, and each compared engine's on the same pair and pixels.
  void score_stereo(const isolation::PileAnalysis& a) {
    const simulation::StereoPair& truth = sensor_.last();
    out_.fg_px += count_foreground(truth);
    count_disparities(truth, a.disparity, out_.fg_valid_px, out_.fg_bad_px);
    for (std::size_t e = 0; e < engines_.size(); ++e)
      count_disparities(truth, stereo::match_blocks(truth.left, truth.right, engines_[e].options),
                        out_.engine_valid_px[e], out_.engine_bad_px[e]);
  }
  template <class Visit>
  void visit_foreground(const simulation::StereoPair& truth, const Visit& visit) const {
    const int half = analysis_.stereo.block_size / 2, x0 = kMinDisparity + kNumDisparities - 1 + half;
    for (int y = half; y < truth.mask.rows - half; ++y)
      for (int x = x0; x < truth.mask.cols - half; ++x) {
        const int id = truth.mask.at<uchar>(y, x);
        if (id >= simulation::kMaskFirstGarment && id <= simulation::kMaskLastGarment) visit(x, y);
      }
  }
  long long count_foreground(const simulation::StereoPair& truth) const {
    long long n = 0;
    visit_foreground(truth, [&](int, int) { ++n; });
    return n;
  }
  // Kept disparities on the foreground, and those more than 1 px from the truth.
  void count_disparities(const simulation::StereoPair& truth, const stereo::DisparityMap& d, long long& valid,
                         long long& bad) const {
    visit_foreground(truth, [&](int x, int y) {
      if (!d.valid.at<uchar>(y, x)) return;
      ++valid;
      if (std::abs(d.disparity_px.at<float>(y, x) - truth.disparity_px.at<float>(y, x)) > 1.0f) ++bad;
    });
  }
  // Estimated height of the grasp point against the true surface there (true disparity -> depth -> world z).
  void score_grasp_height(const isolation::PileAnalysis& a) {
    if (!a.grasp || !a.grasp->point_world_m) return;
    const simulation::StereoPair& truth = sensor_.last();
    const float d = truth.disparity_px.at<float>(a.grasp->pixel);
    if (d <= 0) return;
    const auto& c = sensor_.calibration();
    const double z = c.depth_from_disparity(d);
    const Eigen::Vector3d p = *c.T_world_camera * c.camera.back_project(a.grasp->pixel.x, a.grasp->pixel.y, z);
    out_.grasp_height_error_m.push_back(a.grasp->point_world_m->z() - p.z());
  }

  const simulation::WorldCameras& cams_;
  const OverheadStereo& sensor_;
  isolation::PileAnalysisOptions analysis_;
  bool figures_;
  IsolationPileResult& out_;
  core::Rng rng_;
  std::vector<StereoEngineSetting> engines_;
  std::vector<cv::Mat> pending_;
  cv::Mat side_;
};

}  // namespace

std::vector<StereoEngineSetting> stereo_engine_settings(const stereo::BlockMatchingOptions& base) {
  using stereo::StereoEngine;
  // A setting: base's window, range, gain matching and check, with the engine and filters of `filters`.
  auto setting = [&](std::string key, std::string label, const stereo::BlockMatchingOptions& filters) {
    StereoEngineSetting s{std::move(key), std::move(label), base};
    s.options.engine = filters.engine;
    s.options.min_texture = filters.min_texture;
    s.options.uniqueness_ratio = filters.uniqueness_ratio;
    s.options.speckle_window_px = filters.speckle_window_px;
    s.options.speckle_range_px = filters.speckle_range_px;
    s.options.prefilter = filters.prefilter;
    s.options.prefilter_size = filters.prefilter_size;
    s.options.prefilter_cap = filters.prefilter_cap;
    s.options.bm_texture_threshold = filters.bm_texture_threshold;
    return s;
  };
  auto filters = [](StereoEngine engine, double min_texture, int uniqueness, int speckle_window) {
    stereo::BlockMatchingOptions f;
    f.engine = engine;
    f.min_texture = min_texture;
    f.uniqueness_ratio = uniqueness;
    f.speckle_window_px = speckle_window;
    return f;
  };
  const stereo::BlockMatchingOptions preset = isolation::PileAnalysisOptions::diss().stereo;
  const stereo::BlockMatchingOptions ours = isolation::PileAnalysisOptions{}.stereo;
  return {setting("sad", "SAD as written in [Diss §3.2.2] (the reference)", filters(StereoEngine::sad, 0, 0, 0)),
          setting("sad_texture", "SAD + texture threshold 4", filters(StereoEngine::sad, 4, 0, 0)),
          setting("bm", "OpenCV StereoBM, no filters (the diss preset's)", preset),
          setting("bm_filtered",
                  "OpenCV StereoBM + uniqueness " + std::to_string(ours.uniqueness_ratio) + " % + speckles < " +
                      std::to_string(ours.speckle_window_px) + " px (the defaults')",
                  ours),
          setting("sgbm", "OpenCV StereoSGBM, no filters", filters(StereoEngine::sgbm, 0, 0, 0)),
          setting("sgbm_filtered", "OpenCV StereoSGBM + uniqueness 10 % + speckles < 100 px",
                  filters(StereoEngine::sgbm, 0, 10, 100))};
}

IsolationPileOptions isolation_pile_defaults(bool quick) {
  IsolationPileOptions o;
  o.extraction = isolation::ExtractionOptions::diss();
  o.garments = 3;
  o.rest_spacing_m = quick ? 0.03 : 0.02;
  o.texture_px_per_m = quick ? 300.0 : 500.0;
  o.settle_max_time_s = quick ? 2.0 : 4.0;
  const simulation::Table cell_table = table();
  o.extraction.aside_point_m = Eigen::Vector3d(cell_table.x_max + 0.4, 0.0, 0.5);  // over the floor, out of view
  o.extraction.lift_height_m = 0.5;
  return o;
}

IsolationPileResult run_isolation_pile(std::uint64_t pile_seed, const IsolationPileOptions& o) {
  if (o.garments < 1) throw Error("isolation experiment", "a pile needs at least one garment");
  if (auto bad = o.extraction.validate()) throw Error("isolation experiment options", *bad);
  IsolationPileResult r;
  const auto t0 = Clock::now();
  simulation::ClothWorld world = build_pile(pile_seed, o);
  r.simulate_s = seconds_since(t0);
  r.items = world.garment_count();

  const simulation::WorldCameras cams(camera_options());
  simulation::SimRobotOptions ro;
  ro.speed_m_s = o.robot_speed_m_s;
  ro.settle.max_time_s = o.settle_max_time_s;
  // The jaws span about one particle cell: a gripper closed on the cloth between particles still catches it.
  ro.grasp_radius_m = std::max(0.02, 0.8 * o.rest_spacing_m);
  ro.home_m = Eigen::Vector3d(0.0, world.table().y_max + 0.5, 1.0);  // beside the table, out of the overhead view
  simulation::SimRobot robot(world, ro);
  OverheadStereo sensor(world, cams, core::derive_seed(pile_seed, 2));
  stereo::BlockMatchingOptions skill_stereo = o.extraction.analysis.stereo;  // with the rig's search range
  skill_stereo.min_disparity = kMinDisparity;
  skill_stereo.num_disparities = kNumDisparities;
  GroundTruthObserver observer(
      world, cams, sensor, o.extraction.analysis, o.keep_figures, r, core::derive_seed(pile_seed, 3),
      o.score_stereo_engines ? stereo_engine_settings(skill_stereo) : std::vector<StereoEngineSetting>());

  const auto t1 = Clock::now();
  const isolation::ExtractionResult er = isolation::clear_pile(robot, sensor, o.extraction, &observer);
  r.skill_s = seconds_since(t1);
  r.stop_reason = er.stop_reason;
  r.rounds = static_cast<int>(er.rounds.size());
  r.loop_rounds = er.rounds;
  r.attempts = observer.counts().attempts;
  r.multi_picks = observer.counts().multi_picks;
  r.false_success = observer.counts().false_success;
  r.missed = observer.counts().missed;
  for (int g = 0; g < world.garment_count(); ++g) {
    if (on_table(world, g))
      ++r.left_on_table;
    else
      ++r.extracted;
  }
  r.cleared = r.left_on_table == 0;
  return r;
}

namespace {

/// The [Diss Fig. 3.20] picture: one column per extracted item, rows = overhead image, segmentation, top region with
/// grasp point, side view of the lifted item.
cv::Mat figure_3_20(const std::vector<std::vector<cv::Mat>>& columns) {
  static const char* kRows[] = {"overhead", "segments", "top + grasp", "side view"};
  std::vector<cv::Mat> rows;
  for (int r = 0; r < 4; ++r) {
    std::vector<cv::Mat> images;
    std::vector<std::string> captions;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      images.push_back(columns[c][static_cast<std::size_t>(r)]);
      captions.push_back(std::string(kRows[r]) + " " + std::to_string(c + 1));
    }
    rows.push_back(image_strip(images, captions, 180));
  }
  int w = 0;
  for (const auto& m : rows) w = std::max(w, m.cols);
  for (auto& m : rows)
    if (m.cols < w) cv::copyMakeBorder(m, m, 0, 0, 0, w - m.cols, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
  cv::Mat out;
  cv::vconcat(rows, out);
  return out;
}

}  // namespace

namespace {

/// Totals of one variant over the piles.
struct Totals {
  int piles = 0, items = 0, extracted = 0, cleared = 0, multi = 0, false_success = 0, missed = 0, att_max = 0;
  long long fg = 0, fg_valid = 0, fg_bad = 0;
  std::vector<long long> engine_valid, engine_bad;  // per stereo_engine_settings(), where they were scored
  std::vector<int> attempts;
  std::vector<double> height_error;
  double att_mean() const {
    return attempts.empty() ? std::nan("") : std::accumulate(attempts.begin(), attempts.end(), 0.0) / attempts.size();
  }
  double bad_rate() const { return fg_valid > 0 ? double(fg_bad) / fg_valid : std::nan(""); }
  double density() const { return fg > 0 ? double(fg_valid) / fg : std::nan(""); }
  double height_error_mean(bool absolute) const {
    if (height_error.empty()) return std::nan("");
    double sum = 0;
    for (double e : height_error) sum += absolute ? std::abs(e) : e;
    return sum / height_error.size();
  }
  void add(const IsolationPileResult& r) {
    ++piles;
    items += r.items;
    extracted += r.extracted;
    cleared += r.cleared;
    multi += r.multi_picks;
    false_success += r.false_success;
    missed += r.missed;
    fg += r.fg_px;
    fg_valid += r.fg_valid_px;
    fg_bad += r.fg_bad_px;
    engine_valid.resize(std::max(engine_valid.size(), r.engine_valid_px.size()), 0);
    engine_bad.resize(engine_valid.size(), 0);
    for (std::size_t e = 0; e < r.engine_valid_px.size(); ++e) {
      engine_valid[e] += r.engine_valid_px[e];
      engine_bad[e] += r.engine_bad_px[e];
    }
    attempts.insert(attempts.end(), r.attempts_per_item.begin(), r.attempts_per_item.end());
    for (int a : r.attempts_per_item) att_max = std::max(att_max, a);
    height_error.insert(height_error.end(), r.grasp_height_error_m.begin(), r.grasp_height_error_m.end());
  }
  // Beyond [Diss]: Wilson 95% interval of the share of piles cleared (piles are independent: one seed each).
  nlohmann::json cleared_interval() const {
    if (piles <= 0) return nullptr;
    const Interval i = wilson_interval(cleared, piles);
    return {i.low, i.high};
  }
  nlohmann::json json() const {
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    return {{"piles", piles},
            {"items", items},
            {"extracted", extracted},
            {"cleared_fraction", piles > 0 ? double(cleared) / piles : 0.0},
            {"piles_cleared", cleared},
            {"piles_cleared_interval_95", cleared_interval()},
            {"attempts_mean", num(att_mean())},
            {"attempts_max", att_max},
            {"multi_picks", multi},
            {"false_success", false_success},
            {"missed_extractions", missed},
            {"stereo_bad_pixel_rate", num(bad_rate())},
            {"stereo_density", num(density())},
            {"grasp_height_error_mean_m", num(height_error_mean(false))},
            {"grasp_height_error_abs_mean_m", num(height_error_mean(true))}};
  }
};

struct Variant {
  std::string key, label;
  isolation::ExtractionOptions extraction;
};

/// [Diss]'s method as published (PileAnalysisOptions::diss()), and our defaults beside it on the same piles: thin
/// strips of blended colour that the segmentation leaves along edges are not ranked (min_clearance_px), and
/// StereoBM's uniqueness and speckle filters drop the disparities of textureless windows. `base` gives the arm's
/// settings.
std::vector<Variant> variants_of(const isolation::ExtractionOptions& base) {
  std::vector<Variant> variants = {{"diss", "[Diss] method", base},
                                   {"guarded", "+ clearance guard + stereo filters", base}};
  variants[0].extraction.analysis = isolation::PileAnalysisOptions::diss();
  variants[1].extraction.analysis = isolation::PileAnalysisOptions{};
  return variants;
}

/// "min_clearance_px 3, stereo bm, uniqueness 15 %, speckle window 100 px, min_texture 0": the settings the
/// variants differ in.
std::string guard_settings(const isolation::PileAnalysisOptions& a) {
  std::ostringstream s;
  s << "min_clearance_px " << a.min_clearance_px << ", stereo " << stereo::engine_name(a.stereo.engine)
    << ", uniqueness " << a.stereo.uniqueness_ratio << " %, speckle window " << a.stereo.speckle_window_px
    << " px, min_texture " << a.stereo.min_texture;
  return s.str();
}

nlohmann::json engine_keys(const stereo::BlockMatchingOptions& base) {
  nlohmann::json keys = nlohmann::json::array();
  for (const StereoEngineSetting& e : stereo_engine_settings(base)) keys.push_back(e.key);
  return keys;
}

nlohmann::json config_json(const IsolationPileOptions& base, const std::vector<Variant>& variants, int piles,
                           bool quick) {
  const isolation::ExtractionOptions& ex = base.extraction;
  return {{"piles", piles},
          {"garments_per_pile", quick ? "3" : "5-8"},
          {"garment_size_scale", base.size_scale},
          {"rest_spacing_m", base.rest_spacing_m},
          {"robot_speed_m_s", base.robot_speed_m_s},
          {"overhead", "stereo pair 640x480, fx 525 px, baseline 0.2 m, 1.3 m above the table"},
          {"disparity_search_px", {kMinDisparity, kMinDisparity + kNumDisparities - 1}},
          {"segmentation_k_at_320x240", ex.analysis.segmentation.k_reference},
          {"segmentation_width_px", ex.analysis.segmentation.max_processing_width},
          {"sad_block_px", ex.analysis.stereo.block_size},
          {"stereo_engine", stereo::engine_name(ex.analysis.stereo.engine)},
          {"stereo_engines_compared", engine_keys(ex.analysis.stereo)},
          {"left_right_max_diff_px", ex.analysis.stereo.left_right_max_diff},
          {"min_region_fraction", ex.analysis.min_region_fraction},
          {"stop_region_fraction", ex.stop_region_fraction},
          {"first_reach_above_m", ex.first_reach_above_m},
          {"reach_step_m", ex.reach_step_m},
          {"min_height_m", ex.min_height_m},
          {"difference_pixel_threshold", ex.difference.pixel_threshold},
          {"difference_changed_fraction", ex.difference.changed_fraction},
          {"max_failed_rounds", ex.max_failed_rounds},
          {"variants",
           {{"diss", guard_settings(variants[0].extraction.analysis) + " ([Diss])"},
            {"guarded", guard_settings(variants[1].extraction.analysis) + " grey levels"}}}};
}

/// Every pile cleared by every variant: totals per variant, one table row per (pile, variant), the Fig. 3.20 columns.
struct PileRuns {
  std::vector<Totals> totals;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<cv::Mat>> figure_columns;
  double sim_s = 0, skill_s = 0;
};

/// The seed of pile p: derive_seed(seed, 500 + p).
std::uint64_t pile_seed_of(std::uint64_t seed, int p) {
  return core::derive_seed(seed, 500 + static_cast<std::uint64_t>(p));
}

// ---------------------------------------------------------------------------------------------- pile results cache
// A cleared pile's numbers (and for the figure pile its Fig. 3.20 pictures) are kept in DIR/data, so that an
// interrupted run continues where it was and a sharded run (--shard i/n) hands its piles on to the merged one.
// The loop's own record of rounds (IsolationPileResult::loop_rounds) is not kept: the report does not use it.
struct PileCache {
  std::string dir;      // "" = no cache
  nlohmann::json config;  // the settings every result depends on (config_json without the pile count)
};

fs::path pile_result_file(const PileCache& c, int p, const std::string& variant) {
  return fs::path(c.dir) / ("pile_" + std::to_string(p) + "_" + variant + ".json");
}
fs::path pile_picture_file(const PileCache& c, int p, const std::string& variant, std::size_t col, std::size_t row) {
  return fs::path(c.dir) /
         ("pile_" + std::to_string(p) + "_" + variant + "_c" + std::to_string(col) + "_r" + std::to_string(row) + ".png");
}

nlohmann::json result_json(const IsolationPileResult& r) {
  return {{"items", r.items}, {"extracted", r.extracted}, {"left_on_table", r.left_on_table}, {"cleared", r.cleared},
          {"stop_reason", r.stop_reason}, {"rounds", r.rounds}, {"attempts", r.attempts},
          {"attempts_per_item", r.attempts_per_item}, {"multi_picks", r.multi_picks},
          {"false_success", r.false_success}, {"missed", r.missed}, {"grasp_height_error_m", r.grasp_height_error_m},
          {"fg_px", r.fg_px}, {"fg_valid_px", r.fg_valid_px}, {"fg_bad_px", r.fg_bad_px},
          {"engine_valid_px", r.engine_valid_px}, {"engine_bad_px", r.engine_bad_px},
          {"figure_columns", r.figure_columns.size()},
          {"figure_rows", r.figure_columns.empty() ? 0 : r.figure_columns[0].size()}};
}

IsolationPileResult result_from_json(const nlohmann::json& j) {
  IsolationPileResult r;
  r.items = j.at("items"), r.extracted = j.at("extracted"), r.left_on_table = j.at("left_on_table");
  r.cleared = j.at("cleared"), r.stop_reason = j.at("stop_reason"), r.rounds = j.at("rounds");
  r.attempts = j.at("attempts");
  r.attempts_per_item = j.at("attempts_per_item").get<std::vector<int>>();
  r.multi_picks = j.at("multi_picks"), r.false_success = j.at("false_success"), r.missed = j.at("missed");
  r.grasp_height_error_m = j.at("grasp_height_error_m").get<std::vector<double>>();
  r.fg_px = j.at("fg_px"), r.fg_valid_px = j.at("fg_valid_px"), r.fg_bad_px = j.at("fg_bad_px");
  r.engine_valid_px = j.at("engine_valid_px").get<std::vector<long long>>();
  r.engine_bad_px = j.at("engine_bad_px").get<std::vector<long long>>();
  return r;
}

// The cached result of pile p and a variant, when its entry is there, parses and was made with these settings and
// seed (an entry that does not is recomputed).
std::optional<IsolationPileResult> load_pile_result(const PileCache& c, int p, const std::string& variant,
                                                    std::uint64_t seed) {
  if (c.dir.empty() || !fs::exists(pile_result_file(c, p, variant))) return std::nullopt;
  const nlohmann::json j =
      nlohmann::json::parse(core::read_text_file(pile_result_file(c, p, variant).string()), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("seed", std::uint64_t{0}) != seed ||
      j.value("config", nlohmann::json()) != c.config)
    return std::nullopt;
  try {
    IsolationPileResult r = result_from_json(j);
    const std::size_t cols = j.at("figure_columns"), rows = j.at("figure_rows");
    for (std::size_t k = 0; k < cols; ++k) {
      r.figure_columns.emplace_back();
      for (std::size_t i = 0; i < rows; ++i)
        r.figure_columns.back().push_back(
            core::read_image_file(pile_picture_file(c, p, variant, k, i).string(), cv::IMREAD_COLOR));
    }
    return r;
  } catch (const std::exception&) {  // a missing field or picture: the pile is cleared again
    return std::nullopt;
  }
}

void save_pile_result(const PileCache& c, int p, const std::string& variant, std::uint64_t seed,
                      const IsolationPileResult& r) {
  if (c.dir.empty()) return;
  core::ensure_directory(c.dir);
  for (std::size_t k = 0; k < r.figure_columns.size(); ++k)
    for (std::size_t i = 0; i < r.figure_columns[k].size(); ++i)
      core::write_image(pile_picture_file(c, p, variant, k, i).string(), r.figure_columns[k][i]);
  nlohmann::json j = result_json(r);
  j["seed"] = seed;
  j["config"] = c.config;
  core::write_text_file(pile_result_file(c, p, variant).string(), j.dump() + "\n");  // last: marks it complete
}

/// Pile p cleared by every variant, each result from the cache when it is there.
std::vector<IsolationPileResult> pile_results(const ExperimentContext& ctx, const IsolationPileOptions& base,
                                              const std::vector<Variant>& variants, const PileCache& cache, int p) {
  const std::uint64_t pile_seed = pile_seed_of(ctx.seed, p);
  std::vector<IsolationPileResult> out;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (auto cached = load_pile_result(cache, p, variants[v].key, pile_seed)) {
      out.push_back(std::move(*cached));
      continue;
    }
    IsolationPileOptions o = base;
    o.extraction = variants[v].extraction;
    if (!ctx.quick) o.garments = core::Rng(pile_seed ^ 0x51).uniform_int(5, 8);
    o.keep_figures = p == 0 && v == 0;
    o.score_stereo_engines = v == 0;  // the engines on the frames of [Diss]'s loop
    out.push_back(run_isolation_pile(pile_seed, o));
    save_pile_result(cache, p, variants[v].key, pile_seed, out.back());
  }
  return out;
}

/// Every pile (a sharded run: its share only, and then nothing is returned).
PileRuns clear_piles(const ExperimentContext& ctx, const IsolationPileOptions& base,
                     const std::vector<Variant>& variants, const PileCache& cache, int piles) {
  PileRuns out;
  out.totals.resize(variants.size());
  // Piles in parallel (a pile's variants one after the other: they share its cached drop); combined in pile order.
  std::vector<std::vector<IsolationPileResult>> results(static_cast<std::size_t>(piles));
  core::report(ctx.progress, "isolation: clearing piles", 0, static_cast<std::size_t>(piles));
  core::parallel_for(
      ctx.pool, static_cast<std::size_t>(piles),
      [&](std::size_t p) {
        if (ctx.mine(p)) results[p] = pile_results(ctx, base, variants, cache, static_cast<int>(p));
      },
      [&](std::size_t done) { core::report(ctx.progress, "isolation: clearing piles", done, static_cast<std::size_t>(piles)); });
  if (ctx.sharded()) return out;
  for (int p = 0; p < piles; ++p)
    for (std::size_t v = 0; v < variants.size(); ++v) {
      IsolationPileResult& r = results[static_cast<std::size_t>(p)][v];
      out.sim_s += r.simulate_s;
      out.skill_s += r.skill_s;
      out.totals[v].add(r);
      const int sum_att = std::accumulate(r.attempts_per_item.begin(), r.attempts_per_item.end(), 0);
      out.rows.push_back(
          {std::to_string(p + 1), variants[v].label, std::to_string(r.items), std::to_string(r.extracted),
           r.cleared ? "yes" : "no", std::to_string(r.rounds), std::to_string(r.attempts),
           r.attempts_per_item.empty() ? "n/a" : fixed(double(sum_att) / r.attempts_per_item.size(), 2),
           std::to_string(r.multi_picks), std::to_string(r.false_success), std::to_string(r.missed), r.stop_reason});
      if (p == 0 && v == 0) out.figure_columns = std::move(r.figure_columns);
    }
  return out;
}

std::vector<std::vector<std::string>> summary_rows(const std::vector<Totals>& totals) {
  std::vector<std::vector<std::string>> summary;
  auto row = [&](const std::string& what, const std::string& diss, auto cell) {
    std::vector<std::string> r = {what, diss};
    for (const Totals& t : totals) r.push_back(cell(t));
    summary.push_back(r);
  };
  row("piles cleared", "all (\"successfully removed all items from the pile one at a time\")", [](const Totals& t) {
    // Beyond [Diss]: Wilson 95% interval (piles are independent by construction: one seed each).
    const Interval i = wilson_interval(t.cleared, std::max(1, t.piles));
    return std::to_string(t.cleared) + " / " + std::to_string(t.piles) + " (95%: " + fixed(100 * i.low, 0) + "–" +
           fixed(100 * i.high, 0) + "%)";
  });
  row("items extracted", "all",
      [](const Totals& t) { return std::to_string(t.extracted) + " / " + std::to_string(t.items); });
  row("bobbing attempts per extracted item", "\"for the most part, no more than two\"",
      [](const Totals& t) { return "mean " + fixed(t.att_mean(), 2) + ", max " + std::to_string(t.att_max); });
  row("grasps lifting more than one item", "not reported", [](const Totals& t) { return std::to_string(t.multi); });
  row("false successes (differencing yes, nothing out)", "not reported",
      [](const Totals& t) { return std::to_string(t.false_success); });
  row("missed extractions (item out, differencing no)", "not reported",
      [](const Totals& t) { return std::to_string(t.missed); });
  row("stereo: bad pixels (> 1 px) on foreground", "not reported",
      [](const Totals& t) { return percent(t.bad_rate()); });
  row("stereo: density on foreground", "not reported", [](const Totals& t) { return percent(t.density()); });
  row("grasp-point height, estimated − true: mean; mean absolute", "not reported", [](const Totals& t) {
    return fixed(t.height_error_mean(false) * 100, 1) + " cm; " + fixed(t.height_error_mean(true) * 100, 1) + " cm";
  });
  return summary;
}

/// Beyond [Diss] (issue 18): compared matcher e's bad-pixel rate and density on the pairs [Diss]'s loop analysed
/// (NaN where there is nothing to divide by).
std::pair<double, double> engine_rates(const Totals& t, std::size_t e) {
  const double nan = std::nan("");
  return {t.engine_valid[e] > 0 ? double(t.engine_bad[e]) / t.engine_valid[e] : nan,
          t.fg > 0 ? double(t.engine_valid[e]) / t.fg : nan};
}

nlohmann::json stereo_engines_json(const Totals& t, const std::vector<StereoEngineSetting>& settings) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t e = 0; e < settings.size() && e < t.engine_valid.size(); ++e) {
    const auto [bad, density] = engine_rates(t, e);
    j[settings[e].key] = {{"label", settings[e].label}, {"stereo_bad_pixel_rate", num(bad)}, {"stereo_density", num(density)}};
  }
  return j;
}

std::string stereo_engines_markdown(const Totals& t, const std::vector<StereoEngineSetting>& settings) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t e = 0; e < settings.size() && e < t.engine_valid.size(); ++e) {
    const auto [bad, density] = engine_rates(t, e);
    rows.push_back({settings[e].label, percent(bad), percent(density)});  // NaN: "n/a"
  }
  if (rows.empty()) return std::string();
  return "\n## Stereo matchers on the same pairs (beyond [Diss])\n\nEvery overhead pair [Diss]'s loop analysed, matched "
         "again by each matcher with the same window, search range, gain matching and left-right check, and scored on "
         "the true garment pixels: bad pixels are kept disparities more than 1 px from the truth, density the share of "
         "garment pixels that kept one. The skill itself uses StereoBM: unfiltered in [Diss]'s method (row bm), filtered in "
         "the defaults (row bm_filtered).\n\n" +
         markdown_table({"matcher", "bad pixels (> 1 px)", "density"}, rows);
}

std::string markdown_text(const IsolationPileOptions& base, const std::vector<Variant>& variants, const PileRuns& runs,
                          int piles, bool quick) {
  const std::vector<Totals>& totals = runs.totals;
  std::ostringstream md;
  md << "# Isolation: taking a pile apart one item at a time ([Diss] §3.2, §3.4, Fig. 3.20)\n\n"
     << (quick ? "Quick run (smoke test): " + std::to_string(piles) +
                     " piles of 3 coarse garments, not the [Diss] protocol.\n\n"
         : piles == 20
             ? std::string("Full run: 20 simulated piles of 5–8 garments.\n\n")
             : "**Reduced run**: " + std::to_string(piles) + " simulated piles of 5–8 garments (protocol: 20).\n\n")
     << "Each pile is dropped garment by garment onto the table of the simulated cell and cleared by the skill of "
        "[Diss] "
        "§3.2 (graph-based segmentation, 11x11 SAD stereo on OpenCV's StereoBM with gain matching and a left-right "
        "check, the foreground "
        "region of largest mean disparity, its innermost point as grasp point, bobbing with frame differencing) "
        "driving the simulator's SimRobot through core::Robot. Ground truth comes from the world: a garment counts as "
        "extracted when it is no longer over the table, as lifted when the arm carried it beyond the table edge. "
        "Garments are scaled to "
     << fixed(base.size_scale, 1)
     << " of adult size so that a pile fits the overhead view "
        "(an item that runs off the image is background by [Diss]'s definition of foreground). The second variant "
        "(beyond [Diss]: clothsense's defaults) leaves thin segments (innermost pixel < "
     << variants[1].extraction.analysis.min_clearance_px
     << " px from the boundary) out of the ranking and filters the stereo (textureless cloth matches anywhere): "
        "StereoBM's uniqueness test ("
     << variants[1].extraction.analysis.stereo.uniqueness_ratio << " %) and speckle filter (regions < "
     << variants[1].extraction.analysis.stereo.speckle_window_px << " px).\n\n";
  std::vector<std::string> header = {"", "[Diss] §3.4"};
  for (const Variant& v : variants) header.push_back("clothsense, " + v.label);
  md << markdown_table(header, summary_rows(totals)) << "\n"
     << markdown_table({"pile", "variant", "items", "extracted", "cleared", "rounds", "attempts", "attempts / item",
                        "multi picks", "false successes", "missed", "loop stopped"},
                       runs.rows);
  if (totals.size() == 2) {
    const Totals &d = totals[0], &g = totals[1];
    md << "\nWhere [Diss]'s method struggles in this world: a textureless patch of cloth matches anywhere and about "
          "half "
          "of those guesses survive the left-right check, so a plain region can get a mean disparity well above its "
          "true height; it then wins the top-item ranking and bobbing has to work down from too high (up to "
       << d.att_max
       << " attempts for one item). The segmentation also leaves strips of blended colour one or two pixels "
          "wide along edges that can win the ranking and put the grasp point on an item's rim. Filtering the stereo "
          "and dropping thin segments costs stereo density ("
       << percent(d.density()) << " → " << percent(g.density())
       << " of the foreground) but the grasp-point height error "
          "falls from "
       << fixed(d.height_error_mean(true) * 100, 1) << " to " << fixed(g.height_error_mean(true) * 100, 1)
       << " cm (mean absolute) and the attempts per item from " << fixed(d.att_mean(), 2) << " to "
       << fixed(g.att_mean(), 2) << " (max " << g.att_max
       << "). Bobbing is what makes [Diss]'s rough estimate good enough: with it " << d.extracted << " of " << d.items
       << " items came out"
       << (d.extracted == d.items ? ", all of them, as [Diss] reports.\n" : " ([Diss] reports all).\n");
  }
  md << stereo_engines_markdown(totals.front(), stereo_engine_settings(base.extraction.analysis.stereo));
  return md.str();
}

void write_figures(Report& report, const std::vector<Variant>& variants, const PileRuns& runs) {
  const std::vector<Totals>& totals = runs.totals;
  if (!runs.figure_columns.empty())
    report.add_figure(
        "isolation_fig3_20.png", figure_3_20(runs.figure_columns),
        "[Diss Fig. 3.20] for pile 1 ([Diss] method), one column per extracted item (time flows left to right): "
        "the left overhead image, its graph-based segmentation, the top region with its grasp point (red "
        "dot), and the side camera's view of the lifted item.");
  BarChart chart;
  chart.title = "Bobbing attempts per extracted item";
  chart.y_label = "items";
  int att_max = 1;
  for (const Totals& t : totals) att_max = std::max(att_max, t.att_max);
  for (int a = 1; a <= att_max; ++a) chart.groups.push_back(std::to_string(a));
  for (std::size_t v = 0; v < variants.size(); ++v) {
    chart.series.push_back(variants[v].label);
    std::vector<double> counts;
    for (int a = 1; a <= att_max; ++a)
      counts.push_back(static_cast<double>(std::count(totals[v].attempts.begin(), totals[v].attempts.end(), a)));
    chart.values.push_back(counts);
  }
  report.add_figure("isolation_attempts.png", draw_bar_chart(chart),
                    "Number of bobbing attempts (x) the extracted items needed ([Diss] §3.2.4: \"for the most part, no "
                    "more than two\").");
}

}  // namespace

void run_isolation_experiment(const ExperimentContext& ctx, const IsolationExperimentOptions& options) {
  if (auto e = options.validate()) throw Error("experiment isolation", *e);
  // Set-up. Full: 20 piles of 5–8 garments; quick: 2 piles of 3.
  const int piles = options.piles.value_or(ctx.quick ? 2 : 20);
  Report report("isolation", run_info(ctx, options.to_json(), options.flags()));
  IsolationPileOptions base = isolation_pile_defaults(ctx.quick);
  base.cache_dir = data_dir(ctx, "isolation_piles");
  const std::vector<Variant> variants = variants_of(base.extraction);
  report.config = config_json(base, variants, piles, ctx.quick);
  PileCache cache{data_dir(ctx, "isolation_results"), report.config};
  cache.config.erase("piles");  // a run with more piles reuses the first ones
  // Run and score (a sharded run makes its piles' cache entries only; the unsharded run writes the report).
  const PileRuns runs = clear_piles(ctx, base, variants, cache, piles);
  if (ctx.sharded()) return;
  // Write.
  report.results = runs.totals[0].json();  // the keys: [Diss]'s method
  report.results["variants"] = nlohmann::json::object();
  for (std::size_t v = 0; v < variants.size(); ++v) report.results["variants"][variants[v].key] = runs.totals[v].json();
  report.results["stereo_engines"] = stereo_engines_json(runs.totals[0], stereo_engine_settings(base.extraction.analysis.stereo));
  report.add_timing("build_piles", runs.sim_s);
  report.add_timing("clear_piles", runs.skill_s);
  report.add_markdown(markdown_text(base, variants, runs, piles, ctx.quick));
  write_figures(report, variants, runs);
  report.write();
}

}  // namespace clothsense::experiments
