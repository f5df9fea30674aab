// Pile analysis of [Diss §3.2] on a 640x480 stereo pair (segmentation + stereo + top region + grasp point), budget
// <= 50 ms (DESIGN.md), beside the defaults, the RGB-D path on the same scene, its parts and OpenCV's StereoBM.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/rng.hpp"
#include "clothsense/isolation/pile_analysis.hpp"
#include "clothsense/segmentation/graph_segmentation.hpp"
#include "clothsense/stereo/block_matching.hpp"

namespace {

using namespace clothsense;

/// A 640x480 pair in the simulated rig's range (fx = 525, B = 0.1 m, camera 1.1 m up: table at d = 48 px): a
/// textured table and five textured coloured items pasted at disparities 50..56, right image with a gain of 1.18.
struct Pair {
  cv::Mat left, right;
  stereo::StereoCalibration calib;
};

Pair make_pair() {
  const int W = 640, H = 480;
  core::Rng rng(7);
  cv::Mat tex(H, W + 80, CV_8UC3);
  for (int y = 0; y < tex.rows; ++y)
    for (int x = 0; x < tex.cols; ++x)
      for (int k = 0; k < 3; ++k) tex.at<cv::Vec3b>(y, x)[k] = static_cast<uchar>(rng.uniform_int(0, 60));
  cv::GaussianBlur(tex, tex, cv::Size(3, 3), 0.8);
  cv::Mat disp(H, W + 80, CV_32S, cv::Scalar(48));
  cv::Mat base(H, W + 80, CV_8UC3, cv::Scalar(100, 100, 100));
  const cv::Rect items[] = {{200, 120, 200, 160}, {300, 200, 180, 150}, {250, 260, 160, 120}, {420, 100, 120, 140},
                            {330, 150, 100, 90}};
  const cv::Scalar colors[] = {{40, 40, 160}, {40, 150, 40}, {150, 60, 30}, {30, 150, 170}, {150, 40, 150}};
  for (int i = 0; i < 5; ++i) {
    base(items[i]).setTo(colors[i]);
    disp(items[i]).setTo(50 + i + (i == 4 ? 2 : 0));
  }
  cv::Mat scene = base + tex;
  Pair p;
  p.left = scene.colRange(0, W).clone();
  p.right = cv::Mat(H, W, CV_8UC3);
  // Right pixel x_r sees the scene point at left column x = x_r + d; take the largest d whose point lands there.
  for (int y = 0; y < H; ++y)
    for (int xr = 0; xr < W; ++xr) {
      int best = -1;
      for (int d = 48; d <= 58; ++d)
        if (xr + d < W + 80 && disp.at<int>(y, xr + d) == d) best = d;
      const int x = xr + (best < 0 ? 48 : best);
      p.right.at<cv::Vec3b>(y, xr) = x < W + 80 ? scene.at<cv::Vec3b>(y, x) : cv::Vec3b(0, 0, 0);
    }
  p.right.convertTo(p.right, CV_8UC3, 1.18, -12);
  p.calib.camera = core::Camera::kinect();
  p.calib.baseline_m = 0.1;
  p.calib.min_disparity = 32;
  p.calib.num_disparities = 32;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() << 0, 0, 1.1;
  p.calib.T_world_camera = T;
  return p;
}

const Pair& pair() {
  static const Pair p = make_pair();
  return p;
}

/// [Diss]'s analysis (PileAnalysisOptions::diss()); Arg = the stereo engine: 0 sad (the reference), 1 bm (the
/// preset's), 2 sgbm.
void BM_PileAnalysis640(benchmark::State& state) {
  const Pair& p = pair();
  isolation::PileAnalysisOptions o = isolation::PileAnalysisOptions::diss();
  o.stereo.engine = static_cast<stereo::StereoEngine>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(isolation::analyze_stereo_pile(p.left, p.right, p.calib, o));
}
BENCHMARK(BM_PileAnalysis640)->ArgName("engine")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// The defaults (clearance guard, StereoBM with its uniqueness and speckle filters) on the same pair.
void BM_PileAnalysisDefaults640(benchmark::State& state) {
  const Pair& p = pair();
  const isolation::PileAnalysisOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(isolation::analyze_stereo_pile(p.left, p.right, p.calib, o));
}
BENCHMARK(BM_PileAnalysisDefaults640)->Unit(benchmark::kMillisecond);

/// The pair's left image with its true depth (z = f B / d) as a 640x480 RGB-D frame.
core::RgbdFrame rgbd_frame() {
  const Pair& p = pair();
  const stereo::DisparityMap d = stereo::match_blocks(p.left, p.right, [] {
    stereo::BlockMatchingOptions o;
    o.min_disparity = 32;
    o.num_disparities = 32;
    return o;
  }());
  core::RgbdFrame f;
  f.color = p.left;
  f.camera = p.calib.camera;
  f.depth_m = cv::Mat(p.left.size(), CV_32F, cv::Scalar(0));
  cv::divide(p.calib.camera.fx * p.calib.baseline_m, d.disparity_px, f.depth_m);
  f.depth_m.setTo(0, ~d.valid);
  return f;
}

/// RGB-D pile analysis without a pose, 640x480. Arg 0: diss() (border rule, ranked by minus the depth); 1: the
/// defaults (support plane fitted by RANSAC, foreground above it, ranked by height).
void BM_RgbdPileAnalysis640(benchmark::State& state) {
  static const core::RgbdFrame f = rgbd_frame();
  const isolation::PileAnalysisOptions o =
      state.range(0) == 0 ? isolation::PileAnalysisOptions::diss() : isolation::PileAnalysisOptions{};
  for (auto _ : state) benchmark::DoNotOptimize(isolation::analyze_rgbd_pile(f, std::nullopt, o));
}
BENCHMARK(BM_RgbdPileAnalysis640)->ArgName("defaults")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_GraphSegmentation(benchmark::State& state) {
  const Pair& p = pair();
  segmentation::GraphSegmentationOptions o;
  o.max_processing_width = static_cast<int>(state.range(0));  // 320 = default ([Diss]'s size), 0 = native 640
  for (auto _ : state) benchmark::DoNotOptimize(segmentation::segment_graph(p.left, o));
}
BENCHMARK(BM_GraphSegmentation)->Arg(320)->Arg(0)->Unit(benchmark::kMillisecond);

/// match_blocks with gain matching and the left-right check; Arg = the engine: 0 sad (the reference), 1 bm, 2 sgbm.
void BM_MatchBlocks640(benchmark::State& state) {
  const Pair& p = pair();
  stereo::BlockMatchingOptions o;
  o.engine = static_cast<stereo::StereoEngine>(state.range(0));
  o.min_disparity = 32;
  o.num_disparities = 32;
  for (auto _ : state) benchmark::DoNotOptimize(stereo::match_blocks(p.left, p.right, o));
}
BENCHMARK(BM_MatchBlocks640)->ArgName("engine")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

/// OpenCV's StereoBM with the same window and range (grey images; its own prefilter; disp12MaxDiff = 1 for a
/// left-right check). Arg = OpenCV threads.
void BM_OpenCvStereoBM640(benchmark::State& state) {
  const Pair& p = pair();
  cv::Mat l, r, d;
  cv::cvtColor(p.left, l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(p.right, r, cv::COLOR_BGR2GRAY);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  auto bm = cv::StereoBM::create(32, 11);
  bm->setMinDisparity(32);
  bm->setDisp12MaxDiff(1);
  for (auto _ : state) {
    bm->compute(l, r, d);
    benchmark::DoNotOptimize(d.data);
  }
  cv::setNumThreads(threads);
}
BENCHMARK(BM_OpenCvStereoBM640)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
