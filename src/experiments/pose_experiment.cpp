// [Diss §5.5.6, Table 5.1]: the pose-estimation (tracking) experiment on simulated track sequences.

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/experiments/pose.hpp"
#include "clothsense/groundtruth/true_surface.hpp"
#include "clothsense/report/plot.hpp"
#include "clothsense/report/statistics.hpp"
#include "clothsense/segmentation/skin_detector.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "pose_scoring.hpp"

namespace clothsense::experiments {

using namespace clothsense::report;  // Report, markdown_table, percent, fixed, plots, statistics

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// One sequence folder with its ground truth.
struct Sequence {
  std::string id, dir, object, motion, texture;
  int article = -1;
  int garment_id = 1;
  Eigen::Isometry3d T_camera_world = Eigen::Isometry3d::Identity();
};

Sequence read_sequence(const core::DatasetItem& item) {
  Sequence s;
  s.id = item.id;
  s.dir = item.file("sequence");
  s.article = item.article;
  s.object = item.attributes.count("object") ? item.attributes.at("object") : "";
  s.motion = item.attributes.count("motion") ? item.attributes.at("motion") : "";
  s.texture = item.attributes.count("texture") ? item.attributes.at("texture") : "";
  const auto labels = nlohmann::json::parse(core::read_text_file(item.file("labels")));
  s.garment_id = labels.value("garment_mask_id", 1);
  Eigen::Matrix4d T;
  const auto& rows = labels.at("T_world_camera");
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      T(r, c) = rows.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
  Eigen::Isometry3d T_world_camera;
  T_world_camera.matrix() = T;
  s.T_camera_world = T_world_camera.inverse();
  return s;
}

std::string frame_file(const Sequence& s, int frame, const std::string& suffix) {
  return (fs::path(s.dir) / (core::frame_stem(frame) + "." + suffix)).string();
}

// True mesh of a frame in the camera frame.
using TrueMesh = groundtruth::TrueSurface;
TrueMesh read_true_mesh(const Sequence& s, int frame) {
  const std::string path = frame_file(s, frame, "vertices.ply");
  const core::Mesh m = core::read_ply(path);
  std::vector<Eigen::Vector3d> v;
  v.reserve(m.vertices.size());
  for (const auto& p : m.vertices) v.push_back(s.T_camera_world * p.cast<double>());
  return TrueMesh(std::move(v), m.faces, path);
}

// The garment point each vertex was placed on in the first frame.
using Anchor = groundtruth::SurfacePoint;
Anchor nearest_on_mesh(const Eigen::Vector3d& p, const TrueMesh& t) {
  return groundtruth::nearest_on_surface(p, t);
}
std::vector<Anchor> anchor_vertices(const Eigen::Matrix3Xd& V, const TrueMesh& truth) {
  std::vector<Anchor> out;
  out.reserve(static_cast<std::size_t>(V.cols()));
  for (int i = 0; i < V.cols(); ++i) out.push_back(nearest_on_mesh(V.col(i), truth));
  return out;
}

using Score = PoseScore;

struct RunOutput {
  Score score;
  std::vector<cv::Mat> overlays;  // a few frames, Fig. 5.16 style
  std::vector<int> overlay_frames;
  nlohmann::json frame_log = nlohmann::json::array();  // with frame_log: one record per frame
  std::vector<cv::Mat> frame_views;                    // with frame_log: every 3rd frame, mask and mesh
  std::vector<std::string> frame_captions;
};

// The frame log's picture of one frame: the mask against the truth (green = garment in the mask, red = not garment
// in the mask, yellow = table in the mask, blue = garment missed) under the mesh.
cv::Mat frame_view(const core::RgbdFrame& f, const cv::Mat& mask, const cv::Mat& gt, int garment_id,
                   const tracking::TrackingMesh& mesh, const Eigen::Matrix3Xd& V, bool lost) {
  cv::Mat img = f.color.clone();
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const bool m = mask.at<uchar>(y, x) != 0, g = gt.at<uchar>(y, x) == garment_id;
      cv::Vec3b tint;
      if (m && g)
        tint = {0, 200, 0};
      else if (m && gt.at<uchar>(y, x) == simulation::kMaskTable)
        tint = {0, 220, 255};
      else if (m)
        tint = {0, 0, 255};
      else if (g)
        tint = {255, 0, 0};
      else
        continue;
      cv::Vec3b& px = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<uchar>((px[c] + tint[c]) / 2);
    }
  return tracking::draw_mesh_overlay(img, mesh, V, f.camera, lost ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 80, 0));
}

// `true_masks`: an oracle run, tracking on the simulator's garment masks instead of the graph cut (separates
// segmentation failures from energy failures).
// A sequence's frames and ground truth, read once and scored by every run.
struct SequenceData {
  std::vector<core::RgbdFrame> frames;
  std::vector<cv::Mat> masks;   // the simulator's label masks
  std::vector<TrueMesh> truth;  // the true mesh of each frame
};
SequenceData read_sequence_data(const Sequence& s) {
  core::FrameSequence seq(s.dir);
  if (seq.size() == 0) throw Error(s.dir, "no frames");
  SequenceData d;
  for (std::size_t t = 0; t < seq.size(); ++t) {
    d.frames.push_back(seq.read(t));
    const cv::Mat m = core::read_image_file(frame_file(s, seq.frame_number(t), "mask.png"), cv::IMREAD_UNCHANGED);
    d.masks.push_back(m);
    d.truth.push_back(read_true_mesh(s, seq.frame_number(t)));
  }
  return d;
}

