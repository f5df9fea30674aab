// Low-level features of lying articles (issue 7, DESIGN.md budget: one article of 5 instances of
// ~20k points each <= 300 ms; our FPFH on 20k points).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "../tests/support/lying_scene.hpp"
#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "clothsense/features/low_level.hpp"
#include "clothsense/geometry/kdtree.hpp"
#include "clothsense/geometry/normals.hpp"
#include "clothsense/geometry/pixel_grid.hpp"

namespace {

using namespace clothsense;

// One constructed instance: a ~20k-pixel textured ellipse (semi-axes 100 x 64 px) one metre below
// the camera.
const test::LyingScene& scene(int i) {
  static const std::vector<test::LyingScene> scenes = [] {
    std::vector<test::LyingScene> s;
    for (int k = 0; k < 5; ++k) s.push_back(test::make_lying_scene(core::derive_seed(7, k), {100, 64}, 25.0 * k));
    return s;
  }();
  return scenes[static_cast<std::size_t>(i)];
}

std::vector<Eigen::Vector3f> cloud_points(int i) {
  const auto& s = scene(i);
  return core::back_project(s.frame.depth_m, s.frame.camera, cv::Mat(), s.mask).points;
}

void BM_InstanceFeatures(benchmark::State& state) {  // arg: cloud_pixel_stride
  const auto& s = scene(0);
  features::InstanceFeatureOptions o;
  o.cloud_pixel_stride = static_cast<int>(state.range(0));
  std::size_t points = 0;
  for (auto _ : state) {
    auto f = features::compute_instance_features(s.frame, s.mask, o);
    points = f.cloud_points;
    benchmark::DoNotOptimize(f);
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_InstanceFeatures)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The budgeted work: 5 instances' features + the 534-vector (codebooks fitted beforehand on
// other articles, as after training).
void BM_ArticleLowLevel(benchmark::State& state) {
  static const features::ArticleFeatureBuilder builder = [] {
    std::vector<features::InstanceFeatures> training;
    for (int a = 0; a < 4; ++a) {
      const auto s = test::make_lying_scene(core::derive_seed(100, a), {100, 64}, 40.0 * a);
      training.push_back(features::compute_instance_features(s.frame, s.mask));
    }
    features::ArticleFeatureBuilder b;
    b.fit(training);
    return b;
  }();
  for (auto _ : state) {
    std::vector<features::InstanceFeatures> inst;
    for (int i = 0; i < 5; ++i) inst.push_back(features::compute_instance_features(scene(i).frame, scene(i).mask));
    benchmark::DoNotOptimize(builder.article_vector(inst));
  }
}
BENCHMARK(BM_ArticleLowLevel)->Unit(benchmark::kMillisecond);

// The budget on the world's own data: one simulated article of the full lying dataset (one flat and four
// dropped instances of a full-resolution garment, generated once into the temp folder and reused), its five
// instances' low-level features read from the dataset files as the experiment reads them.
const std::vector<classification::LyingInstance>& simulated_article() {
  static const std::vector<classification::LyingInstance> instances = [] {
    simulation::DatasetOptions o;
    o.out_dir = (std::filesystem::temp_directory_path() / "clothsense_bench_lying_article").string();
    o.count = 1;  // one article: a shirt (Table 3.1's largest category)
    o.instances = 5;
    o.seed = 11;
    const core::DatasetIndex index = simulation::generate_lying_dataset(o);
    std::vector<classification::LyingInstance> v;
    for (const auto& item : index.items)
      if (item.article == index.items.front().article) v.push_back(classification::read_lying_instance(item));
    return v;
  }();
  return instances;
}

void BM_SimulatedArticleLowLevel(benchmark::State& state) {
  const auto& instances = simulated_article();
  std::size_t points = 0;
  for (auto _ : state) {
    points = 0;
    for (const auto& inst : instances) {
      const auto f = features::compute_instance_features(inst.frame, inst.mask);
      points += f.cloud_points;
      benchmark::DoNotOptimize(f);
    }
  }
  state.counters["instances"] = static_cast<double>(instances.size());
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_SimulatedArticleLowLevel)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// The stages of BM_SimulatedArticleLowLevel, each over the five instances: 0 colour histogram + line lengths +
// boundary, 1 SIFT, 2 the pixel grid of the cloud (every 2nd pixel) + normals, 3 TPFH, 4 FPFH (2000 descriptors);
// 5 and 6 are 2 and 4 on a kd-tree.
void BM_SimulatedArticleStage(benchmark::State& state) {
  const int stage = static_cast<int>(state.range(0));
  const features::InstanceFeatureOptions o;
  struct Prepared {
    std::unique_ptr<geometry::PixelGrid> grid;
    std::unique_ptr<geometry::KdTree3> tree;
    geometry::Normals normals;
  };
  std::vector<Prepared> prepared;
  std::vector<core::PointCloud> clouds;
  for (const auto& inst : simulated_article()) {
    core::PointCloud c = core::back_project(inst.frame.depth_m, inst.frame.camera, cv::Mat(), inst.mask);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c.pixels[i].x % 2 == 0 && c.pixels[i].y % 2 == 0) {
        c.points[kept] = c.points[i];
        c.pixels[kept++] = c.pixels[i];
      }
    c.points.resize(kept);
    c.pixels.resize(kept);
    Prepared p;
    p.grid = std::make_unique<geometry::PixelGrid>(c.points, c.pixels, inst.frame.camera, 2);
    p.normals = geometry::estimate_normals(*p.grid, o.normals);
    p.tree = std::make_unique<geometry::KdTree3>(c.points);
    prepared.push_back(std::move(p));
    clouds.push_back(std::move(c));
  }
  for (auto _ : state) {
    for (std::size_t k = 0; k < prepared.size(); ++k) {
      const auto& inst = simulated_article()[k];
      const auto& p = prepared[k];
      if (stage == 0) {
        benchmark::DoNotOptimize(features::color_histogram(inst.frame.color, inst.mask));
        benchmark::DoNotOptimize(features::histogram_of_line_lengths(inst.frame.color, inst.mask));
        benchmark::DoNotOptimize(features::boundary_feature(inst.mask));
      } else if (stage == 1) {
        benchmark::DoNotOptimize(features::sift_descriptors(inst.frame.color, inst.mask));
      } else if (stage == 2) {
        const geometry::PixelGrid grid(clouds[k].points, clouds[k].pixels, inst.frame.camera, 2);
        benchmark::DoNotOptimize(geometry::estimate_normals(grid, o.normals));
      } else if (stage == 3) {
        benchmark::DoNotOptimize(features::tpfh(p.grid->points(), p.normals, o.tpfh));
      } else if (stage == 5) {
        const geometry::KdTree3 tree(clouds[k].points);
        benchmark::DoNotOptimize(geometry::estimate_normals(tree, o.normals));
      } else if (stage == 6) {
        std::vector<std::uint32_t> q;
        const std::size_t n = p.tree->size(), keep = 2000;
        for (std::size_t i = 0; i < keep; ++i) q.push_back(static_cast<std::uint32_t>(i * n / keep));
        benchmark::DoNotOptimize(features::compute_fpfh(*p.tree, p.normals, o.fpfh, q));
      } else {
        std::vector<std::uint32_t> q;
        const std::size_t n = p.grid->size(), keep = 2000;
        for (std::size_t i = 0; i < keep; ++i) q.push_back(static_cast<std::uint32_t>(i * n / keep));
        benchmark::DoNotOptimize(features::compute_fpfh(*p.grid, p.normals, o.fpfh, q));
      }
    }
  }
}
BENCHMARK(BM_SimulatedArticleStage)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

void BM_KdTreeAndNormals20k(benchmark::State& state) {
  const auto pts = cloud_points(0);
  for (auto _ : state) {
    geometry::KdTree3 tree(pts);
    benchmark::DoNotOptimize(geometry::estimate_normals(tree));
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_KdTreeAndNormals20k)->Unit(benchmark::kMillisecond);

// Our FPFH on every point of a ~20k-point cloud (normals precomputed), and on the 2000-point
// stride the instance features keep.
void BM_Fpfh20k(benchmark::State& state) {
  const geometry::KdTree3 tree(cloud_points(0));
  const geometry::Normals normals = geometry::estimate_normals(tree);
  std::vector<std::uint32_t> queries;
  if (state.range(0) > 0) {
    const std::size_t keep = static_cast<std::size_t>(state.range(0));
    for (std::size_t i = 0; i < keep; ++i) queries.push_back(static_cast<std::uint32_t>(i * tree.size() / keep));
  }
  double radius = 0;
  for (auto _ : state) {
    auto r = features::compute_fpfh(tree, normals, {}, queries);
    radius = r.radius_m;
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(tree.size());
  state.counters["radius_mm"] = radius * 1000.0;
}
BENCHMARK(BM_Fpfh20k)->Arg(0)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_Tpfh20k(benchmark::State& state) {
  const geometry::KdTree3 tree(cloud_points(0));
  const geometry::Normals normals = geometry::estimate_normals(tree);
  for (auto _ : state) benchmark::DoNotOptimize(features::tpfh(tree, normals));
}
BENCHMARK(BM_Tpfh20k)->Unit(benchmark::kMillisecond);

void BM_Sift(benchmark::State& state) {
  const auto& s = scene(0);
  int rows = 0;
  for (auto _ : state) {
    cv::Mat d = features::sift_descriptors(s.frame.color, s.mask);
    rows = d.rows;
    benchmark::DoNotOptimize(d);
  }
  state.counters["descriptors"] = rows;
}
BENCHMARK(BM_Sift)->Unit(benchmark::kMillisecond);

void BM_ImageBlocks(benchmark::State& state) {  // CH + HLL + boundary
  const auto& s = scene(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(features::color_histogram(s.frame.color, s.mask));
    benchmark::DoNotOptimize(features::histogram_of_line_lengths(s.frame.color, s.mask));
    benchmark::DoNotOptimize(features::boundary_feature(s.mask));
  }
}
BENCHMARK(BM_ImageBlocks)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// Training one codebook (k-means, 100 words) on `rows` descriptors of `dim` values: the per-fold
// cost of the bag-of-words step (synthetic clustered descriptors).
void BM_CodebookFit(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0)), dim = static_cast<int>(state.range(1));
  core::Rng rng(5);
  cv::Mat centres(150, dim, CV_32F), data(rows, dim, CV_32F);
  for (int r = 0; r < centres.rows; ++r)
    for (int c = 0; c < dim; ++c) centres.at<float>(r, c) = static_cast<float>(rng.uniform(0, 100));
  for (int r = 0; r < rows; ++r) {
    const int k = rng.uniform_int(0, centres.rows - 1);
    for (int c = 0; c < dim; ++c) data.at<float>(r, c) = centres.at<float>(k, c) + static_cast<float>(rng.normal(0, 5));
  }
  for (auto _ : state) benchmark::DoNotOptimize(features::Codebook::fit(data));
}
BENCHMARK(BM_CodebookFit)->Args({20000, 128})->Args({50000, 33})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
