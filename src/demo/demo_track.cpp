// `clothsense demo`, stage 6: two hands hold a shirt up by its top corners and move it (translate, scale, in-plane
// and out-of-plane rotation, release and regrasp, [Diss §5.5]); the mesh tracker [Diss ch. 5] follows its shape in
// the RGB-D video of a camera facing it. Uses the tracker's public API only (tracking/mesh_tracker.hpp).

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/groundtruth/true_surface.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"
#include "clothsense/tracking/tracking_mesh.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

namespace {

using Clock = std::chrono::steady_clock;

simulation::WorldCameraOptions track_camera_options() {
  simulation::WorldCameraOptions co;
  co.render.threads = 2;
  co.scene.back_wall = true;  // a lab wall behind the held article, as the track sequences
  co.scene.back_wall_y_m = 1.5;
  return co;
}

}  // namespace

std::shared_ptr<const segmentation::SkinDetector> train_skin_detector(
    const simulation::Garment& shirt, std::uint64_t seed, const DemoOptions& o,
    const std::vector<std::pair<cv::Mat, cv::Mat>>& garment_views, std::uint64_t* pixels) {
  simulation::SceneOptions so;
  so.settle.max_time_s = o.settle_max_time_s;
  simulation::HoldOptions hold;
  hold.phase_s = o.hold_keyframe_dt_s;  // a short hold: a few poses of the hands are enough
  hold.keyframe_dt_s = o.hold_keyframe_dt_s;
  simulation::HoldResult hr = simulation::hold_scene(shirt, core::derive_seed(seed, 1), so, hold);
  const Eigen::Vector3d target(0.0, 0.0, hold.hold_height_m - 0.5 * shirt.height_m);
  const Eigen::Isometry3d T = simulation::look_at(hold.camera_position_m, target);
  const simulation::WorldCameras cams(track_camera_options());
  core::Rng rng(core::derive_seed(seed, 2));
  auto d = std::make_shared<segmentation::SkinDetector>();
  for (std::size_t k = 0; k < hr.keyframes.size(); k += 2) {
    const simulation::HoldKeyframe& kf = hr.keyframes[k];
    hr.scene.world.set_garment_positions(0, kf.positions);
    std::vector<simulation::HandPose> hands;
    for (const simulation::HandPose& h : kf.hands)
      if (h.holding) hands.push_back(h);
    const simulation::RgbdCapture c = cams.capture_rgbd(hr.scene.world, T, rng, hands);
    d->add_training_image(c.frame.color, c.mask == simulation::kMaskSkin, c.mask > 0);
  }
  for (const auto& [color, silhouette] : garment_views)
    d->add_training_image(color, cv::Mat::zeros(color.size(), CV_8U), silhouette);
  if (pixels) *pixels = d->skin_samples();
  if (!d->trained()) return nullptr;
  return d;
}