// The frame log's record of frame t, and every 3rd frame's picture.
void log_frame(RunOutput& out, const Sequence& s, const core::RgbdFrame& f, const tracking::TrackFrameResult& r,
               const cv::Mat& gt_mask, int t, const FrameError& fe, const tracking::TrackingMesh& mesh) {
  // The mask against the truth: precision (mask on the garment), recall (garment in the mask), table share.
  const cv::Mat g = gt_mask == s.garment_id, tab = gt_mask == simulation::kMaskTable;
  const double m_area = cv::countNonZero(r.mask), g_area = cv::countNonZero(g);
  const double both = cv::countNonZero(r.mask & g), on_table = cv::countNonZero(r.mask & tab);
  out.frame_log.push_back({{"frame", t},
                           {"lost", r.lost},
                           {"reinitialised", r.reinitialised},
                           {"mu_d_m", r.mu_d_m},
                           {"mask_area_fraction", r.mask_area_fraction},
                           {"visible_fraction", r.visible_fraction},
                           {"mask_precision", m_area > 0 ? both / m_area : 0.0},
                           {"mask_recall", g_area > 0 ? both / g_area : 0.0},
                           {"mask_table_share", m_area > 0 ? on_table / m_area : 0.0},
                           {"mse_px2", fe.n ? fe.se_px / fe.n : 0.0},
                           {"rmse_3d_mm", fe.n ? 1000.0 * std::sqrt(fe.se_3d / fe.n) : 0.0},
                           {"mean_z_m", r.vertices.row(2).mean()},
                           {"grasp_points", r.grasp_points},
                           {"grasp_span_m", r.grasp_span_m},
                           {"iterations", r.iterations},
                           {"correspondences", r.correspondences}});
  if (t % 3 == 0 || r.reinitialised) {
    out.frame_views.push_back(frame_view(f, r.mask, gt_mask, s.garment_id, mesh, r.vertices, r.lost));
    out.frame_captions.push_back(std::to_string(t) + (r.lost ? " lost" : "") + (r.reinitialised ? " reinit" : ""));
  }
}

// `cache`: the frame work every run of the sequence shares (the results do not depend on it).
RunOutput track_sequence(const Sequence& s, const SequenceData& data, const tracking::TrackerOptions& options,
                         const std::shared_ptr<const segmentation::SkinDetector>& skin, bool keep_overlays,
                         bool true_masks, bool frame_log, const std::shared_ptr<tracking::FrameCache>& cache) {
  RunOutput out;
  const core::RgbdFrame& f0 = data.frames.front();
  auto read_true_mask = [&](int t) { return data.masks[static_cast<std::size_t>(t)]; };
  // The first frame's mu_d: the central ninth's median depth, the table top left out when the options drop it.
  tracking::TrackerStartOptions start;
  if (true_masks) start.mask = cv::Mat(read_true_mask(0) == s.garment_id);
  start.cache = cache;
  const auto t_start = Clock::now();
  tracking::TrackerStart started = tracking::MeshTracker::start(f0, options, skin, start);
  const double start_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  if (!started.tracker) {
    out.score.frames = static_cast<int>(data.frames.size());
    out.score.lost_frames = out.score.frames;
    return out;
  }
  tracking::MeshTracker& tracker = *started.tracker;
  std::vector<Anchor> anchors;
  const int n_frames = static_cast<int>(data.frames.size());
  for (int t = 0; t < n_frames; ++t) {
    const core::RgbdFrame& f = data.frames[static_cast<std::size_t>(t)];
    const auto t0 = Clock::now();
    const cv::Mat gt_mask = read_true_mask(t);
    const tracking::TrackFrameResult r = t == 0       ? started.first
                                         : true_masks ? tracker.track(f, cv::Mat(gt_mask == s.garment_id))
                                                      : tracker.track(f);
    out.score.track_s += t == 0 ? start_s : std::chrono::duration<double>(Clock::now() - t0).count();
    const TrueMesh& truth = data.truth[static_cast<std::size_t>(t)];
    if (t == 0) anchors = anchor_vertices(r.vertices, truth);
    ++out.score.frames;
    if (r.lost) ++out.score.lost_frames;
    const FrameError fe =
        score_frame(r.vertices, anchors, truth, f, gt_mask, s.garment_id, tracker.mesh().boundary, out.score);
    out.score.rmse_per_frame_mm.push_back(fe.n ? 1000.0 * std::sqrt(fe.se_3d / fe.n) : 0.0);
    if (frame_log) log_frame(out, s, f, r, gt_mask, t, fe, tracker.mesh());
    if (keep_overlays &&
        (t == 0 || t == n_frames - 1 || t == n_frames / 4 || t == n_frames / 2 || t == 3 * n_frames / 4) &&
        (out.overlay_frames.empty() || out.overlay_frames.back() != t)) {
      tracking::TrackingMesh shown = tracker.mesh();
      out.overlays.push_back(tracking::draw_mesh_overlay(f.color, shown, r.vertices, f.camera,
                                                         r.lost ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 80, 0)));
      out.overlay_frames.push_back(t);
    }
  }
  return out;
}

