// End-to-end driver: stereo matcher settings scored on simulated piles of the isolation cell against the true
// disparity (the isolation experiment's measure: true garment pixels of the searched area, bad = |d - d_true| > 1 px).
//
//   clothsense_stereo_piles gen  DIR BASE_SEED PILES            drop PILES piles (5-8 garments, the full protocol's
//                                                               garments) and keep each overhead pair in DIR
//   clothsense_stereo_piles loop DIR BASE_SEED PILES            as gen, then clear each pile with [Diss]'s loop (the
//                                                               experiment's diss variant) and keep every pair it
//                                                               analysed: the pairs the experiment scores
//   clothsense_stereo_piles eval DIR SETTING...                 score each setting on every pair in DIR
//
// A setting is a comma-separated list of key=value over BlockMatchingOptions (engine=sad|bm|sgbm, tex=min_texture,
// uniq, speck, srange, cap, pfsize, pftype=xsobel|normalized, bmtex, gain=0|1, lr=0|1), e.g.
// "engine=bm,tex=4,uniq=15,speck=100". Pile p of base seed s is the experiment's pile seed derive_seed(s, 500 + p).
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/groundtruth/isolation_cell.hpp"
#include "clothsense/isolation/extraction.hpp"
#include "clothsense/simulation/sim_robot.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/stereo/block_matching.hpp"

#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace clothsense;

namespace {

void save_pair(const fs::path& pd, const simulation::StereoPair& pair) {
  fs::create_directories(pd);
  cv::Mat d16;
  pair.disparity_px.convertTo(d16, CV_16U, 256.0);
  core::write_image((pd / "left.png").string(), pair.left);
  core::write_image((pd / "right.png").string(), pair.right);
  core::write_image((pd / "mask.png").string(), pair.mask);
  core::write_image((pd / "disparity.png").string(), d16);  // last: marks the pair complete
}

/// Keeps the pair of every analysis of the loop.
class PairKeeper : public isolation::ExtractionObserver {
 public:
  PairKeeper(const groundtruth::OverheadStereo& sensor, fs::path prefix) : sensor_(sensor), prefix_(std::move(prefix)) {}
  void on_analysis(const isolation::OverheadImages&, const isolation::PileAnalysis&) override {
    save_pair(prefix_.string() + "_a" + std::to_string(n_++), sensor_.last());
  }
  int pairs() const { return n_; }

 private:
  const groundtruth::OverheadStereo& sensor_;
  fs::path prefix_;
  int n_ = 0;
};

void generate(const std::string& dir, std::uint64_t base_seed, int piles, bool loop) {
  for (int p = 0; p < piles; ++p) {
    const fs::path pd = fs::path(dir) / ("pile_" + std::to_string(base_seed) + "_" + std::to_string(p));
    if (fs::exists(pd / "disparity.png") || fs::exists(pd.string() + "_a0")) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t pile_seed = core::derive_seed(base_seed, 500 + static_cast<std::uint64_t>(p));
    core::Rng rng(pile_seed);
    const int n = core::Rng(pile_seed ^ 0x51).uniform_int(5, 8);  // the full protocol's 5-8 garments
    simulation::GarmentOptions go;
    go.rest_spacing_m = 0.02;      // the full protocol's garments
    go.texture_px_per_m = 500.0;
    go.size_scale = 0.6;
    const auto& cats = core::all_categories();
    std::vector<simulation::Garment> garments;
    for (int g = 0; g < n; ++g) {
      const core::Category cat = cats[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(cats.size()) - 1))];
      garments.push_back(simulation::make_garment(cat, core::derive_seed(pile_seed, 10 + static_cast<std::uint64_t>(g)), go));
    }
    simulation::SceneOptions so;
    so.table = groundtruth::table();
    so.settle.max_time_s = 4.0;
    const simulation::Scene scene = simulation::pile_scene(garments, core::derive_seed(pile_seed, 1), so);
    const simulation::WorldCameras cams(groundtruth::camera_options());
    int pairs = 1;
    if (!loop) {
      core::Rng srng(core::derive_seed(pile_seed, 2));
      save_pair(pd, cams.capture_overhead_stereo(scene.world, srng));
    } else {
      // As run_isolation_pile: a new world with the settled garments, the cell's robot, [Diss]'s loop.
      simulation::ClothWorld world(so.cloth, so.table);
      for (int g = 0; g < scene.world.garment_count(); ++g)
        world.add_garment(garments[static_cast<std::size_t>(g)], scene.world.garment_positions(g));
      simulation::SimRobotOptions ro;
      ro.speed_m_s = 0.5;
      ro.settle.max_time_s = 4.0;
      ro.grasp_radius_m = std::max(0.02, 0.8 * go.rest_spacing_m);
      ro.home_m = Eigen::Vector3d(0.0, world.table().y_max + 0.5, 1.0);
      simulation::SimRobot robot(world, ro);
      groundtruth::OverheadStereo sensor(world, cams, core::derive_seed(pile_seed, 2));
      isolation::ExtractionOptions eo = isolation::ExtractionOptions::diss();
      eo.aside_point_m = Eigen::Vector3d(so.table.x_max + 0.4, 0.0, 0.5);
      eo.lift_height_m = 0.5;
      PairKeeper keeper(sensor, pd);
      isolation::clear_pile(robot, sensor, eo, &keeper);
      pairs = keeper.pairs();
    }
    std::printf("%s: %d garments, %d pairs, %.1f s\n", pd.string().c_str(), n, pairs,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::fflush(stdout);
  }
}

