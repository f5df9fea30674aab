// Cloth simulator speed: wall time per simulated second (DESIGN.md budget: ≤ 0.25 s wall per
// simulated second for a 2.5k-particle garment settling on the table, one core, i.e. 4x real time).
// cpu_per_sim_s: the same in process CPU time, which other work on a shared machine disturbs less.

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"

namespace cs = clothsense::simulation;
using clothsense::core::Category;

namespace {
/// A long-sleeve shirt with about `target` particles (rest spacing found by bisection).
cs::Garment garment_with_particles(std::size_t target, std::uint64_t seed, double layer_separation_m = 0) {
  double lo = 0.008, hi = 0.06;
  cs::GarmentOptions o;
  o.texture_px_per_m = 100;
  o.layer_separation_m = layer_separation_m;
  for (int it = 0; it < 12; ++it) {
    o.rest_spacing_m = 0.5 * (lo + hi);
    const std::size_t n = cs::make_garment(Category::kLongSleeveShirt, seed, o).particle_count();
    (n > target ? lo : hi) = o.rest_spacing_m;
  }
  return cs::make_garment(Category::kLongSleeveShirt, seed, o);
}
}  // namespace

// One garment falling 20 cm tilted onto the table and settling: 1 s of simulated time per iteration.
// Second argument: thin layers' thickness in µm (ClothOptions::layer_thickness_m; 0 = particle-particle cloth, one
// spacing thick), the garment built at it; third: 1 = with edge-edge contacts (ClothOptions::layer_edge_contacts).
static void BM_GarmentSettlingOnTable(benchmark::State& state) {
  const double thickness_m = 1e-6 * static_cast<double>(state.range(1));
  const cs::Garment g = garment_with_particles(static_cast<std::size_t>(state.range(0)), 1, thickness_m);
  cs::ClothOptions options;
  options.layer_thickness_m = thickness_m;
  options.layer_edge_contacts = state.range(2) != 0;
  double sim_s = 0, wall_s = 0, cpu_s = 0;
  for (auto _ : state) {
    state.PauseTiming();
    cs::ClothWorld w(options);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 0.2);
    T.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
    w.add_garment(g, T);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    w.simulate(1.0);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    sim_s += w.time_s();
    benchmark::DoNotOptimize(w.garment_positions(0).data());
  }
  state.counters["particles"] = static_cast<double>(g.particle_count());
  state.counters["wall_per_sim_s"] = wall_s / sim_s;
  state.counters["cpu_per_sim_s"] = cpu_s / sim_s;
}
BENCHMARK(BM_GarmentSettlingOnTable)
    ->Args({1000, 0, 0})
    ->Args({2500, 0, 0})
    ->Args({2500, 2000, 0})
    ->Args({2500, 2000, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// A quick-mode lying-dataset drop: ~1k-particle garment, hang, release, settle.
static void BM_QuickDrop(benchmark::State& state) {
  const cs::Garment g = garment_with_particles(1000, 2);
  double sim_s = 0, wall_s = 0, cpu_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const cs::Scene s = cs::drop_scene(g, 2);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    sim_s += s.simulated_s;
  }
  state.counters["particles"] = static_cast<double>(g.particle_count());
  state.counters["simulated_s"] = sim_s / static_cast<double>(state.iterations());
  state.counters["wall_per_sim_s"] = wall_s / sim_s;
  state.counters["cpu_per_sim_s"] = cpu_s / sim_s;
}
BENCHMARK(BM_QuickDrop)->Unit(benchmark::kMillisecond)->Iterations(2);

// Six garments dropped one after another on one spot (self- and garment-garment collision).
static void BM_SixGarmentPile(benchmark::State& state) {
  cs::GarmentOptions o;
  o.rest_spacing_m = 0.025;
  o.texture_px_per_m = 100;
  std::vector<cs::Garment> gs;
  const Category cats[] = {Category::kShortSleeveShirt, Category::kPants, Category::kCloth,
                           Category::kDress, Category::kShorts, Category::kJacket};
  for (int k = 0; k < 6; ++k) gs.push_back(cs::make_garment(cats[k], static_cast<std::uint64_t>(k + 1), o));
  std::size_t particles = 0;
  for (const auto& g : gs) particles += g.particle_count();
  double sim_s = 0, wall_s = 0, cpu_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const cs::Scene s = cs::pile_scene(gs, 3);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_s += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    sim_s += s.simulated_s;
  }
  state.counters["particles"] = static_cast<double>(particles);
  state.counters["simulated_s"] = sim_s / static_cast<double>(state.iterations());
  state.counters["wall_per_sim_s"] = wall_s / sim_s;
  state.counters["cpu_per_sim_s"] = cpu_s / sim_s;
}
BENCHMARK(BM_SixGarmentPile)->Unit(benchmark::kMillisecond)->Iterations(1);