constexpr const char* kDissRun = "S+D+C+B [Diss]";
constexpr const char* kTrueMaskRun = "S+D+C+B true masks";
// Beyond [Diss]: the correspondence term from optical flow instead of matched features (flow_correspondence.hpp).
constexpr const char* kFlowRun = "S+D+C+B flow";
constexpr const char* kFlowRunC = "S+D+C flow";
// Beyond [Diss]: the mesh moved by a rigid motion fitted to the correspondences before minimising
// (rigid_prediction.hpp).
constexpr const char* kRigidRun = "S+D+C+B rigid";
constexpr const char* kFlowRigidRun = "S+D+C+B flow rigid";
// Beyond [Diss]: the dense energy (TrackerOptions::dense): a target for every visible vertex from DIS optical flow,
// point-to-plane depth, as-rigid-as-possible beside [Diss]'s smoothness, Gauss-Newton, with the rigid prediction.
constexpr const char* kDenseRun = "S+D+C+B dense";

tracking::TrackerOptions dense_options() { return tracking::TrackerOptions{}; }  // the defaults

// The flow correspondences with the rigid prediction in [Diss]'s energy and scheme (the defaults before the dense one).
tracking::TrackerOptions flow_rigid_options() {
  tracking::TrackerOptions o;
  o.dense.enabled = false;
  return o;
}

// The matched-features tracker with our other departures: the energy rows of Table 5.1 and the rows that switch
// one departure back. The defaults (TrackerOptions{}) use the dense energy (kDenseRun).
tracking::TrackerOptions features_options() {
  tracking::TrackerOptions o = flow_rigid_options();
  o.correspondence_source = tracking::CorrespondenceSource::kFeatures;
  o.predict_rigid = false;
  return o;
}

// Skin detectors, one per article, each trained on the textured frames of every other article (hands = mask 255; with
// one article, on its own). Each frame is read once and added to every detector that trains on it: a detector is
// histogram counts, which do not depend on the order the images come in.
std::map<int, std::shared_ptr<segmentation::SkinDetector>> train_skin(const std::vector<Sequence>& seqs,
                                                                      const std::set<int>& articles) {
  std::map<int, std::shared_ptr<segmentation::SkinDetector>> d;
  for (int a : articles) d[a] = std::make_shared<segmentation::SkinDetector>();
  for (const auto& s : seqs) {
    if (s.texture != "textured") continue;
    core::FrameSequence seq(s.dir);
    for (std::size_t t = 0; t < seq.size(); t += std::max<std::size_t>(1, seq.size() / 3)) {
      const core::RgbdFrame f = seq.read(t);
      const cv::Mat m = core::read_image_file(frame_file(s, seq.frame_number(t), "mask.png"), cv::IMREAD_UNCHANGED);
      const cv::Mat skin = m == 255, labelled = m > 0;  // labelled: every pixel that hit a surface
      for (auto& [a, detector] : d) {
        const int held_out = articles.size() > 1 ? a : -1;
        if (s.article != held_out) detector->add_training_image(f.color, skin, labelled);
      }
    }
  }
  return d;
}

// [Diss Table 5.1]: MSE of the projected vertices (all, boundary) and the share of vertices viewed, per energy.
struct DissTable51Row {
  const char* energy;
  double mse_all_px2, mse_boundary_px2, viewed_pct;
};
constexpr DissTable51Row kDissTable51[] = {
    {"S+D+C", 6.46, 6.75, 87.85}, {"S+D+B", 6.25, 6.19, 87.85}, {"S+D+C+B", 6.23, 5.93, 87.85}};

nlohmann::json diss_json() {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& d : kDissTable51)
    j[d.energy] = {
        {"mse_all_px2", d.mse_all_px2}, {"mse_boundary_px2", d.mse_boundary_px2}, {"viewed_pct", d.viewed_pct}};
  return j;
}

/// [Diss]'s row to compare run `v` with: its own energy, else S+D+C for the "S+D+C ..." runs, else S+D+C+B.
const DissTable51Row& diss_row(const std::string& v) {
  const std::string energy = v == "S+D+C" || v == "S+D+B" || v == "S+D+C+B" ? v
                             : v.rfind("S+D+C ", 0) == 0                    ? std::string("S+D+C")
                                                                            : std::string("S+D+C+B");
  for (const auto& d : kDissTable51)
    if (energy == d.energy) return d;
  return kDissTable51[2];
}

std::string num(double x, int d = 2) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", d, x);
  return std::string(b);
}

const std::vector<std::string> kVariants = {"S+D+C", "S+D+B", "S+D+C+B"};

/// The sequences to track, their articles, and a skin detector per article (trained on the other articles).
struct PoseData {
  std::vector<Sequence> seqs;
  std::set<int> articles;
  std::map<int, std::shared_ptr<const segmentation::SkinDetector>> skin;
};