struct Pile {
  std::string name;
  cv::Mat left, right, mask, disparity_px;
};

Pile load_pair(const std::string& n) {
  Pile p;
  p.name = n;
  p.left = core::read_image_file(n + "/left.png", cv::IMREAD_COLOR);
  p.right = core::read_image_file(n + "/right.png", cv::IMREAD_COLOR);
  p.mask = core::read_image_file(n + "/mask.png", cv::IMREAD_GRAYSCALE);
  core::read_image_file(n + "/disparity.png", cv::IMREAD_UNCHANGED).convertTo(p.disparity_px, CV_32F, 1.0 / 256);
  return p;
}

std::vector<Pile> load(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (fs::exists(e.path() / "disparity.png")) names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  std::vector<Pile> piles;
  for (const std::string& n : names) piles.push_back(load_pair(n));
  return piles;
}

stereo::BlockMatchingOptions parse_setting(const std::string& spec) {
  stereo::BlockMatchingOptions o;
  o.min_disparity = groundtruth::kMinDisparity;
  o.num_disparities = groundtruth::kNumDisparities;
  std::stringstream ss(spec);
  std::string kv;
  while (std::getline(ss, kv, ',')) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw Error("setting", "no '=' in '" + kv + "'");
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "engine") o.engine = stereo::parse_engine(v).value();
    else if (k == "tex") o.min_texture = std::stod(v);
    else if (k == "uniq") o.uniqueness_ratio = std::stoi(v);
    else if (k == "speck") o.speckle_window_px = std::stoi(v);
    else if (k == "srange") o.speckle_range_px = std::stoi(v);
    else if (k == "cap") o.prefilter_cap = std::stoi(v);
    else if (k == "pfsize") o.prefilter_size = std::stoi(v);
    else if (k == "pftype") o.prefilter = v == "normalized" ? stereo::BmPrefilter::normalized : stereo::BmPrefilter::xsobel;
    else if (k == "bmtex") o.bm_texture_threshold = std::stoi(v);
    else if (k == "gain") o.match_gain = v == "1";
    else if (k == "lr") o.left_right_check = v == "1";
    else if (k == "block") o.block_size = std::stoi(v);
    else throw Error("setting", "unknown key '" + k + "'");
  }
  return o;
}

