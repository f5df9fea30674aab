// clothsense track: the 3-D shape of a deforming garment through an RGB-D sequence [Diss ch. 5].
// One mesh PLY and one overlay PNG per frame, and a JSON log of every frame.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/staged_folder.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
using tracking::TrackerOptions;

struct TrackArgs {
  std::string input, out, skin_model = "builtin", preset = "default";
  OptionEdits<TrackerOptions> edits;  // over the preset's options
  tracking::MeshGeneratorOptions mesh;
  int max_frames = 0;
  bool no_overlays = false, write_masks = false, mask_files = false, quiet = false;
};

// The optical flow of --correspondences flow.
void add_flow_options(CLI::App* sub, TrackArgs& a) {
  auto& e = a.edits;
  e.value<double>(sub, "--flow-min-eigenvalue", [](TrackerOptions& o, double v) { o.flow.min_eigenvalue = v; },
                  "flow: Lucas-Kanade's minimum eigenvalue per window pixel; weaker texture is dropped (default 1e-3)")
      ->check(in_range(0, 1000));
  e.value<double>(sub, "--flow-fb-px", [](TrackerOptions& o, double v) { o.flow.max_forward_backward_px = v; },
                  "flow: largest forward-backward error kept [px] (default 1)")
      ->check(in_range(0, 1000, true));
  e.value<int>(sub, "--flow-window", [](TrackerOptions& o, int v) { o.flow.window_px = v; },
               "flow: Lucas-Kanade window side [px], odd (default 21)")
      ->check(CLI::Range(5, 101));
  e.value<double>(sub, "--flow-guess-px", [](TrackerOptions& o, double v) { o.flow.global_guess_px = v; },
                  "flow: when the garment mask moved more than this between frames [px], the flow starts from that "
                  "shift (motion beyond Lucas-Kanade's reach); 0 = never (default 20)")
      ->check(in_range(0, 10000));
}