PoseData load_pose_data(const ExperimentContext& ctx, const PoseExperimentOptions& options, Report& report) {
  PoseData pd;
  auto& seqs = pd.seqs;
  auto& articles = pd.articles;
  auto& skin = pd.skin;
  const auto t_gen = Clock::now();
  simulation::DatasetOptions dopt;
  dopt.out_dir = data_dir(ctx, "track");
  dopt.seed = ctx.seed;
  dopt.quick = ctx.quick;
  dopt.count = options.articles;
  dopt.progress = ctx.progress;
  dopt.pool = ctx.pool;
  dopt.shard_index = ctx.shard_index;
  dopt.shard_count = ctx.shard_count;
  simulation::generate_track_dataset(dopt);
  if (ctx.sharded()) return pd;  // a shard makes its share of the dataset only
  const core::DatasetIndex index = core::read_dataset_index(dopt.out_dir);
  report.add_timing("generate", std::chrono::duration<double>(Clock::now() - t_gen).count());

  for (const auto& item : index.items) seqs.push_back(read_sequence(item));
  if (seqs.empty()) throw Error(dopt.out_dir, "the track dataset holds no sequence");
  for (const auto& s : seqs) articles.insert(s.article);

  const auto t_skin = Clock::now();
  const auto trained = train_skin(seqs, articles);
  for (int a : articles) {
    skin[a] = trained.at(a);
    if (!skin[a]->trained()) {
      skin[a] = nullptr;
      continue;
    }
    // Kept beside the data, for `clothsense track --skin-model` on the same sequences.
    skin[a]->save(
        (fs::path(data_dir(ctx, "skin")) / ("skin_model_for_article_" + std::to_string(a) + ".txt")).string());
  }
  report.add_timing("train_skin", std::chrono::duration<double>(Clock::now() - t_skin).count());
  if (!options.motion.empty()) {
    // A filtered run: only the sequences of one motion are tracked (the skin detectors above are trained on every
    // sequence as in the full run, so each filtered sequence scores as it does there).
    std::set<std::string> motions;
    for (const auto& s : seqs) motions.insert(s.motion);
    if (!motions.count(options.motion)) {
      std::string known;
      for (const auto& m : motions) known += (known.empty() ? "" : ", ") + m;
      throw Error("experiment pose", "--motion '" + options.motion + "' matches no sequence (motions: " + known + ")");
    }
    seqs.erase(std::remove_if(seqs.begin(), seqs.end(), [&](const Sequence& s) { return s.motion != options.motion; }),
               seqs.end());
  }

  return pd;
}

nlohmann::json config_json(const PoseExperimentOptions& options, const PoseData& pd) {
  const auto& variants = kVariants;
  const auto& seqs = pd.seqs;
  const auto& articles = pd.articles;
  const tracking::TrackerOptions defaults;
  return {{"variants", variants},
          {"articles_requested", options.articles},
          {"lambda_c", defaults.lambda_c},
          {"lambda_d", defaults.lambda_d},
          {"lambda_b", defaults.lambda_b},
          {"alpha", defaults.alpha},
          {"max_iterations", defaults.max_iterations},
          {"predict_translation", defaults.predict_translation},
          {"sigma_t_m", defaults.segmentation.graph_cut.sigma_t_m},
          {"adaptive_sigma_t", defaults.segmentation.adaptive_sigma_t},
          {"sigma_t_factor", defaults.segmentation.sigma_t_factor},
          {"mu_from_depth_under_mesh", defaults.segmentation.mu_from_depth_under_mesh},
          {"metric_area", defaults.metric_area},
          {"exclude_support", "always (table top found by RANSAC, dropped from the garment mask)"},
          {"track_while_lost", defaults.track_while_lost},
          {"placement", "grasp points"},
          {"recover_on_regrasp", defaults.recover_on_regrasp},
          {"regrasp_span_fraction", defaults.regrasp_span_fraction},
          {"diss_run",
           "S+D+C+B [Diss]: prediction off, fixed alpha and sigma_t 0.15 m, one first-frame cut, mesh-mean mu_d, pixel "
           "areas, table "
           "kept, mesh frozen while lost, principal-axes placement, area recovery"},
          {"true_mask_run", "S+D+C+B true masks: the matched-features run on the simulator's garment masks"},
          {"flow_runs", "S+D+C flow, S+D+C+B flow: correspondences from optical flow (beyond Diss)"},
          {"rigid_runs", "S+D+C+B rigid, S+D+C+B flow rigid: RANSAC rigid prediction (beyond Diss)"},
          {"features", "sift (Diss: SURF)"},
          {"skin_detector", "CrCb histogram, trained on the other articles' textured frames"},
          {"first_frame_mu_d", "median depth of the image's central ninth"},
          {"sequences", seqs.size()},
          {"motion_filter", options.motion},
          {"articles", articles.size()}};
}

