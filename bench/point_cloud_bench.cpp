// Depth → point cloud at several resolutions (Foundation issue; DESIGN.md budgets).
#include <benchmark/benchmark.h>

#include "clothsense/core/point_cloud.hpp"
#include "clothsense/core/rng.hpp"

namespace {

cv::Mat noisy_depth(int w, int h) {
  clothsense::core::Rng rng(1);
  cv::Mat d(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = rng.bernoulli(0.05) ? 0.0f : static_cast<float>(rng.uniform(0.8, 1.5));
  return d;
}

void BM_BackProjectUnorganised(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = w * 3 / 4;
  const auto cam = clothsense::core::Camera::kinect().scaled(w / 640.0);
  const cv::Mat d = noisy_depth(w, h);
  const cv::Mat color(h, w, CV_8UC3, cv::Scalar(1, 2, 3));
  for (auto _ : state) benchmark::DoNotOptimize(clothsense::core::back_project(d, cam, color));
  state.SetItemsProcessed(state.iterations() * w * h);
}
BENCHMARK(BM_BackProjectUnorganised)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

void BM_BackProjectOrganised(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = w * 3 / 4;
  const auto cam = clothsense::core::Camera::kinect().scaled(w / 640.0);
  const cv::Mat d = noisy_depth(w, h);
  for (auto _ : state) benchmark::DoNotOptimize(clothsense::core::back_project_organised(d, cam));
  state.SetItemsProcessed(state.iterations() * w * h);
}
BENCHMARK(BM_BackProjectOrganised)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

}  // namespace