// The options of the energy, the solver and the correspondences.
void add_model_options(CLI::App* sub, TrackArgs& a) {
  auto& e = a.edits;
  e.value<std::string>(sub, "--variant", [](TrackerOptions& o, const std::string& v) { o.variant = tracking::EnergyVariant::parse(v); },
                       "energy terms: S+D+C+B (default, [Diss]), S+D+C, S+D+B, S+D, S+C, ...");
  e.value<double>(sub, "--lambda-c", [](TrackerOptions& o, double v) { o.lambda_c = v; },
                  "weight of the correspondence term (default 1.3, [Diss §5.5])")
      ->check(in_range(0, 1000000.0));
  e.value<double>(sub, "--lambda-d", [](TrackerOptions& o, double v) { o.lambda_d = v; }, "weight of the depth term (default 0.6)")
      ->check(in_range(0, 1000000.0));
  e.value<double>(sub, "--lambda-b", [](TrackerOptions& o, double v) { o.lambda_b = v; }, "weight of the boundary term (default 0.8)")
      ->check(in_range(0, 1000000.0));
  e.value<double>(sub, "--alpha", [](TrackerOptions& o, double v) { o.alpha = v; },
                  "adaptation rate of the semi-implicit scheme (default 4)")
      ->check(in_range(0, 1000000.0, true));
  e.value<int>(sub, "--max-iterations", [](TrackerOptions& o, int v) { o.max_iterations = v; },
               "iterations per frame at most (default 100)")
      ->check(in_range(1, 10000));
  e.value<std::string>(sub, "--boundary",
                       [](TrackerOptions& o, const std::string& v) {
                         o.boundary_variant = v == "nearest" ? tracking::BoundaryVariant::kNearestPoint
                                                             : tracking::BoundaryVariant::kContourCentroids;
                       },
                       "boundary term: nearest ([Diss Eq. 5.15], default) or centroids (extended, [Diss Fig. 5.5])")
      ->check(CLI::IsMember({"nearest", "centroids"}));
  e.value<std::string>(sub, "--features", [](TrackerOptions& o, const std::string& v) { o.features = tracking::feature_kind_from_string(v); },
                       "feature detector of --correspondences features: sift (default; [Diss] used SURF) or orb")
      ->check(CLI::IsMember({"sift", "orb"}));
  e.value<std::string>(sub, "--correspondences",
                       [](TrackerOptions& o, const std::string& v) { o.correspondence_source = tracking::correspondence_source_from_string(v); },
                       "where the correspondence term's matches come from: flow (default: a grid of points followed by "
                       "optical flow; beyond [Diss]) or features (--preset diss, [Diss §5.2.2])")
      ->check(CLI::IsMember({"features", "flow"}));
  add_flow_options(sub, a);
  sub->add_option("--edge-px", a.mesh.edge_px, "triangle side of the mesh in the first frame [px] (default 14)")
      ->check(CLI::Range(2.0, 200.0));
}
// The options of the segmentation and the loss of data.
void add_segmentation_options(CLI::App* sub, TrackArgs& a) {
  using Exclusion = tracking::GarmentSegmentationOptions::SupportExclusion;
  auto& e = a.edits;
  sub->add_option("--skin-model", a.skin_model,
                  "skin detector: a model file (docs/formats.md), 'builtin' (the default: a generic skin-colour prior "
                  "and the world's hands, segmentation::SkinDetector::builtin) or 'none' (no skin detection)")
      ->capture_default_str();
  e.value<double>(sub, "--mu-d", [](TrackerOptions& o, double v) { o.segmentation.first_frame_mu_d_m = v; },
                  "garment depth mu_d of the first frame [m] (default: the median depth of the image's central ninth, "
                  "where the held garment is; with --image-mean-mu: [Diss]'s mean image depth)")
      ->check(in_range(0, 100));
  e.flag(sub, "--image-mean-mu", [](TrackerOptions& o) { o.segmentation.mu_from_mesh = false; },
         "use [Diss]'s mean image depth as mu_d in every frame, the first included (default: the median depth "
         "read under the tracked mesh)");
  e.value<double>(sub, "--sigma-t", [](TrackerOptions& o, double v) { o.segmentation.graph_cut.sigma_t_m = v; },
                  "sigma_t of the graph cut [m]: in the first frame, and the floor of the adaptive sigma_t after it "
                  "(default 0.15)")
      ->check(in_range(0, 100, true));
  e.value<int>(sub, "--first-frame-refinements", [](TrackerOptions& o, int v) { o.segmentation.first_frame_refinements = v; },
               "re-cuts of the first frame with mu_d and sigma_t from the mask just cut (default 3; 0 = [Diss]'s "
               "single cut)")
      ->check(CLI::Range(0, 20));
  e.flag(sub, "--fixed-sigma-t", [](TrackerOptions& o) { o.segmentation.adaptive_sigma_t = false; },
         "keep sigma_t fixed in every frame (default: adapted to the tracked mesh's depth spread)");
  e.value<int>(sub, "--graph-downsample", [](TrackerOptions& o, int v) { o.segmentation.graph_cut.downsample = v; },
               "graph-cut on every k-th pixel (default 1 = every pixel, as [Diss])")
      ->check(CLI::Range(1, 16));
  sub->add_flag("--mask-files", a.mask_files,
                "use the sequence's NNNNNN.mask.png instead of segmenting: the garment is the label "
                "garment_mask_id of the folder's labels.json (our simulated sequences), else every label but 0 and "
                "255 (hands)");
  e.value<std::string>(sub, "--exclude-table",
                       [](TrackerOptions& o, const std::string& v) {
                         o.segmentation.exclude_support = v == "always"       ? Exclusion::kAlways
                                                          : v == "while-lost" ? Exclusion::kWhileLost
                                                                              : Exclusion::kOff;
                       },
                       "drop the support plane (table top, found by RANSAC) from the garment mask: always (default), "
                       "while-lost, never ([Diss])")
      ->check(CLI::IsMember({"always", "while-lost", "never"}));
}