/// The runs of one sequence: the three energies, [Diss]'s method, the oracle and the runs beyond [Diss]; the
/// regrasp sequences also without reinitialisation and with each of its departures switched back.
std::vector<std::pair<std::string, tracking::TrackerOptions>> runs_for(const Sequence& s) {
  std::vector<std::pair<std::string, tracking::TrackerOptions>> runs;
  for (const auto& v : kVariants) {
    tracking::TrackerOptions o = features_options();
    o.variant = tracking::EnergyVariant::parse(v);
    runs.push_back({v, o});
  }
  runs.push_back({kDissRun, tracking::TrackerOptions::diss()});
  runs.push_back({kTrueMaskRun, features_options()});
  for (const char* flow_run : {kFlowRunC, kFlowRun}) {
    tracking::TrackerOptions o = features_options();
    o.variant = tracking::EnergyVariant::parse(flow_run == kFlowRun ? "S+D+C+B" : "S+D+C");
    o.correspondence_source = tracking::CorrespondenceSource::kFlow;
    runs.push_back({flow_run, o});
  }
  tracking::TrackerOptions rigid = features_options();
  rigid.predict_rigid = true;
  runs.push_back({kRigidRun, rigid});
  runs.push_back({kFlowRigidRun, flow_rigid_options()});
  runs.push_back({kDenseRun, dense_options()});
  if (s.motion == "regrasp") {
    tracking::TrackerOptions o = features_options();
    o.reinitialise = false;
    runs.push_back({"S+D+C+B no reinit", o});
    // Each departure of the reinitialisation switched back to [Diss] alone.
    tracking::TrackerOptions frozen = features_options();
    frozen.track_while_lost = false;
    runs.push_back({"S+D+C+B frozen while lost", frozen});
    tracking::TrackerOptions axes = features_options();
    axes.placement = tracking::TrackerOptions::Placement::kPrincipalAxes;
    runs.push_back({"S+D+C+B axes placement", axes});
    tracking::TrackerOptions area = features_options();
    area.recover_on_regrasp = false;
    runs.push_back({"S+D+C+B area recovery", area});
    tracking::TrackerOptions table = features_options();
    table.segmentation.exclude_support = tracking::GarmentSegmentationOptions::SupportExclusion::kOff;
    runs.push_back({"S+D+C+B with table", table});
  }
  return runs;
}

/// Everything the tracking of every sequence gives.
struct PoseRuns {
  nlohmann::json sequences = nlohmann::json::object();
  std::map<std::string, Score> table;
  std::map<std::string, std::map<int, Score>> table_by_article;  // run -> article -> its Table 5.1 sequences
  std::map<std::string, std::map<std::string, Score>> regrasp;  // run -> texture -> pooled over the regrasp sequences
  std::map<std::string, std::vector<double>> curve;             // error per frame of the first Table 5.1 sequence
  std::string curve_id;
  cv::Mat strip;
  std::vector<cv::Mat> regrasp_views;
  std::vector<std::string> regrasp_captions;
  double track_s = 0;
  long frames_tracked = 0;
};

// --frame-log: per sequence and run, the frame records (JSON) and strips of four frame views.
void write_frame_log(const ExperimentContext& ctx, const Sequence& s, const std::string& name, const RunOutput& r) {
  const std::string dir = (fs::path(ctx.out_dir) / "pose_frames").string();
  core::ensure_directory(dir);
  std::string stem = s.id + "__" + name;
  for (char& c : stem)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '-';
  core::write_text_file((fs::path(dir) / (stem + ".json")).string(), r.frame_log.dump(1) + "\n");
  for (std::size_t k = 0; k < r.frame_views.size(); k += 4) {  // strips of four frames
    const std::size_t e = std::min(r.frame_views.size(), k + 4);
    const std::vector<cv::Mat> views(r.frame_views.begin() + static_cast<long>(k),
                                     r.frame_views.begin() + static_cast<long>(e));
    const std::vector<std::string> caps(r.frame_captions.begin() + static_cast<long>(k),
                                        r.frame_captions.begin() + static_cast<long>(e));
    core::write_image((fs::path(dir) / (stem + "_" + std::to_string(k / 4) + ".png")).string(),
                      image_strip(views, caps, 300));
  }
}

void record_run(PoseRuns& pr, const Sequence& s, const std::string& name, const RunOutput& r, bool overlays,
                bool table_seq) {
  auto& track_s = pr.track_s;
  auto& frames_tracked = pr.frames_tracked;
  auto& regrasp = pr.regrasp;
  auto& table = pr.table;
  auto& curve_id = pr.curve_id;
  auto& curve = pr.curve;
  auto& strip = pr.strip;
  auto& regrasp_views = pr.regrasp_views;
  auto& regrasp_captions = pr.regrasp_captions;
  track_s += r.score.track_s;
  frames_tracked += r.score.frames;
  if (s.motion == "regrasp") regrasp[name][s.texture].add(r.score);
  if (table_seq) {
    table[name].add(r.score);
    pr.table_by_article[name][s.article].add(r.score);
    if (curve_id.empty() || curve_id == s.id) {
      curve_id = s.id;
      curve[name] = r.score.rmse_per_frame_mm;
    }
  }
  if (overlays && table_seq && !r.overlays.empty()) {
    std::vector<std::string> caps;
    for (int f : r.overlay_frames) caps.push_back("frame " + std::to_string(f));
    strip = image_strip(r.overlays, caps);
  }
  if (overlays && s.motion == "regrasp" && !r.overlays.empty()) {
    regrasp_views.push_back(r.overlays.back());
    regrasp_captions.push_back(s.id + " " + name + " (last frame)");
  }
}

