// Unfolding: one plan from a 640x480 height image (Unfolding issue; DESIGN.md budget <= 20 ms).
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/rng.hpp"
#include "clothsense/groundtruth/table_observation.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/flap_planner.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"

namespace {

using namespace clothsense;

// A crumpled washcloth 1 m under a Kinect-class camera: a 30 cm square (~160 px) turned 20°, one
// layer of 6 mm, a folded-back corner (two layers), a few seeded bumps up to 4 cm, 1 mm noise.
unfolding::HeightImage crumpled_cloth(std::uint64_t seed) {
  core::Rng rng(seed);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  const cv::RotatedRect r({320, 240}, {160, 160}, 20);
  cv::Point2f c[4];
  r.points(c);
  std::vector<cv::Point> poly(c, c + 4);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, 255);
  cv::Mat h(480, 640, CV_32F, cv::Scalar(0.006f));
  cv::Mat flap = cv::Mat::zeros(480, 640, CV_8U);
  cv::fillPoly(flap, std::vector<std::vector<cv::Point>>{{poly[0], (poly[0] + poly[1]) / 2, (poly[0] + poly[3]) / 2}}, 255);
  h.setTo(0.012f, flap);
  for (int b = 0; b < 5; ++b) {
    const double bx = rng.uniform(260, 380), by = rng.uniform(180, 300), s = rng.uniform(8, 20), a = rng.uniform(0.01, 0.04);
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        h.at<float>(y, x) += static_cast<float>(a * std::exp(-((x - bx) * (x - bx) + (y - by) * (y - by)) / (2 * s * s)));
  }
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) h.at<float>(y, x) += static_cast<float>(rng.normal(0, 0.001));
  unfolding::HeightImage img;
  img.height_m = h;
  img.cloth_mask = mask;
  img.height_m.setTo(0.0f, ~mask);
  img.view = unfolding::TableView::overhead(core::Camera::kinect(), 1.0);
  return img;
}

void BM_PlanPhase2(benchmark::State& state) {
  const auto img = crumpled_cloth(1);
  const unfolding::UnfoldOptions o;
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(unfolding::plan_phase2(img, ++seed, o));
}
BENCHMARK(BM_PlanPhase2)->Unit(benchmark::kMillisecond);

// The default planner (issue 19's budget: one plan <= 20 ms at 640x480).
void BM_PlanFlap(benchmark::State& state) {
  const auto img = crumpled_cloth(1);
  const unfolding::UnfoldOptions o;
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(unfolding::plan_flap(img, ++seed, o));
}
BENCHMARK(BM_PlanFlap)->Unit(benchmark::kMillisecond);

// The simulated overhead Kinect (at 1.5 m, the unfolding experiment's for its towel and T-shirt) over a seeded start
// of a 2 cm T-shirt (arg 0: crumpled, 1: folded twice) or towel (2: crumpled, 3: folded twice).
unfolding::HeightImage simulated_start(int which) {
  simulation::GarmentOptions go;
  go.rest_spacing_m = 0.02;
  const simulation::Garment g =
      simulation::make_garment(which < 2 ? core::Category::kShortSleeveShirt : core::Category::kCloth, 7, go);
  const simulation::Scene s =
      which % 2 == 0 ? simulation::crumple_scene(g, 3) : simulation::fold_twice_scene(g, 3);
  simulation::WorldCameraOptions co;
  co.overhead_position_m = {0.0, 0.0, 1.5};
  const simulation::WorldCameras cams(co);
  core::Rng rng(5);
  return groundtruth::observe_cloth_on_table(s.world, cams, rng);
}

// The default planner on simulated starts (issue 19's budget: one plan <= 20 ms at 640x480).
void BM_PlanFlapSimulated(benchmark::State& state) {
  const auto img = simulated_start(static_cast<int>(state.range(0)));
  unfolding::UnfoldOptions o;
  o.pc_flat_mu_m = state.range(0) < 2 ? 0.03 : 0.01;  // the experiment's: half a layer above the flat spread's top
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(unfolding::plan_flap(img, ++seed, o));
}
BENCHMARK(BM_PlanFlapSimulated)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_PlanPhase1(benchmark::State& state) {
  const auto img = crumpled_cloth(1);
  const unfolding::UnfoldOptions o;
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(unfolding::plan_phase1(img, (k++) % 8, o));
}
BENCHMARK(BM_PlanPhase1)->Unit(benchmark::kMillisecond);

void BM_PcFlatAndCoverage(benchmark::State& state) {
  const auto img = crumpled_cloth(1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(unfolding::pc_flat(img, 0.008));
    benchmark::DoNotOptimize(unfolding::coverage_m2(img));
  }
}
BENCHMARK(BM_PcFlatAndCoverage)->Unit(benchmark::kMillisecond);

}  // namespace