// The prediction, the loss of data and the reinitialisation.
void add_motion_options(CLI::App* sub, TrackArgs& a) {
  auto& e = a.edits;
  e.flag(sub, "--no-predict", [](TrackerOptions& o) { o.predict_translation = false; },
         "no translation prediction from the garment's centroid before minimising ([Diss]'s scheme as is)");
  e.flag(sub, "--rigid-prediction", [](TrackerOptions& o) { o.predict_rigid = true; },
         "before minimising, move the mesh by a rigid motion fitted to the correspondences by RANSAC (beyond [Diss]; "
         "the default; helps where the garment turns in the image plane)");
  e.flag(sub, "--no-rigid-prediction", [](TrackerOptions& o) { o.predict_rigid = false; },
         "no rigid prediction (as --preset diss)");
  e.flag(sub, "--freeze-while-lost", [](TrackerOptions& o) { o.track_while_lost = false; },
         "keep the last good mesh while data is lost ([Diss §5.4.3]; default: track on through the loss)");
  e.value<std::string>(sub, "--placement",
                       [](TrackerOptions& o, const std::string& v) {
                         o.placement = v == "grasps" ? TrackerOptions::Placement::kGraspPoints
                                                     : TrackerOptions::Placement::kPrincipalAxes;
                       },
                       "reinitialisation: grasps (default: the canonical model placed by the two grasp points) or axes "
                       "([Diss §5.4.3]: least-squares plane and principal axes)")
      ->check(CLI::IsMember({"grasps", "axes"}));
  e.flag(sub, "--area-recovery", [](TrackerOptions& o) { o.recover_on_regrasp = false; },
         "data is back once the mask area is (default: also two hands holding the garment spread again)");
  e.flag(sub, "--dense", [](TrackerOptions& o) { o.dense.enabled = true; },
         "the dense energy (beyond [Diss]; the default): every visible vertex follows DIS optical flow, "
         "point-to-plane depth, as-rigid-as-possible beside the smoothness term, Gauss-Newton");
  e.flag(sub, "--no-dense", [](TrackerOptions& o) { o.dense.enabled = false; },
         "[Diss]'s correspondence and depth terms and its semi-implicit scheme (the energy of --preset diss)");
  e.flag(sub, "--no-reinit", [](TrackerOptions& o) { o.reinitialise = false; },
         "do not reinitialise after a loss of data ([Diss §5.4.3])");
}

// The output.
void add_output_options(CLI::App* sub, TrackArgs& a) {
  sub->add_option("--max-frames", a.max_frames, "track at most this many frames (0 = all)")->check(in_range(0, 1000000000.0));
  sub->add_flag("--no-overlays", a.no_overlays, "skip the overlay PNGs");
  sub->add_flag("--masks", a.write_masks, "also write OUT/NNNNNN.mask.png (the garment mask used)");
  sub->add_flag("--quiet", a.quiet, "no progress bar");
}

TrackerOptions tracker_options(const TrackArgs& a) {
  const TrackerOptions o = a.edits.apply(a.preset == "diss" ? TrackerOptions::diss() : TrackerOptions{});
  if (auto err = o.validate()) throw Error("track", *err);
  return o;
}

// The sequence's NNNNNN.mask.png files (--mask-files): the garment is the label garment_mask_id of labels.json,
// else every label but 0 and 255 (hands).
class MaskFiles {
 public:
  MaskFiles(const std::string& folder, const core::FrameSequence& seq, bool on) : folder_(folder), seq_(seq), on_(on) {
    if (!on) return;
    const auto labels = std::filesystem::path(folder) / "labels.json";
    if (!std::filesystem::exists(labels)) return;
    try {
      garment_label_ = nlohmann::json::parse(core::read_text_file(labels.string())).value("garment_mask_id", -1);
    } catch (const nlohmann::json::exception& e) {
      throw Error(labels.string(), std::string("not valid JSON: ") + e.what());
    }
  }
  // The garment mask of frame i (CV_8U, 255 = garment); empty without --mask-files.
  cv::Mat read(std::size_t i, const core::RgbdFrame& f) const {
    if (!on_) return {};
    if (seq_.layout() != core::FrameSequence::Layout::kClothsense)
      throw Error("track", "--mask-files needs our layout (NNNNNN.mask.png beside the frames)");
    const auto path = std::filesystem::path(folder_) / (core::frame_stem(seq_.frame_number(i)) + ".mask.png");
    const cv::Mat m = core::read_image_file(path.string(), cv::IMREAD_UNCHANGED);
    if (m.type() != CV_8U || m.size() != f.depth_m.size())
      throw Error(path.string(), "not an 8-bit mask of the frame's size");
    if (garment_label_ >= 0) return m == garment_label_;
    return (m > 0) & (m < 255);
  }

 private:
  std::string folder_;
  const core::FrameSequence& seq_;
  bool on_;
  int garment_label_ = -1;  // -1: every label but 0 and 255
};

