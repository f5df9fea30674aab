// `clothsense demo`: the garments and the two views the classifiers see (hanging station, table), shared by the
// training sets and the pile's items so that both are made exactly alike.

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/classification/lying_dataset.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/groundtruth/table_observation.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/unfolding/flatness.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "demo_stages.hpp"

namespace clothsense::demo {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

const std::vector<core::Category>& demo_categories() {
  static const std::vector<core::Category> c = {core::Category::kCloth,  core::Category::kShortSleeveShirt,
                                                core::Category::kPants,  core::Category::kLongSleeveShirt,
                                                core::Category::kShorts, core::Category::kDress};
  return c;
}

std::vector<std::string> demo_lying_categories() {
  std::vector<std::string> out;
  for (core::Category c : demo_categories()) {
    const auto l = core::lying_category(c);
    if (l && std::find(out.begin(), out.end(), *l) == out.end()) out.push_back(*l);
  }
  return out;
}

bool is_cloth_type(core::Category category) {
  return category == core::Category::kCloth;
}

simulation::Garment make_demo_garment(core::Category category, std::uint64_t seed, const DemoOptions& options) {
  simulation::GarmentOptions go;
  go.rest_spacing_m = options.rest_spacing_m;
  go.texture_px_per_m = options.texture_px_per_m;
  go.size_scale = options.size_scale;
  if (!is_cloth_type(category)) return simulation::make_garment(category, seed, go);
  // A washcloth of [Diss ch. 4] (about 30 x 30 cm), at its real size: the world's cloth category draws washcloths
  // and towels, so take the first of the seeded sequence whose sides both lie in 25–35 cm.
  go.size_scale = 1.0;
  for (std::uint64_t j = 0; j < 1000; ++j) {
    simulation::Garment g = simulation::make_garment(category, core::derive_seed(seed, 50'000 + j), go);
    if (g.width_m >= 0.25 && g.width_m <= 0.35 && g.height_m >= 0.25 && g.height_m <= 0.35) {
      g.seed = seed;  // the article is known by the seed it was asked for
      return g;
    }
  }
  throw Error("demo", "no washcloth among 1000 seeded cloths");
}

namespace {

simulation::SceneOptions scene_options(const DemoOptions& o) {
  simulation::SceneOptions s;
  s.settle.max_time_s = o.settle_max_time_s;
  return s;
}

simulation::WorldCameraOptions camera_options() {
  simulation::WorldCameraOptions co;
  co.render.threads = 2;
  return co;
}

}  // namespace

HangingGrasp hang_and_look(const simulation::Garment& garment, std::uint64_t seed, const DemoOptions& options) {
  const simulation::HangResult hang = simulation::hang_scene(garment, seed, scene_options(options));
  const simulation::WorldCameras cams(camera_options());
  core::Rng rng(core::derive_seed(seed, 7));
  // As the hanging dataset: the side camera looks along +y; between the views the robot turns the item 90° about
  // the vertical, so the camera stays and the item turns [Diss §3.3.1].
  const simulation::SideView a = cams.capture_side_view(hang.first.world, 0, kPi / 2, rng);
  const simulation::SideView b = cams.capture_side_view(hang.rotated.world, 0, kPi / 2, rng);
  return {a.color, b.color, a.background, b.background, a.silhouette};
}

cv::Mat crop_to_item(const cv::Mat& color, const cv::Mat& background) {
  if (color.empty() || background.size() != color.size()) return color;
  cv::Mat diff, mask;
  cv::absdiff(color, background, diff);
  cv::cvtColor(diff, mask, cv::COLOR_BGR2GRAY);
  cv::Rect box = cv::boundingRect(mask > 20);
  if (box.area() == 0) return color;
  const int margin = 12;
  box.x -= margin, box.y -= margin, box.width += 2 * margin, box.height += 2 * margin;
  // At least 4:3 wide, so a strip of views stays readable.
  if (box.width * 3 < box.height * 4) {
    const int w = box.height * 4 / 3;
    box.x -= (w - box.width) / 2;
    box.width = w;
  }
  box &= cv::Rect(0, 0, color.cols, color.rows);
  return color(box).clone();
}

unfolding::HeightImage observe_table(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                                     core::Rng& rng, cv::Mat* color) {
  return groundtruth::observe_cloth_on_table(world, cams, rng, color);
}

LyingInstanceView lay_and_look(const simulation::Garment& garment, int instance, std::uint64_t seed,
                               const DemoOptions& options, bool keep_world) {
  const simulation::SceneOptions so = scene_options(options);
  simulation::Scene scene =
      instance == 0 ? simulation::flat_scene(garment, seed, so) : simulation::drop_scene(garment, seed, so);
  const simulation::WorldCameras cams(camera_options());
  core::Rng rng(core::derive_seed(seed, 7));
  const simulation::RgbdCapture c = cams.capture_overhead_rgbd(scene.world, rng);
  LyingInstanceView out;
  const cv::Mat mask = classification::article_mask(c.mask, simulation::garment_mask_id(0));
  out.features = features::compute_instance_features(c.frame, mask);
  out.shape = features::lying_shape(c.frame, mask);
  out.color = c.frame.color;
  core::Rng hrng(core::derive_seed(seed, 8));
  out.coverage_m2 = unfolding::coverage_m2(observe_table(scene.world, cams, hrng, nullptr));
  if (keep_world) out.world.emplace(std::move(scene.world));
  return out;
}

}  // namespace clothsense::demo
