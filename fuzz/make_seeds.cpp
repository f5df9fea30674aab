// Writes the seed corpora of the fuzz targets: small files written by clothsense's own writers (the world's
// formats: frames, meshes, calibrations, dataset indexes, toy models trained as the tests train them) plus the
// real files of ../shared/data. Usage: clothsense_fuzz_seeds <out dir> [<shared data dir>]; writes
// <out dir>/<target>/seed-*.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../tests/classification/hanging_toy_data.hpp"
#include "clothsense/classification/hanging_classifier.hpp"
#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/dataset_index.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/features/low_level.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"
#include "clothsense/unfolding/height_image.hpp"

namespace fs = std::filesystem;
using namespace clothsense;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Seeds {
  fs::path dir;
  int n = 0;
  void add(const std::string& bytes) {
    std::ofstream(dir / ("seed-" + std::to_string(n++)), std::ios::binary) << bytes;
  }
  void add_file(const fs::path& p) { add(slurp(p)); }
};

Seeds seeds_for(const fs::path& out, const std::string& target) {
  fs::create_directories(out / target);
  return {out / target};
}

cv::Mat small_depth_m(int w, int h) {
  cv::Mat d(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<float>(y, x) = (x + y) % 5 == 0 ? 0.f : 0.8f + 0.01f * static_cast<float>(x + y);
  return d;
}

cv::Mat small_color(int w, int h) {
  cv::Mat c(h, w, CV_8UC3, cv::Scalar(200, 190, 180));
  cv::circle(c, {w / 2, h / 2}, std::min(w, h) / 3, cv::Scalar(40, 80, 160), cv::FILLED);
  return c;
}

std::string encoded(const cv::Mat& img, const std::string& ext) {
  std::vector<unsigned char> buf;
  cv::imencode(ext, img, buf);
  return {buf.begin(), buf.end()};
}

core::Mesh small_mesh() {
  core::Mesh m;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) {
      m.vertices.emplace_back(0.1f * x, 0.1f * y, 0.f);
      m.normals.emplace_back(0.f, 0.f, 1.f);
      m.colors.push_back({static_cast<unsigned char>(80 * x), static_cast<unsigned char>(80 * y), 128});
      m.uvs.emplace_back(0.5f * x, 0.5f * y);
    }
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const int i = 3 * y + x;
      m.faces.push_back({i, i + 1, i + 4});
      m.faces.push_back({i, i + 4, i + 3});
    }
  return m;
}