nlohmann::json options_log(const TrackArgs& a, const TrackerOptions& o) {
  using Exclusion = tracking::GarmentSegmentationOptions::SupportExclusion;
  const auto exclusion = o.segmentation.exclude_support;
  return {{"preset", a.preset}, {"skin_model", a.skin_model}, {"lambda_c", o.lambda_c}, {"lambda_d", o.lambda_d}, {"lambda_b", o.lambda_b},
          {"alpha", o.alpha}, {"stable_alpha", o.stable_alpha}, {"max_iterations", o.max_iterations},
          {"boundary", o.boundary_variant == tracking::BoundaryVariant::kNearestPoint ? "nearest" : "centroids"},
          {"features", o.features == tracking::FeatureKind::kSift ? "sift" : "orb"},
          {"correspondences", tracking::to_string(o.correspondence_source)},
          {"dense", {{"enabled", o.dense.enabled}, {"lambda_s", o.dense.lambda_s}, {"lambda_r", o.dense.lambda_r},
                     {"lambda_f", o.dense.lambda_f}, {"lambda_p", o.dense.lambda_p}, {"lambda_b", o.dense.lambda_b},
                     {"point_to_plane", o.dense.point_to_plane}}},
          {"flow", {{"min_eigenvalue", o.flow.min_eigenvalue}, {"max_forward_backward_px", o.flow.max_forward_backward_px},
                    {"window_px", o.flow.window_px}, {"global_guess_px", o.flow.global_guess_px}}},
          {"first_frame_mu_d_m", o.segmentation.first_frame_mu_d_m},
          {"first_frame_refinements", o.segmentation.first_frame_refinements},
          {"adaptive_sigma_t", o.segmentation.adaptive_sigma_t},
          {"edge_px", a.mesh.edge_px}, {"reinitialise", o.reinitialise}, {"predict_translation", o.predict_translation},
          {"predict_rigid", o.predict_rigid},
          {"exclude_table", exclusion == Exclusion::kAlways ? "always" : exclusion == Exclusion::kWhileLost ? "while-lost" : "never"},
          {"track_while_lost", o.track_while_lost},
          {"placement", o.placement == TrackerOptions::Placement::kGraspPoints ? "grasps" : "axes"},
          {"recover_on_regrasp", o.recover_on_regrasp}, {"metric_area", o.metric_area}, {"mask_files", a.mask_files}};
}

nlohmann::json frame_log(int frame_number, const tracking::TrackFrameResult& r) {
  return {{"frame", frame_number}, {"lost", r.lost}, {"reinitialised", r.reinitialised},
          {"iterations", r.iterations}, {"converged", r.converged}, {"energy", r.energy},
          {"features", r.features}, {"matches", r.matches}, {"correspondences", r.correspondences},
          {"boundary_points", r.boundary_points}, {"depth_samples", r.depth_samples},
          {"mask_area_fraction", r.mask_area_fraction}, {"visible_fraction", r.visible_fraction},
          {"rigid_inliers", r.rigid_inliers}, {"diverged", r.diverged}, {"alpha", r.alpha},
          {"times_ms", {{"segmentation", r.times.segmentation_ms}, {"features", r.times.features_ms},
                        {"matching", r.times.matching_ms}, {"solve", r.times.solve_ms},
                        {"total", r.times.total_ms}}}};
}

// OUT/NNNNNN.mesh.ply, the overlay and the mask (as asked) of one tracked frame.
void write_frame(const TrackArgs& a, const core::StagedFolder& out, const std::string& stem, const core::RgbdFrame& f,
                 const tracking::MeshTracker& tracker, const tracking::TrackFrameResult& r) {
  tracking::TrackingMesh shown = tracker.mesh();
  shown.vertices = r.vertices;
  core::write_ply(out.file(stem + ".mesh.ply"), shown.to_mesh());
  if (!a.no_overlays)
    core::write_image(out.file(stem + ".overlay.png"),
                      tracking::draw_mesh_overlay(f.color, shown, r.vertices, f.camera,
                                                  r.lost ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 80, 0)));
  if (a.write_masks) core::write_image(out.file(stem + ".mask.png"), r.mask);
}