PoseRuns track_all(const ExperimentContext& ctx, const PoseExperimentOptions& options, PoseData& pd) {
  // Sequences in parallel, every run of a sequence on one thread; combined in sequence order. A run that may give a
  // figure keeps its overlays; which ones do is decided in that order afterwards, as a serial loop would.
  auto table_seq_of = [](const Sequence& s) { return s.object == "shirt" && s.texture == "textured" && s.motion != "regrasp"; };
  auto may_overlay = [](const Sequence& s, bool table_seq, const std::string& name) {
    return (table_seq && name == "S+D+C+B") ||
           (s.motion == "regrasp" && s.texture == "textured" && (name == "S+D+C+B" || name == "S+D+C+B no reinit"));
  };
  std::vector<std::vector<std::pair<std::string, RunOutput>>> outputs(pd.seqs.size());
  // The sequences with the most runs (regrasp) first, so that the last ones to finish are short.
  std::vector<std::size_t> order(pd.seqs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return runs_for(pd.seqs[a]).size() > runs_for(pd.seqs[b]).size();
  });
  core::parallel_for(
      ctx.pool, pd.seqs.size(),
      [&](std::size_t k) {
        const std::size_t i = order[k];
        const Sequence& s = pd.seqs[i];
        const bool table_seq = table_seq_of(s);
        const SequenceData data = read_sequence_data(s);
        // Per frame, what no run's state changes (skin mask, support plane, first frame's mask): computed once.
        const auto cache = std::make_shared<tracking::FrameCache>();
        for (const auto& [name, o] : runs_for(s)) {
          if (!options.runs.empty() && std::find(options.runs.begin(), options.runs.end(), name) == options.runs.end())
            continue;
          RunOutput r = track_sequence(s, data, o, pd.skin.at(s.article), may_overlay(s, table_seq, name),
                                       name == kTrueMaskRun, options.frame_log, cache);
          if (options.frame_log) write_frame_log(ctx, s, name, r);
          outputs[i].emplace_back(name, std::move(r));
        }
      },
      [&](std::size_t done) { core::report(ctx.progress, "tracking sequences", done, pd.seqs.size()); });
  PoseRuns pr;
  for (std::size_t i = 0; i < pd.seqs.size(); ++i) {
    const Sequence& s = pd.seqs[i];
    const bool table_seq = table_seq_of(s);
    nlohmann::json per = nlohmann::json::object();
    for (const auto& [name, r] : outputs[i]) {
      const bool overlays = (table_seq && name == "S+D+C+B" && pr.strip.empty()) ||
                            (s.motion == "regrasp" && s.texture == "textured" && pr.regrasp_views.size() < 4 &&
                             (name == "S+D+C+B" || name == "S+D+C+B no reinit"));
      per[name] = r.score.to_json();
      record_run(pr, s, name, r, overlays, table_seq);
    }
    pr.sequences[s.id] = per;
    outputs[i].clear();
  }
  return pr;
}

/// Table 5.1's columns of one run, with 95 % intervals of MSE all and RMSE 3-D from a bootstrap over articles
/// (an article's sequences share its garment, so the article is the unit of resampling); none from fewer than three
/// articles, where a bootstrap says nothing.
nlohmann::json table_row_json(const Score& pooled, const std::map<int, Score>& by_article, std::uint64_t seed) {
  nlohmann::json j = pooled.to_json();
  j["articles"] = by_article.size();
  if (by_article.size() < 3) return j;
  std::vector<RatioCluster> px, mm;
  for (const auto& [article, sc] : by_article) {
    px.push_back({sc.se_all, static_cast<double>(sc.n_all)});
    mm.push_back({sc.se_3d, static_cast<double>(sc.n_all)});
  }
  const Interval ipx = bootstrap_ratio_interval(px, seed), imm = bootstrap_ratio_interval(mm, seed);
  if (!std::isnan(ipx.low)) {
    j["mse_all_px2_interval_95"] = {ipx.low, ipx.high};
    j["rmse_3d_mm_interval_95"] = {1000.0 * std::sqrt(imm.low), 1000.0 * std::sqrt(imm.high)};
  }
  return j;
}

/// Writes the results; returns Table 5.1 (run -> columns).
nlohmann::json write_results(Report& report, const PoseRuns& pr, std::uint64_t seed) {
  const auto& variants = kVariants;
  auto table = pr.table;
  const auto& sequences = pr.sequences;
  const auto& regrasp = pr.regrasp;
  const double track_s = pr.track_s;
  const long frames_tracked = pr.frames_tracked;
  nlohmann::json t51 = nlohmann::json::object();
  auto row = [&](const std::string& run) { return table_row_json(table[run], pr.table_by_article.at(run), seed); };
  for (const auto& v : variants) t51[v] = table.count(v) ? row(v) : nlohmann::json::object();
  for (const char* extra : {kDissRun, kTrueMaskRun, kFlowRunC, kFlowRun, kRigidRun, kFlowRigidRun, kDenseRun})
    if (table.count(extra)) t51[extra] = row(extra);
  report.results["table_5_1"] = t51;
  report.results["sequences"] = sequences;
  nlohmann::json jregrasp = nlohmann::json::object();
  for (const auto& [name, by_texture] : regrasp)
    for (const auto& [texture, score] : by_texture) jregrasp[name][texture] = score.to_json();
  report.results["regrasp"] = jregrasp;
  report.results["fps"] = track_s > 0 ? frames_tracked / track_s : 0.0;
  report.results["diss"] = diss_json();
  // The runs of `clothsense track --preset diss` and of its defaults (TrackerOptions::diss() and TrackerOptions{}).
  report.results["presets"] = {{"diss", kDissRun}, {"default", kDenseRun}};
  // The best run that uses no ground truth (every run but the true-mask oracle): the lowest per-vertex 3-D RMSE.
  std::string best;
  for (auto it = t51.begin(); it != t51.end(); ++it) {
    if (it.key() == kTrueMaskRun || it.value().empty() || it.value().value("frames", 0) == 0) continue;
    if (best.empty() || it.value()["rmse_3d_mm"].get<double>() < t51[best]["rmse_3d_mm"].get<double>()) best = it.key();
  }
  if (!best.empty()) report.results["best"] = best;
  return t51;
}