/// Pixel classes of a pair: 0 = within 5 px of a true disparity step > 1 px (occlusion edges: windows straddle two
/// surfaces), 1 = interior with window texture < 4 grey levels (mean |dx| of the left grey image), 2 = interior textured.
cv::Mat pixel_classes(const Pile& p, int block) {
  cv::Mat jump(p.mask.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < p.mask.rows; ++y)
    for (int x = 0; x < p.mask.cols; ++x) {
      const float d = p.disparity_px.at<float>(y, x);
      bool j = false;
      if (x + 1 < p.mask.cols) j |= std::abs(p.disparity_px.at<float>(y, x + 1) - d) > 1.0f;
      if (y + 1 < p.mask.rows) j |= std::abs(p.disparity_px.at<float>(y + 1, x) - d) > 1.0f;
      if (j) jump.at<uchar>(y, x) = 255;
    }
  cv::dilate(jump, jump, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(11, 11)));
  const cv::Mat L = stereo::to_gray(p.left);
  cv::Mat dx(L.rows, L.cols, CV_8U, cv::Scalar(0)), tex;
  cv::absdiff(L.colRange(1, L.cols), L.colRange(0, L.cols - 1), dx.colRange(0, L.cols - 1));
  cv::boxFilter(dx, tex, CV_32F, cv::Size(block, block), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::Mat c(p.mask.size(), CV_8U);
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x)
      c.at<uchar>(y, x) = jump.at<uchar>(y, x) ? 0 : (tex.at<float>(y, x) < 4 ? 1 : 2);
  return c;
}

