// Tracking one 640x480 frame with ~500 vertices, segmentation and features included (DESIGN.md budget:
// <= 33 ms, the sensor's 30 Hz), and each stage on its own. The frames are an analytic render of a textured
// sheet 0.9 m from the camera moving 3 mm between frames.
#include <benchmark/benchmark.h>

#include "../tests/tracking/textured_plane_scene.hpp"
#include "clothsense/segmentation/depth_graph_cut.hpp"
#include "clothsense/tracking/mesh_tracker.hpp"

namespace {
using namespace clothsense;

struct Frames {
  core::RgbdFrame a, b;
  cv::Mat mask;
  tracking::TrackingMesh mesh;
  Frames() {
    test::PlaneScene scene;
    scene.width_m = 0.50;
    scene.height_m = 0.40;
    scene.texture = test::PlaneScene::random_texture(7, 500, 400);
    test::PlanePose pose;
    pose.centre_m = {0, 0, 0.9};
    a = scene.render(pose);
    pose.centre_m.x() += 0.003;
    b = scene.render(pose);
    tracking::GarmentSegmentationOptions so;
    mask = tracking::segment_garment(a, nullptr, so, 0.9);
    tracking::MeshGeneratorOptions mo;
    mo.edge_px = 13;
    mesh = *tracking::generate_mesh(mask, a.depth_m, a.camera, mo);
  }
};
const Frames& frames() {
  static const Frames f;
  return f;
}

tracking::TrackerOptions options() {
  tracking::TrackerOptions o;
  o.segmentation.first_frame_mu_d_m = 0.9;
  return o;
}

// The whole per-frame work, as MeshTracker::track does it, with per-stage counters.
void BM_TrackFrame(benchmark::State& state) {
  const Frames& f = frames();
  tracking::TrackerOptions o = options();
  o.segmentation.roi_margin_px = static_cast<int>(state.range(0));
  o.correspondence_source =
      state.range(1) == 0 ? tracking::CorrespondenceSource::kFeatures : tracking::CorrespondenceSource::kFlow;
  o.dense.enabled = state.range(1) == 2;
  tracking::MeshTracker tracker(f.mesh, o);
  tracker.track(f.a);
  tracking::StageTimes sum;
  int n = 0, iterations = 0, correspondences = 0;
  bool flip = true;
  for (auto _ : state) {
    const auto r = tracker.track(flip ? f.b : f.a);
    flip = !flip;
    sum.segmentation_ms += r.times.segmentation_ms;
    sum.features_ms += r.times.features_ms;
    sum.matching_ms += r.times.matching_ms;
    sum.solve_ms += r.times.solve_ms;
    iterations += r.iterations;
    correspondences += r.correspondences;
    ++n;
  }
  state.counters["vertices"] = f.mesh.size();
  state.counters["segmentation_ms"] = sum.segmentation_ms / n;
  state.counters["features_ms"] = sum.features_ms / n;
  state.counters["matching_ms"] = sum.matching_ms / n;
  state.counters["solve_ms"] = sum.solve_ms / n;
  state.counters["iterations"] = static_cast<double>(iterations) / n;
  state.counters["correspondences"] = static_cast<double>(correspondences) / n;
}
// Args: roi_margin_px, flow (0 = matched SIFT features [Diss], 1 = optical-flow correspondences, 2 = the dense
// energy: DIS flow, point-to-plane, ARAP, Gauss-Newton).
BENCHMARK(BM_TrackFrame)
    ->Args({48, 0})
    ->Args({0, 0})
    ->Args({48, 1})
    ->Args({48, 2})
    ->ArgNames({"roi_margin_px", "flow"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_GraphCut(benchmark::State& state) {
  const Frames& f = frames();
  segmentation::DepthGraphCutOptions o;
  o.mu_d_m = 0.9;
  o.downsample = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(segmentation::depth_graph_cut(f.a.color, f.a.depth_m, cv::Mat(), o));
}
BENCHMARK(BM_GraphCut)->Arg(1)->Arg(2)->ArgName("downsample")->Unit(benchmark::kMillisecond);

void BM_Features(benchmark::State& state) {
  const Frames& f = frames();
  const auto det = tracking::make_feature_detector(state.range(0) == 0 ? tracking::FeatureKind::kSift
                                                                       : tracking::FeatureKind::kOrb, 600);
  std::size_t n = 0;
  for (auto _ : state) n = det->detect(f.a.color, f.mask).size();
  state.counters["features"] = static_cast<double>(n);
  state.SetLabel(det->name());
}
BENCHMARK(BM_Features)->Arg(0)->Arg(1)->ArgName("orb")->Unit(benchmark::kMillisecond);

void BM_FactoriseKPlusAlphaI(benchmark::State& state) {
  const Frames& f = frames();
  for (auto _ : state) benchmark::DoNotOptimize(tracking::MeshTracker(f.mesh, options()));
  state.counters["vertices"] = f.mesh.size();
}
BENCHMARK(BM_FactoriseKPlusAlphaI)->Unit(benchmark::kMillisecond);

// Several runs of one video, as the pose experiment tracks each sequence (features S+D+C+B and S+D+C, S+D+B,
// [Diss]'s preset, flow, dense): without and with a FrameCache shared by the runs (the same results).
void BM_RunsOfOneVideo(benchmark::State& state) {
  test::PlaneScene scene;
  scene.width_m = 0.50;
  scene.height_m = 0.40;
  scene.texture = test::PlaneScene::random_texture(7, 500, 400);
  std::vector<core::RgbdFrame> video;
  for (int t = 0; t < 6; ++t) {
    test::PlanePose pose;
    pose.centre_m = {0.003 * t, 0, 0.9};
    video.push_back(scene.render(pose));
  }
  std::vector<tracking::TrackerOptions> runs;
  for (const char* v : {"S+D+C+B", "S+D+C", "S+D+B"}) {
    tracking::TrackerOptions o;
    o.dense.enabled = false;
    o.predict_rigid = false;
    o.correspondence_source = tracking::CorrespondenceSource::kFeatures;
    o.variant = tracking::EnergyVariant::parse(v);
    runs.push_back(o);
  }
  runs.push_back(tracking::TrackerOptions::diss());
  runs.push_back(tracking::TrackerOptions{});
  runs.back().dense.enabled = false;
  runs.push_back(tracking::TrackerOptions{});
  for (auto _ : state) {
    const auto cache = state.range(0) ? std::make_shared<tracking::FrameCache>() : nullptr;
    for (const auto& o : runs) {
      tracking::TrackerStartOptions so;
      so.cache = cache;
      auto started = tracking::MeshTracker::start(video[0], o, nullptr, so);
      for (std::size_t t = 1; t < video.size(); ++t) benchmark::DoNotOptimize(started.tracker->track(video[t]));
    }
  }
  state.counters["runs"] = static_cast<double>(runs.size());
  state.counters["frames"] = static_cast<double>(video.size());
}
BENCHMARK(BM_RunsOfOneVideo)->Arg(0)->Arg(1)->ArgName("cache")->Unit(benchmark::kMillisecond);

}  // namespace
