// Renderer and dataset benchmarks (issue 4): one 640×480 RGB-D frame of a 6-garment pile, and the
// time to generate the quick and (estimated from a sample) the full `lying` dataset.
//
//   cmake -S . -B build -DCLOTHSENSE_BUILD_BENCH=ON && cmake --build build --target clothsense_bench_render
//   build/bench/clothsense_bench_render --benchmark_filter=Pile       # render kernels (threads:1 is the budget)
//   build/bench/clothsense_bench_render --benchmark_filter=Lying      # dataset generation (minutes)

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "clothsense/core/clothing.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/sensor_rig.hpp"

namespace cs = clothsense;
namespace sim = clothsense::simulation;
namespace fs = std::filesystem;

namespace {

// Six full-resolution garments (rest spacing 2 cm) stacked on the table in their flat poses,
// rotated and shifted: the render cost depends on triangles and covered pixels, not on the physics
// that would have made the pile, so no simulation is run here.
const sim::ClothWorld& six_garment_pile() {
  static const sim::ClothWorld world = [] {
    sim::ClothWorld w;
    const cs::core::Category cats[6] = {cs::core::Category::kShortSleeveShirt, cs::core::Category::kPants,
                                        cs::core::Category::kCloth,            cs::core::Category::kShorts,
                                        cs::core::Category::kLongSleeveShirt,  cs::core::Category::kDress};
    for (int i = 0; i < 6; ++i) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(0.9 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = Eigen::Vector3d(0.08 * std::cos(2.0 * i), 0.06 * std::sin(2.0 * i), 0.01 * (i + 1));
      w.add_garment(sim::make_garment(cats[i], 100 + i), T);
    }
    return w;
  }();
  return world;
}

// The budget (DESIGN.md: render + Kinect model of a 6-garment pile ≤ 15 ms CPU) is CPU time on one
// core: the kernels run with RenderOptions::threads = 1 and 2 (Arg "threads"); at 1 thread real time
// is the CPU time.
// The captures keep what a sensor stream needs (truth_outputs = kRenderSensor: colour, depth, mask, normals),
// not the per-pixel hit images of ground-truth lookups; BM_PileRenderOnly renders everything.
sim::WorldCameraOptions with_threads(std::int64_t threads) {
  sim::WorldCameraOptions o;
  o.render.threads = static_cast<int>(threads);
  o.truth_outputs = sim::kRenderSensor;
  return o;
}

void BM_PileRgbdFrame(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(state.range(0)));
  const auto& world = six_garment_pile();
  cs::core::Rng rng(1);
  std::size_t tris = 0;
  for (int g = 0; g < world.garment_count(); ++g) tris += world.garment_mesh(g).faces.size();
  for (auto _ : state) benchmark::DoNotOptimize(cams.capture_overhead_rgbd(world, rng));
  state.counters["garment_triangles"] = static_cast<double>(tris);
}
BENCHMARK(BM_PileRgbdFrame)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same frame with the primary hits ray cast through Embree's BVH (RenderOptions::primary = kRayCast) instead of
// rasterised: the two ways side by side in one run.
void BM_PileRgbdFrameRayCast(benchmark::State& state) {
  sim::WorldCameraOptions o = with_threads(state.range(0));
  o.render.primary = sim::PrimaryVisibility::kRayCast;
  const sim::WorldCameras cams(o);
  const auto& world = six_garment_pile();
  cs::core::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(cams.capture_overhead_rgbd(world, rng));
}
BENCHMARK(BM_PileRgbdFrameRayCast)->ArgName("threads")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same frame of a pile whose geometry changes every frame (three piles in turn, more than the renderer keeps
// BVHs of): every frame builds its BVH, as a frame of a moving pile does. BM_PileRgbdFrame renders one resting pile,
// whose BVH the renderer builds once.
void BM_PileRgbdFrameNewGeometry(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(state.range(0)));
  std::vector<sim::ClothWorld> piles(3, six_garment_pile());
  for (int k = 1; k < 3; ++k) {
    for (int g = 0; g < piles[k].garment_count(); ++g) {
      std::vector<Eigen::Vector3f> p = piles[k].garment_positions(g);
      for (auto& v : p) v.x() += 0.001f * static_cast<float>(k);  // 1 mm, 2 mm along x
      piles[k].set_garment_positions(g, p);
    }
  }
  cs::core::Rng rng(1);
  std::size_t frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(cams.capture_overhead_rgbd(piles[frame++ % 3], rng));
}
BENCHMARK(BM_PileRgbdFrameNewGeometry)->ArgName("threads")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PileRenderOnly(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(state.range(0)));
  const sim::RenderScene scene = sim::scene_from_world(six_garment_pile());
  for (auto _ : state)
    benchmark::DoNotOptimize(cams.renderer().render(scene, cams.options().kinect.camera, cams.overhead_rgbd_pose()));
}
BENCHMARK(BM_PileRenderOnly)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The split of a sensor render by output: depth alone (ray cast and refinement), depth and the viewing angle
// (adds the normals), and the sensor set (adds colour: texture reads and shading, and the mask).
void BM_PileRenderOutputs(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(1));
  const sim::RenderScene scene = sim::scene_from_world(six_garment_pile());
  const auto outputs = static_cast<sim::RenderOutputSet>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        cams.renderer().render(scene, cams.options().kinect.camera, cams.overhead_rgbd_pose(), outputs));
}
BENCHMARK(BM_PileRenderOutputs)
    ->ArgName("outputs")
    ->Arg(sim::kRenderDepth)
    ->Arg(sim::kRenderDepth | sim::kRenderViewCos)
    ->Arg(sim::kRenderSensor)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The Kinect model alone (depth noise, holes, quantisation, colour noise) on a prepared render.