void evaluate(const std::vector<Pile>& piles, const std::string& spec, bool classes) {
  const stereo::BlockMatchingOptions o = parse_setting(spec);
  long long fg[3] = {0, 0, 0}, valid[3] = {0, 0, 0}, bad[3] = {0, 0, 0};
  double ms = 0;
  const int half = o.block_size / 2, x0 = o.min_disparity + o.num_disparities - 1 + half;
  for (const Pile& p : piles) {
    const auto t0 = std::chrono::steady_clock::now();
    const stereo::DisparityMap d = stereo::match_blocks(p.left, p.right, o);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const cv::Mat cls = classes ? pixel_classes(p, o.block_size) : cv::Mat(p.mask.size(), CV_8U, cv::Scalar(2));
    const long long v0 = valid[0] + valid[1] + valid[2], b0 = bad[0] + bad[1] + bad[2], f0 = fg[0] + fg[1] + fg[2];
    for (int y = half; y < p.mask.rows - half; ++y)
      for (int x = x0; x < p.mask.cols - half; ++x) {
        const int id = p.mask.at<uchar>(y, x);
        if (id < simulation::kMaskFirstGarment || id > simulation::kMaskLastGarment) continue;
        const int k = cls.at<uchar>(y, x);
        ++fg[k];
        if (!d.valid.at<uchar>(y, x)) continue;
        ++valid[k];
        if (std::abs(d.disparity_px.at<float>(y, x) - p.disparity_px.at<float>(y, x)) > 1.0f) ++bad[k];
      }
    if (std::getenv("PERPAIR")) {
      const long long v = valid[0] + valid[1] + valid[2] - v0, b = bad[0] + bad[1] + bad[2] - b0, f = fg[0] + fg[1] + fg[2] - f0;
      std::printf("  %s: fg %lld bad %.1f %% dens %.1f %% gain %.3f\n", p.name.c_str(), f, 100.0 * b / std::max(1LL, v),
                  100.0 * v / std::max(1LL, f), d.gain);
    }
  }
  const long long F = fg[0] + fg[1] + fg[2], V = valid[0] + valid[1] + valid[2], B = bad[0] + bad[1] + bad[2];
  std::printf("%-52s bad %5.1f %% dens %5.1f %% %6.1f ms", spec.c_str(), 100.0 * B / std::max(1LL, V),
              100.0 * V / std::max(1LL, F), ms / std::max<std::size_t>(1, piles.size()));
  if (classes)
    for (int k = 0; k < 3; ++k)
      std::printf(" | %s %4.1f%%/%4.1f%%", k == 0 ? "edge" : k == 1 ? "flat" : "text", 100.0 * bad[k] / std::max(1LL, valid[k]),
                  100.0 * valid[k] / std::max(1LL, fg[k]));
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.size() == 4 && (a[0] == "gen" || a[0] == "loop")) {
      generate(a[1], std::stoull(a[2]), std::stoi(a[3]), a[0] == "loop");
      return 0;
    }
    if (a.size() == 4 && a[0] == "show") {  // show PAIR_DIR SETTING OUT.png: green good, red bad, grey none
      Pile p = load_pair(a[1]);
      const stereo::BlockMatchingOptions o = parse_setting(a[2]);
      const stereo::DisparityMap d = stereo::match_blocks(p.left, p.right, o);
      cv::Mat img = p.left.clone() * 0.5;
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
          const int id = p.mask.at<uchar>(y, x);
          if (id < simulation::kMaskFirstGarment || id > simulation::kMaskLastGarment) continue;
          if (!d.valid.at<uchar>(y, x)) continue;
          const bool bad = std::abs(d.disparity_px.at<float>(y, x) - p.disparity_px.at<float>(y, x)) > 1.0f;
          img.at<cv::Vec3b>(y, x) = bad ? cv::Vec3b(0, 0, 255) : cv::Vec3b(0, 200, 0);
        }
      core::write_image(a[3], img);
      std::map<int, int> hist;  // estimated - true disparity, rounded, over kept garment pixels
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
          const int id = p.mask.at<uchar>(y, x);
          if (id < simulation::kMaskFirstGarment || id > simulation::kMaskLastGarment || !d.valid.at<uchar>(y, x)) continue;
          ++hist[static_cast<int>(std::lround(d.disparity_px.at<float>(y, x) - p.disparity_px.at<float>(y, x)))];
        }
      for (const auto& [k, v] : hist) std::printf("%d:%d ", k, v);
      std::printf("\n");
      if (std::getenv("CROP")) {  // CROP="x y": 80x80 crops of the left and of the right shifted by 83 px, 4x
        int cx = 0, cy = 0;
        std::sscanf(std::getenv("CROP"), "%d %d", &cx, &cy);
        cv::Mat l = p.left(cv::Rect(cx - 40, cy - 40, 80, 80)), r = p.right(cv::Rect(cx - 40 - 83, cy - 40, 80, 80)), both;
        cv::hconcat(l, r, both);
        cv::resize(both, both, cv::Size(), 4, 4, cv::INTER_NEAREST);
        core::write_image(a[3] + ".crop.png", both);
      }
      if (std::getenv("PEEK")) {  // the first bad pixel at row PEEK: grey rows of the left and of the right at d_true
        const int y = std::atoi(std::getenv("PEEK"));
        const cv::Mat L = stereo::to_gray(p.left), R = stereo::to_gray(p.right);
        for (int x = 0; x < img.cols; ++x) {
          const int id = p.mask.at<uchar>(y, x);
          if (id < simulation::kMaskFirstGarment || id > simulation::kMaskLastGarment || !d.valid.at<uchar>(y, x)) continue;
          const float dt = p.disparity_px.at<float>(y, x), de = d.disparity_px.at<float>(y, x);
          if (std::abs(de - dt) <= 1.0f) continue;
          std::printf("pixel (%d, %d): true %.2f, estimated %.2f\nL:", x, y, dt, de);
          for (int u = x - 8; u <= x + 8; ++u) std::printf(" %3d", L.at<uchar>(y, u));
          std::printf("\nR:");
          for (int u = x - 8; u <= x + 8; ++u) std::printf(" %3d", R.at<uchar>(y, u - static_cast<int>(std::lround(dt))));
          std::printf("\n");
          break;
        }
      }
      return 0;
    }
    if (a.size() >= 3 && a[0] == "eval") {
      const std::vector<Pile> piles = load(a[1]);
      std::printf("%zu pairs in %s\n", piles.size(), a[1].c_str());
      const bool classes = std::getenv("CLASSES") != nullptr;  // bad/density per pixel class too
      if (classes) std::printf("classes: edge = within 5 px of a true step > 1 px, flat = texture < 4, text = rest\n");
      for (std::size_t i = 2; i < a.size(); ++i) evaluate(piles, a[i], classes);
      return 0;
    }
    std::fprintf(stderr, "usage: %s gen|loop DIR BASE_SEED PILES | eval DIR SETTING...\n", argv[0]);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