int run_track(const TrackArgs& a) {
  const tracking::TrackerOptions o = tracker_options(a);
  core::FrameSequence seq(a.input);
  if (seq.size() == 0) throw Error(a.input, "no frames");
  std::shared_ptr<const segmentation::SkinDetector> skin;
  if (a.skin_model == "builtin")
    skin = std::make_shared<segmentation::SkinDetector>(segmentation::SkinDetector::builtin());
  else if (a.skin_model != "none")
    skin = std::make_shared<segmentation::SkinDetector>(segmentation::SkinDetector::load(a.skin_model));
  const std::size_t n_frames =
      a.max_frames > 0 ? std::min<std::size_t>(seq.size(), static_cast<std::size_t>(a.max_frames)) : seq.size();
  const MaskFiles masks(a.input, seq, a.mask_files);
  // All or nothing: the frames go into a temporary folder beside OUT and move into OUT once the last is tracked,
  // so a bad frame in the middle (or an interrupt) leaves no earlier frame's files behind.
  core::StagedFolder out(a.out);

  const core::RgbdFrame first = seq.read(0);
  tracking::TrackerStartOptions start;
  // Departure from Diss §5.4.1 (as the pose experiment) unless --mu-d or --image-mean-mu: the first frame's mu_d is
  // the depth at the image's centre, where the camera sees the held garment.
  if (!o.segmentation.mu_from_mesh || o.segmentation.first_frame_mu_d_m > 0)
    start.first_frame_mu = tracking::TrackerStartOptions::FirstFrameMu::kFromOptions;
  start.mask = masks.read(0, first);
  start.mesh = a.mesh;
  tracking::TrackerStart started = tracking::MeshTracker::start(first, o, skin, start);
  if (!started.tracker) throw Error(a.input, "no garment found in the first frame (empty mask or no depth on it)");
  tracking::MeshTracker& tracker = *started.tracker;

  nlohmann::json log;
  log["sequence"] = a.input;
  log["variant"] = o.variant.name();
  log["options"] = options_log(a, tracker.options());
  log["vertices"] = tracker.mesh().size();
  log["faces"] = tracker.mesh().faces.size();
  log["boundary_vertices"] = tracker.mesh().boundary_vertices().size();
  nlohmann::json frames = nlohmann::json::array();
  const auto progress = progress_bar(a.quiet);
  int lost = 0;
  double total_ms = 0;
  for (std::size_t i = 0; i < n_frames; ++i) {
    const core::RgbdFrame f = i == 0 ? first : seq.read(i);
    const cv::Mat m = i == 0 ? cv::Mat() : masks.read(i, f);
    const tracking::TrackFrameResult r = i == 0 ? started.first : m.empty() ? tracker.track(f) : tracker.track(f, m);
    write_frame(a, out, core::frame_stem(seq.frame_number(i)), f, tracker, r);
    lost += r.lost ? 1 : 0;
    total_ms += r.times.total_ms;
    frames.push_back(frame_log(seq.frame_number(i), r));
    core::report(progress, "tracking", i + 1, n_frames);
  }
  log["frames"] = frames;
  log["lost_frames"] = lost;
  log["mean_frame_ms"] = total_ms / static_cast<double>(n_frames);
  core::write_text_file(out.file("track.json"), log.dump(2) + "\n");
  out.commit();
  const std::string json_path = out.final_file("track.json");
  end_progress();
  std::printf("frames %zu\nvertices %d\nlost frames %d\nmean time per frame %.1f ms\nwrote %s\n", n_frames,
              tracker.mesh().size(), lost, total_ms / static_cast<double>(n_frames), json_path.c_str());
  return 0;
}
}  // namespace

Command register_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* sub = app.add_subcommand(
      "track",
      "Track the 3-D shape of a garment through an RGB-D sequence [Diss ch. 5]: segment it (graph cut on depth\n"
      "and colour, skin dropped), build a mesh of equilateral triangles over the first frame's mask, then per frame\n"
      "minimise smoothness + lambda_C correspondence + lambda_D depth + lambda_B boundary energy.\n"
      "SEQUENCE_DIR is our layout (NNNNNN.color.png/.depth.png + camera.json) or a TUM RGB-D folder.\n"
      "Writes OUT/NNNNNN.mesh.ply (camera frame, metres), OUT/NNNNNN.overlay.png and OUT/track.json.");
  sub->add_option("sequence", a->input, "frame folder (our layout or TUM RGB-D)")->required();
  sub->add_option("--out", a->out, "output folder (created if needed)")->required();
  add_preset_option(sub, a->preset,
                    "the best measured: the dense energy (optical flow for every vertex, point-to-plane depth, "
                    "as-rigid-as-possible) with a rigid prediction, our segmentation and reinitialisation");
  add_model_options(sub, *a);
  add_segmentation_options(sub, *a);
  add_motion_options(sub, *a);
  add_output_options(sub, *a);
  return {sub, [a]() -> int { return run_track(*a); }};
}

}  // namespace clothsense::app