void BM_PileKinectModel(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(1));
  const sim::RenderScene scene = sim::scene_from_world(six_garment_pile());
  const sim::RenderOutput truth = cams.renderer().render(scene, cams.options().kinect.camera, cams.overhead_rgbd_pose());
  cs::core::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(sim::kinect_frame(truth, cams.options().kinect, rng));
}
BENCHMARK(BM_PileKinectModel)->Unit(benchmark::kMillisecond)->UseRealTime();

// The world → render scene conversion every capture starts with (meshes, table, floor).
void BM_PileSceneFromWorld(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(sim::scene_from_world(six_garment_pile()));
}
BENCHMARK(BM_PileSceneFromWorld)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PileOverheadStereoAndRgbd(benchmark::State& state) {
  const sim::WorldCameras cams(with_threads(state.range(0)));
  cs::core::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(cams.capture_overhead(six_garment_pile(), rng));
}
BENCHMARK(BM_PileOverheadStereoAndRgbd)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

std::string bench_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("clothsense_bench_" + name);
  fs::remove_all(d);
  return d.string();
}

void BM_GenerateLyingQuick(benchmark::State& state) {
  for (auto _ : state) {
    sim::DatasetOptions o;
    o.out_dir = bench_dir("lying_quick");
    o.quick = true;
    benchmark::DoNotOptimize(sim::generate_lying_dataset(o));
  }
}
BENCHMARK(BM_GenerateLyingQuick)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The full set is 202 articles × 5 instances (1010 simulations). The sample makes one article of
// each of the seven lying categories with all 5 instances at full resolution, times each article,
// and extrapolates with Table 3.1's counts: T_full ≈ Σ_c n_c · t_c.
void BM_GenerateLyingFullEstimate(benchmark::State& state) {
  for (auto _ : state) {
    sim::DatasetOptions o;
    o.out_dir = bench_dir("lying_sample");
    o.count = 7;  // one article per category, in lying_categories() order
    std::vector<double> unit_end_s;
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t last_done = 0;
    o.progress = [&](const cs::core::Progress& p) {
      if (p.done > last_done) {
        last_done = p.done;
        unit_end_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    };
    sim::generate_lying_dataset(o);
    const auto& counts = cs::core::lying_category_article_counts();
    double estimate = 0, sample = unit_end_s.empty() ? 0 : unit_end_s.back();
    for (std::size_t c = 0; c < counts.size() && 5 * c + 4 < unit_end_s.size(); ++c) {
      const double start = c == 0 ? 0.0 : unit_end_s[5 * c - 1];
      const double t_c = unit_end_s[5 * c + 4] - start;
      estimate += counts[c] * t_c;
      state.counters["article_s_" + cs::core::lying_categories()[c]] = t_c;
    }
    state.counters["sample_35_units_s"] = sample;
    state.counters["full_estimate_s"] = estimate;
  }
}
BENCHMARK(BM_GenerateLyingFullEstimate)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