/// "1277 [980–1610]": a Table 5.1 column with its 95 % interval when the row has one.
std::string with_interval(const nlohmann::json& row, const std::string& key, int decimals) {
  std::string out = num(row.at(key).get<double>(), decimals);
  const std::string ik = key + "_interval_95";
  if (row.contains(ik))
    out += " [" + num(row[ik][0].get<double>(), decimals) + "–" + num(row[ik][1].get<double>(), decimals) + "]";
  return out;
}

void write_table_5_1(Report& report, const nlohmann::json& t51, const std::string& motion,
                     const std::vector<std::string>& runs) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& v : std::vector<std::string>{"S+D+C", "S+D+B", "S+D+C+B", kDissRun, kTrueMaskRun, kFlowRunC,
                                                       kFlowRun, kRigidRun, kFlowRigidRun, kDenseRun}) {
    if (!t51.contains(v)) continue;
    const auto j = t51.at(v);
    if (j.empty()) continue;
    const DissTable51Row& dv = diss_row(v);
    rows.push_back({v, with_interval(j, "mse_all_px2", 2), num(dv.mse_all_px2),
                    num(j["mse_boundary_px2"].get<double>()), num(dv.mse_boundary_px2),
                    num(j["viewed_pct"].get<double>(), 1), num(dv.viewed_pct, 1), with_interval(j, "rmse_3d_mm", 1),
                    num(j["mse_surface_px2"].get<double>()), num(j["rmse_surface_mm"].get<double>(), 1),
                    std::to_string(j["lost_frames"].get<int>())});
  }
  if (!runs.empty()) {
    std::string names;
    for (const auto& r : runs) names += (names.empty() ? "`" : ", `") + r + "`";
    report.add_markdown("**Filtered run**: only the runs " + names + " were tracked (`--runs`).");
  }
  if (!motion.empty())
    report.add_markdown("**Filtered run**: only the `" + motion + "` sequences were tracked (`--motion " + motion +
                        "`); Table 5.1 is empty unless that motion is one of its four.");
  report.add_markdown(
      "## Table 5.1: textured shirt sequences (translate, scale, in-plane, out-of-plane)\n\n" +
      markdown_table({"energy", "MSE all [px²]", "[Diss]", "MSE boundary [px²]", "[Diss]", "viewed %", "[Diss]",
                      "RMSE 3-D [mm]", "MSE to surface [px²]", "RMSE to surface [mm]", "lost frames"},
                     rows) +
      "\n\nIn brackets: 95 % intervals by a bootstrap over articles (an article's sequences are one unit). "
      "MSE all / boundary / RMSE 3-D: each vertex against the true position of the garment point it "
      "was placed on in the first frame (the issue's definition; sliding along the cloth counts). "
      "MSE / RMSE to surface: each vertex against the nearest point of the true mesh, one reading of "
      "[Diss]'s \"distance from actual points in the simulated point cloud to the mesh vertices\" "
      "(sliding does not count). Frames marked lost are scored with the mesh the tracker reports: the "
      "last good mesh when it is frozen while lost ([Diss]), else the mesh tracked on through the loss. `" +
      std::string(kDissRun) +
      "`: every departure off (no translation prediction, fixed alpha = 4 and sigma_t = 0.15 m, one cut of the first "
      "frame, "
      "mu_d = the mesh's mean depth, pixel areas for the loss test, the table kept in the mask, the mesh "
      "frozen while lost, principal-axes placement, recovery by mask area alone). `" +
      std::string(kTrueMaskRun) +
      "`: the matched-features run (`S+D+C+B`) on the simulator's garment masks (an oracle for the segmentation). `" +
      std::string(kFlowRunC) + "`, `" + std::string(kFlowRun) +
      "` (beyond [Diss]): the correspondence term from a grid of points followed by optical flow "
      "(pyramidal Lucas-Kanade, forward-backward checked) instead of matched SIFT features. `" +
      std::string(kRigidRun) + "`, `" + std::string(kFlowRigidRun) +
      "` (beyond [Diss]): before minimising, the mesh is moved by a rigid motion fitted to the "
      "correspondences by RANSAC (the smoothness term does not resist rotation, so without it the mesh "
      "turns only part of the way). `" + std::string(kDenseRun) +
      "` (beyond [Diss]): the dense energy: every vertex seen in the previous frame gets a target from dense "
      "optical flow (DIS, forward-backward weighted) lifted with depth, point-to-plane depth, an as-rigid-as-possible "
      "term against the first frame's mesh beside [Diss]'s smoothness, minimised by Gauss-Newton after the rigid "
      "prediction. `clothsense track` runs `" + std::string(kDenseRun) + "` by default and `" +
      std::string(kDissRun) + "` with `--preset diss`.");
}