TrackingOutcome track_held_shirt(const simulation::Garment& shirt, std::uint64_t seed, const DemoOptions& o,
                                 std::shared_ptr<const segmentation::SkinDetector> skin,
                                 const core::ProgressFn& progress) {
  TrackingOutcome out;
  out.garment_category = core::category_name(shirt.category);
  simulation::SceneOptions so;
  so.settle.max_time_s = o.settle_max_time_s;
  simulation::HoldOptions hold;
  hold.phase_s = o.hold_phase_s;
  hold.keyframe_dt_s = o.hold_keyframe_dt_s;
  core::report(progress, "holding the shirt up", 0, 1);
  simulation::HoldResult hr = simulation::hold_scene(shirt, core::derive_seed(seed, 1), so, hold);
  simulation::ClothWorld& world = hr.scene.world;
  const Eigen::Vector3d target(0.0, 0.0, hold.hold_height_m - 0.5 * shirt.height_m);
  const Eigen::Isometry3d T = simulation::look_at(hold.camera_position_m, target);
  const Eigen::Isometry3d T_cw = T.inverse();
  const simulation::WorldCameras cams(track_camera_options());
  core::Rng rng(core::derive_seed(seed, 2));

  std::optional<tracking::MeshTracker> tracker, tracker_true_mask;
  long long garment_px = 0, garment_skin_px = 0;
  const std::size_t n = hr.keyframes.size();
  double track_s = 0;
  const std::vector<std::size_t> shown = {0, n / 4, n / 2, (3 * n) / 4, n - 1};
  for (std::size_t k = 0; k < n; ++k) {
    core::report(progress, "tracking the held shirt", k, n);
    const simulation::HoldKeyframe& kf = hr.keyframes[k];
    world.set_garment_positions(0, kf.positions);
    std::vector<simulation::HandPose> hands;
    for (const simulation::HandPose& h : kf.hands)
      if (h.holding) hands.push_back(h);
    const simulation::RgbdCapture c = cams.capture_rgbd(world, T, rng, hands);
    const auto t0 = Clock::now();
    std::optional<tracking::TrackFrameResult> first;
    if (!tracker) {
      // The tracker's defaults (S+D+C+B with the dense energy, beyond [Diss]); mu_d from the image centre without the table (the camera faces the held
      // garment, as in the pose experiment); the skin detector adapted to the first frame (a departure).
      tracking::TrackerStartOptions start;
      start.adapt_skin_weight = 4;
      tracking::TrackerStart started = tracking::MeshTracker::start(c.frame, tracking::TrackerOptions(), skin, start);
      if (!started.tracker) break;  // nothing to track: reported as mesh_created = false
      tracker.emplace(std::move(*started.tracker));
      skin = tracker->skin();
      out.mesh_created = true;
      out.vertices = static_cast<int>(tracker->mesh().vertices.cols());
      first = std::move(started.first);
    }
    const tracking::TrackFrameResult r = first ? std::move(*first) : tracker->track(c.frame);
    track_s += std::chrono::duration<double>(Clock::now() - t0).count();
    const cv::Mat true_mask = c.mask == simulation::garment_mask_id(0);
    if (skin) {
      garment_px += cv::countNonZero(true_mask);
      garment_skin_px += cv::countNonZero(true_mask & skin->detect(c.frame.color));
    }
    if (!tracker_true_mask) {
      if (const auto m = tracking::generate_mesh(true_mask, c.frame.depth_m, c.frame.camera))
        tracker_true_mask.emplace(*m, tracker->options());  // the mask is given: no segmentation, no skin
    }
    ++out.frames;
    if (r.lost) ++out.lost_frames;
    out.phases.push_back(kf.phase);
    out.visible_fraction.push_back(r.visible_fraction);
    const core::Mesh garment = world.garment_mesh(0);
    std::vector<Eigen::Vector3d> tv;
    tv.reserve(garment.vertices.size());
    for (const auto& p : garment.vertices) tv.push_back(T_cw * p.cast<double>());
    const groundtruth::TrueSurface surface(std::move(tv), garment.faces, "the held shirt's mesh");
    out.surface_error_mm.push_back(1000.0 * groundtruth::surface_rms_m(r.vertices, surface));
    const bool show = std::find(shown.begin(), shown.end(), k) != shown.end() &&
                      (out.overlay_frames.empty() || out.overlay_frames.back() != static_cast<int>(k));
    if (tracker_true_mask) {
      const tracking::TrackFrameResult rt = tracker_true_mask->track(c.frame, true_mask);
      if (rt.lost) ++out.lost_frames_true_mask;
      out.surface_error_true_mask_mm.push_back(1000.0 * groundtruth::surface_rms_m(rt.vertices, surface));
      if (show)
        out.overlays_true_mask.push_back(
            tracking::draw_mesh_overlay(c.frame.color, tracker_true_mask->mesh(), rt.vertices, c.frame.camera,
                                        rt.lost ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 160, 0)));
    }
    if (show) {
      out.overlays.push_back(tracking::draw_mesh_overlay(c.frame.color, tracker->mesh(), r.vertices, c.frame.camera,
                                                         r.lost ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 80, 0)));
      out.overlay_frames.push_back(static_cast<int>(k));
    }
  }
  core::report(progress, "tracking the held shirt", n, n);
  out.fps = track_s > 0 ? out.frames / track_s : 0;
  out.garment_taken_for_skin = garment_px > 0 ? double(garment_skin_px) / double(garment_px) : 0.0;
  return out;
}

}  // namespace clothsense::demo