void frame_seeds(const fs::path& out, const fs::path& tmp, const fs::path& shared) {
  Seeds s = seeds_for(out, "frame_folder");
  const std::string depth = encoded(
      [] {
        cv::Mat u;
        small_depth_m(8, 6).convertTo(u, CV_16U, 1000.0);
        return u;
      }(),
      ".png");
  const std::string color = encoded(small_color(8, 6), ".png");
  core::CameraInfo info;
  info.camera = {6.0, 6.0, 3.5, 2.5, 8, 6};
  core::write_camera_json((tmp / "camera.json").string(), info);
  const std::string camera = slurp(tmp / "camera.json");
  auto rec = [](const std::string& name, const std::string& body) { return "@@ " + name + "\n" + body + "\n"; };
  // ours
  s.add(rec("camera.json", camera) + rec("000000.depth.png", depth) + rec("000000.color.png", color));
  s.add(rec("camera.json", camera) + rec("000003.depth.png", depth) + rec("000003.color.png", color) +
        rec("000004.depth.png", depth) + rec("000004.color.png", color));
  // TUM: association file; rgb.txt + depth.txt
  s.add(rec("associations.txt", "# t rgb t depth\n1.0 rgb/1.png 1.01 depth/1.png\n") + rec("rgb/1.png", color) +
        rec("depth/1.png", depth) + rec("camera.json", camera));
  s.add(rec("rgb.txt", "# rgb\n1.000 rgb/a.png\n2.000 rgb/b.png\n") +
        rec("depth.txt", "1.005 depth/a.png\n2.5 depth/b.png\n") + rec("rgb/a.png", color) + rec("depth/a.png", depth));
  // a match file and Open3D's camera file, from ../shared/data
  std::string o3d_camera = "{\"width\": 8, \"height\": 6, \"intrinsic_matrix\": [6, 0, 0, 0, 6, 0, 3.5, 2.5, 1]}";
  if (fs::exists(shared / "open3d-rgbd/camera_primesense.json")) {
    const std::string real = slurp(shared / "open3d-rgbd/camera_primesense.json");
    s.add(rec("rgbd.match", slurp(shared / "open3d-rgbd/rgbd.match")) + rec("camera_primesense.json", real));
  }
  s.add(rec("rgbd.match", "depth/0.png color/0.png\n") + rec("depth/0.png", depth) + rec("color/0.png", color) +
        rec("camera_o3d.json", o3d_camera));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <out dir> [<shared data dir>]\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1], shared = argc > 2 ? fs::path(argv[2]) : fs::path();
  const fs::path tmp = out / "tmp";
  fs::create_directories(tmp);
  try {
    {  // camera.json
      Seeds s = seeds_for(out, "camera_json");
      core::CameraInfo info;
      core::write_camera_json((tmp / "camera.json").string(), info);
      s.add_file(tmp / "camera.json");
      info.depth_scale = 5000;
      info.camera = {6.0, 6.0, 3.5, 2.5, 8, 6};
      core::write_camera_json((tmp / "camera.json").string(), info);
      s.add_file(tmp / "camera.json");
      if (fs::exists(shared / "open3d-rgbd/camera_primesense.json"))
        s.add_file(shared / "open3d-rgbd/camera_primesense.json");
    }
    {  // images: first byte picks the reader (image_fuzz.cpp)
      Seeds s = seeds_for(out, "image");
      std::vector<std::string> files;
      core::write_depth_png((tmp / "d.png").string(), small_depth_m(8, 6));
      files.push_back(slurp(tmp / "d.png"));
      core::write_image((tmp / "c.png").string(), small_color(8, 6));
      files.push_back(slurp(tmp / "c.png"));
      files.push_back(encoded(small_color(16, 16), ".jpg"));
      cv::Mat grey;
      cv::cvtColor(small_color(8, 6), grey, cv::COLOR_BGR2GRAY);
      files.push_back(encoded(grey, ".png"));
      cv::Mat bgra;
      cv::cvtColor(small_color(8, 6), bgra, cv::COLOR_BGR2BGRA);
      files.push_back(encoded(bgra, ".png"));
      const auto h =
          unfolding::make_height_image(small_depth_m(8, 6) * 0.05, unfolding::TableView::orthographic(8, 6, 0.01));
      unfolding::write_height_png((tmp / "h.png").string(), h);
      files.push_back(slurp(tmp / "h.png"));
      for (const char* real :
           {"open3d-rgbd/depth/00000.png", "open3d-rgbd/color/00000.jpg", "clopema-example/cloD00023.png"})
        if (fs::exists(shared / real)) files.push_back(slurp(shared / real));
      for (std::size_t i = 0; i < files.size(); ++i)
        for (int reader : {0, 1, 4, 5, 6}) s.add(std::string(1, static_cast<char>(reader + 8 * (i % 4))) + files[i]);
    }
    {  // PLY
      Seeds s = seeds_for(out, "ply");
      const core::Mesh m = small_mesh();
      core::write_ply((tmp / "m.ply").string(), m, core::PlyFormat::kAscii);
      s.add_file(tmp / "m.ply");
      core::write_ply((tmp / "m.ply").string(), m, core::PlyFormat::kBinaryLittleEndian);
      s.add_file(tmp / "m.ply");
      core::PointCloud cloud;
      cloud.points = {{0.f, 0.f, 1.f}, {0.1f, 0.f, 1.f}};
      cloud.colors = {{10, 20, 30}, {40, 50, 60}};
      core::write_ply((tmp / "c.ply").string(), cloud, core::PlyFormat::kAscii);
      s.add_file(tmp / "c.ply");
    }
    {  // stereo calibration
      Seeds s = seeds_for(out, "stereo_calibration");
      stereo::StereoCalibration c;
      c.camera = {6.0, 6.0, 3.5, 2.5, 8, 6};
      stereo::write_stereo_calibration((tmp / "s.json").string(), c);
      s.add_file(tmp / "s.json");
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()).toRotationMatrix();
      T.translation() = Eigen::Vector3d(0, 0, 1.2);
      c.T_world_camera = T;
      stereo::write_stereo_calibration((tmp / "s.json").string(), c);
      s.add_file(tmp / "s.json");
      s.add(
          "{\"format_version\": 1, \"fx\": 6, \"fy\": 6, \"cx\": 3.5, \"cy\": 2.5, \"width\": 8, \"height\": 6, "
          "\"baseline_m\": 0.1, \"T_world_left\": [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 1.2], [0, 0, 0, 1]]}");
    }
    {  // dataset index: files name "a.png", which the fuzz target's folder holds
      Seeds s = seeds_for(out, "dataset_index");
      const fs::path d = tmp / "dataset";
      fs::create_directories(d);
      std::ofstream(d / "a.png") << "x";
      core::DatasetIndex index;
      index.kind = "lying";
      index.seed = 7;
      core::DatasetItem item;
      item.id = "a0001_i0";
      item.article = 1;
      item.category = "pants";
      item.characteristics.set(3);
      item.attributes = {{"pose", "drop"}};
      item.files = {{"color", (d / "a.png").string()}};
      index.items.push_back(item);
      item.id = "a0002_i1";
      item.category = "socks";
      item.instance = 1;
      index.items.push_back(item);
      core::write_dataset_index(d.string(), index);
      s.add_file(d / "index.json");
      index.kind = "hanging";
      index.quick = true;
      index.items.resize(1);
      core::write_dataset_index(d.string(), index);
      s.add_file(d / "index.json");
    }
    frame_seeds(out, tmp, shared);
    {  // hanging model: the toy references of the tests, small
      Seeds s = seeds_for(out, "hanging_model");
      classification::HangingClassifierOptions o;
      classification::HangingClassifier model(classification::test::toy_dataset(3, 1, 1.0, 12), o);
      model.save((tmp / "hanging.model").string());
      s.add_file(tmp / "hanging.model");
      o.test = "combo_b";
      classification::HangingClassifier model_b(classification::test::toy_dataset(3, 2, 1.0, 13), o);
      model_b.save((tmp / "hanging.model").string());
      s.add_file(tmp / "hanging.model");
    }
    {  // lying model: three separable toy categories (as tests/classification/lcsh_model_test.cpp)
      Seeds s = seeds_for(out, "lying_model");
      core::Rng rng(41);
      const int per = 3;
      Eigen::MatrixXd X(3 * per, features::kLowLevelSize);
      std::vector<int> labels;
      std::vector<core::Characteristics> chars;
      for (int i = 0; i < 3 * per; ++i) {
        const int w = i % 3;
        labels.push_back(w);
        for (int d = 0; d < features::kLowLevelSize; ++d) X(i, d) = (d % 3 == w ? 1.0 : 0.0) + rng.normal(0, 0.1);
        core::Characteristics c;
        for (int k = 0; k < core::kCharacteristicCount; ++k) c.set(static_cast<std::size_t>(k), k % 3 == w);
        chars.push_back(c);
      }
      classification::LcshOptions o;
      o.characteristic_svm.probability_folds = 3;
      o.feature_set = features::FeatureSet::kGlobal;
      classification::LcshModel::train({"a", "b", "c"}, X, labels, chars, o).save((tmp / "lying.json").string());
      s.add_file(tmp / "lying.json");
    }
    {  // the lying dataset's feature cache: one instance with a few SIFT and FPFH descriptors
      Seeds s = seeds_for(out, "instance_features");
      features::InstanceFeatures f;
      f.cloud_points = 1234;
      f.color_histogram.assign(features::kColorHistogramSize, 0.01);
      f.line_lengths.assign(features::kLineLengthBins, 0.5);
      f.tpfh.assign(features::kTpfhSize, 0.25);
      f.boundary.assign(features::kBoundaryRadii, 2.0);
      f.sift_descriptors = cv::Mat(3, features::kSiftDimension, CV_32F, cv::Scalar(0.1));
      f.fpfh_descriptors = cv::Mat(2, features::kFpfhSize, CV_32F, cv::Scalar(0.2));
      features::save_instance_features(f, (tmp / "f.bin").string());
      s.add_file(tmp / "f.bin");
      f.sift_descriptors = cv::Mat();
      f.fpfh_descriptors = cv::Mat();
      features::save_instance_features(f, (tmp / "f.bin").string());
      s.add_file(tmp / "f.bin");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "clothsense_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  fs::remove_all(tmp);
  return 0;
}