void write_regrasp(Report& report, const std::map<std::string, std::map<std::string, Score>>& regrasp) {
  if (!regrasp.empty()) {
    std::vector<std::vector<std::string>> grows;
    for (const auto& [name, by_texture] : regrasp)
      for (const auto& [texture, score] : by_texture) {
        const auto j = score.to_json();
        grows.push_back({name, texture, num(j["mse_all_px2"].get<double>()), num(j["mse_boundary_px2"].get<double>()),
                         num(j["rmse_3d_mm"].get<double>(), 1), num(j["mse_surface_px2"].get<double>()),
                         std::to_string(j["lost_frames"].get<int>()) + " / " + std::to_string(j["frames"].get<int>())});
      }
    report.add_markdown(
        "## Release and regrasp ([Diss §5.4.3, §5.5.5], Fig. 5.15): every regrasp sequence pooled\n\n" +
        markdown_table({"run", "texture", "MSE all [px²]", "MSE boundary [px²]", "RMSE 3-D [mm]",
                        "MSE to surface [px²]", "lost frames"},
                       grows) +
        "\n\nOne hand lets go, the garment hangs from the other (and drapes onto the table), the hand regrasps its "
        "corner and carries it back. `no reinit`: tracked through without reinitialising. `frozen while lost`, `axes "
        "placement`, `area recovery`, `with table`: the defaults with one departure of the reinitialisation switched "
        "back to [Diss] (the mesh held while lost; the canonical model turned by the data's principal axes and moved "
        "to its centroid; recovery by mask area alone; the table kept in the garment mask).");
  }
}

void write_every_sequence(Report& report, const nlohmann::json& sequences) {
  std::vector<std::vector<std::string>> srows;  // every sequence
  for (auto it = sequences.begin(); it != sequences.end(); ++it)
    for (auto jt = it.value().begin(); jt != it.value().end(); ++jt)
      srows.push_back({it.key(), jt.key(), num(jt.value()["mse_all_px2"].get<double>()),
                       num(jt.value()["mse_boundary_px2"].get<double>()),
                       num(jt.value()["viewed_pct"].get<double>(), 1), num(jt.value()["rmse_3d_mm"].get<double>(), 1),
                       num(jt.value()["mse_surface_px2"].get<double>()),
                       std::to_string(jt.value()["lost_frames"].get<int>())});
  report.add_markdown("## Every sequence\n\n" +
                      markdown_table({"sequence", "energy", "MSE all [px²]", "MSE boundary [px²]", "viewed %",
                                      "RMSE 3-D [mm]", "MSE to surface [px²]", "lost frames"},
                                     srows));
  report.add_markdown("Tracking speed: " + num(report.results["fps"].get<double>(), 1) +
                      " frames/s (segmentation, features and solve; wall time on a shared machine).");
}

void write_figures(Report& report, const PoseRuns& pr) {
  const auto& strip = pr.strip;
  const auto& curve_id = pr.curve_id;
  const auto& curve = pr.curve;
  const auto& regrasp_views = pr.regrasp_views;
  const auto& regrasp_captions = pr.regrasp_captions;
  if (!strip.empty())
    report.add_figure("pose_overlays.png", strip, "Mesh (S+D+C+B) on " + curve_id + ", Fig. 5.16 style");
  if (!curve.empty()) {
    LineChart chart;
    chart.title = "3-D RMSE per frame, " + curve_id;
    chart.x_label = "frame";
    chart.y_label = "RMSE [mm]";
    for (const auto& [name, ys] : curve) {
      LineSeries ls;
      ls.name = name;
      for (std::size_t i = 0; i < ys.size(); ++i) {
        ls.x.push_back(static_cast<double>(i));
        ls.y.push_back(ys[i]);
      }
      chart.series.push_back(ls);
    }
    report.add_figure("pose_error_per_frame.png", draw_line_chart(chart), "Error per frame per energy variant");
  }
  if (!regrasp_views.empty())
    report.add_figure("pose_regrasp.png", image_strip(regrasp_views, regrasp_captions),
                      "After release and regrasp, with and without reinitialisation (Fig. 5.15 style)");
}

}  // namespace

void run_pose_experiment(const ExperimentContext& ctx, const PoseExperimentOptions& options) {
  if (auto e = options.validate()) throw Error("experiment pose", *e);
  Report report("pose", run_info(ctx, options.to_json(), options.flags()));
  // Set-up: the track dataset, its sequences and the skin detectors.
  {
    // --runs names only runs that exist (those of a regrasp sequence, the longest list).
    Sequence any;
    any.motion = "regrasp";
    std::string known;
    std::set<std::string> names;
    for (const auto& [name, o] : runs_for(any)) names.insert(name), known += (known.empty() ? "" : ", ") + name;
    for (const auto& r : options.runs)
      if (!names.count(r)) throw Error("experiment pose", "--runs: unknown run '" + r + "' (runs: " + known + ")");
  }
  PoseData pd = load_pose_data(ctx, options, report);
  if (ctx.sharded()) return;  // the unsharded run writes the report
  report.config = config_json(options, pd);
  // Run and score: every run of every sequence.
  const auto t_track = Clock::now();
  const PoseRuns pr = track_all(ctx, options, pd);
  report.add_timing("track", std::chrono::duration<double>(Clock::now() - t_track).count());
  // Write.
  const nlohmann::json t51 = write_results(report, pr, ctx.seed);
  write_table_5_1(report, t51, options.motion, options.runs);
  write_regrasp(report, pr.regrasp);
  write_every_sequence(report, pr.sequences);
  write_figures(report, pr);
  report.write();
}

}  // namespace clothsense::experiments
