// Hanging classification kernels (DESIGN.md budgets): features of one 640×480 view (≤ 10 ms) and
// 1-NN of one view against 600 reference views (≤ 50 ms), on synthetic garment-like silhouettes.

#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/core/rng.hpp"

namespace {

namespace cls = clothsense::classification;

const cv::Scalar kBackdrop(235, 235, 235);

// A shirt-like polygon hanging from a grasp point, striped, on the plain backdrop; shape by seed.
cv::Mat garment_view(std::uint64_t seed) {
  clothsense::core::Rng rng(seed);
  cv::Mat img(480, 640, CV_8UC3, kBackdrop);
  const int cx = 320 + rng.uniform_int(-30, 30), top = 40 + rng.uniform_int(0, 20);
  const int w = rng.uniform_int(60, 160), h = rng.uniform_int(200, 380), flare = rng.uniform_int(0, 80);
  std::vector<cv::Point> poly = {{cx, top},
                                 {cx + w / 3, top + h / 4},
                                 {cx + w / 2 + flare, top + h / 2},
                                 {cx + w / 2, top + h},
                                 {cx - w / 2, top + h},
                                 {cx - w / 2 - flare / 2, top + h / 2},
                                 {cx - w / 4, top + h / 5}};
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8UC1);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  cv::Mat cloth(img.size(), CV_8UC3);
  const int period = rng.uniform_int(8, 24);
  for (int y = 0; y < cloth.rows; ++y)
    cloth.row(y).setTo((y / period) % 2 ? cv::Scalar(40, 60, 160) : cv::Scalar(90, 120, 200));
  cloth.copyTo(img, mask);
  for (int y = 0; y < img.rows; ++y)  // ±3 levels of sensor noise
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x)[1] = cv::saturate_cast<std::uint8_t>(img.at<cv::Vec3b>(y, x)[1] + rng.uniform_int(-3, 3));
  return img;
}

void BM_HangingViewFeatures(benchmark::State& state) {
  const cv::Mat img = garment_view(1);
  const cv::Mat background(img.size(), CV_8UC3, kBackdrop);
  std::size_t edges = 0;
  for (auto _ : state) {
    const auto f = cls::hanging_view_features(img, background);
    edges = f.silhouette_edges.size() + f.gray_edges.size();
    benchmark::DoNotOptimize(f.area_px);
  }
  state.counters["edge_px"] = static_cast<double>(edges);
}
BENCHMARK(BM_HangingViewFeatures)->Unit(benchmark::kMillisecond);

const cls::HangingDataset& references() {
  static const cls::HangingDataset refs = [] {
    cls::HangingDataset d;
    const cv::Mat background(480, 640, CV_8UC3, kBackdrop);
    for (int i = 0; i < 600; ++i) {
      d.labels.push_back({"v" + std::to_string(i), i / 20, i % 120 < 60 ? "pants" : "socks"});
      d.features.push_back(cls::hanging_view_features(garment_view(1000 + static_cast<std::uint64_t>(i)), background));
      d.color_files.emplace_back();
      d.background_files.emplace_back();
    }
    return d;
  }();
  return refs;
}

// range(0): index of the [Diss Table 3.3] test (4 = Combo A, 5 = Combo B, 2 = Binary Edges).
void BM_HangingNearestOf600(benchmark::State& state) {
  const cls::HangingTest& test = cls::hanging_tests()[static_cast<std::size_t>(state.range(0))];
  cls::HangingClassifierOptions o;
  o.test = test.key();
  // Normalisers of the order the dataset has (area [px], eccentricity, Hausdorff [px] ×2).
  const cls::HangingClassifier model(references(), o, cls::HangingFeatureVector{20000, 0.2, 120, 120});
  const cv::Mat background(480, 640, CV_8UC3, kBackdrop);
  const auto query = cls::hanging_view_features(garment_view(7), background);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict_image(query).score);
  state.SetLabel(test.name);
}
BENCHMARK(BM_HangingNearestOf600)->Arg(4)->Arg(5)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// The defaults' method (shape_svm: SVMs plus the Binary Edges 1-NN term): one view's prediction from a
// model of the 600 views (features not included: BM_HangingViewFeatures), and its training (once,
// outside the loop, counter train_s).
void BM_HangingShapeSvmOf600(benchmark::State& state) {
  cls::HangingClassifierOptions o;
  o.test = cls::kHangingShapeSvm;
  const auto t0 = std::chrono::steady_clock::now();
  const cls::HangingClassifier model(references(), o);
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const cv::Mat background(480, 640, CV_8UC3, kBackdrop);
  const auto query = cls::hanging_view_features(garment_view(7), background);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict_image(query).score);
  state.counters["train_s"] = train_s;
}
BENCHMARK(BM_HangingShapeSvmOf600)->Unit(benchmark::kMillisecond);

}  // namespace
