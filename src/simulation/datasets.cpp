// Dataset generators of the simulated world (see datasets.hpp and docs/formats.md,
// "Simulated datasets").

#include "clothsense/simulation/datasets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/frame_io.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"

namespace clothsense::simulation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- work units ------------------------------------------------------------------------------

// One simulation and what it writes into its own folder; returns the dataset items it made, with
// file paths relative to that folder.
struct Unit {
  std::string name;
  std::function<std::vector<core::DatasetItem>(const std::string& dir)> make;
};

std::string unit_dir(const DatasetOptions& o, const Unit& u) { return (fs::path(o.out_dir) / u.name).string(); }

std::optional<core::DatasetIndex> read_unit(const std::string& dir) {
  if (!fs::exists(fs::path(dir) / "index.json")) return std::nullopt;
  try {
    return core::read_dataset_index(dir);
  } catch (const Error&) {
    return std::nullopt;  // damaged or a listed file missing: the unit is made again
  }
}

void check_generator_file(const std::string& kind, const DatasetOptions& o, int count) {
  core::ensure_directory(o.out_dir);
  const fs::path path = fs::path(o.out_dir) / "generator.json";
  json want = {{"format_version", kSimulatedDatasetVersion}, {"kind", kind}, {"seed", o.seed},
               {"quick", o.quick}, {"count", count}, {"instances", o.instances}, {"grasps", o.grasps}};
  if (o.balanced_categories) want["balanced_categories"] = true;  // absent = false (folders made before it)
  if (fs::exists(path)) {
    json have;
    try {
      have = json::parse(core::read_text_file(path.string()));
    } catch (const json::exception& e) {
      throw Error(path.string(), std::string("not valid JSON: ") + e.what());
    }
    have["balanced_categories"] = have.value("balanced_categories", false);
    want["balanced_categories"] = o.balanced_categories;
    for (const char* key : {"format_version", "kind", "seed", "quick", "count", "instances", "grasps", "balanced_categories"})
      if (have.value(key, json()) != want[key])
        throw Error(path.string(), std::string("the folder holds a dataset generated with other settings (") + key +
                                       " " + have.value(key, json()).dump() + ", now " + want[key].dump() +
                                       "); use another --out folder");
    return;
  }
  core::write_text_file(path.string(), want.dump(1) + "\n");
}

// The dataset's index from its unit folders; written to DIR/index.json when every unit is there.
core::DatasetIndex collect_index(const std::string& kind, const DatasetOptions& o, const std::vector<Unit>& units) {
  core::DatasetIndex index;
  index.kind = kind;
  index.seed = o.seed;
  index.quick = o.quick;
  bool complete = true;
  for (const Unit& u : units) {
    const auto part = read_unit(unit_dir(o, u));
    if (!part) {
      complete = false;
      continue;
    }
    for (const auto& item : part->items) index.items.push_back(item);
  }
  if (complete) core::write_dataset_index(o.out_dir, index);
  return index;
}

core::DatasetIndex run_units(const std::string& kind, const DatasetOptions& o, int count,
                             const std::vector<Unit>& units) {
  if (auto e = o.validate()) throw Error("DatasetOptions", *e);
  check_generator_file(kind, o, count);
  // This shard's units, made in parallel when a pool is given: each unit writes only its own folder and takes
  // its seeds from its own index, so the bytes do not depend on the thread count or the order of completion.
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < units.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard_count)) == o.shard_index) mine.push_back(k);
  core::parallel_for(
      o.pool, mine.size(),
      [&](std::size_t m) {
        const Unit& u = units[mine[m]];
        const std::string dir = unit_dir(o, u);
        if (read_unit(dir)) return;
        core::ensure_directory(dir);
        core::DatasetIndex part;
        part.kind = kind;
        part.seed = o.seed;
        part.quick = o.quick;
        part.items = u.make(dir);
        core::write_dataset_index(dir, part);  // written last: marks the unit complete
      },
      [&](std::size_t done) { core::report(o.progress, kind + " units", done, mine.size()); });
  return collect_index(kind, o, units);
}

// ---- writing helpers ---------------------------------------------------------------------------

std::string p(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

json pose_json(const Eigen::Isometry3d& T) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

json vec_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json garment_json(const Garment& g) {
  json names = json::array();
  for (int i = 0; i < core::kCharacteristicCount; ++i)
    if (g.characteristics.test(static_cast<std::size_t>(i))) names.push_back(core::characteristic_names()[i]);
  json j = {{"category", core::category_name(g.category)},
            {"characteristics", core::characteristics_to_string(g.characteristics)},
            {"characteristic_names", names},
            {"seed", g.seed},
            {"width_m", g.width_m},
            {"height_m", g.height_m},
            {"rest_spacing_m", g.rest_spacing_m},
            {"particles", g.particle_count()},
            {"color_class", color_class_name(g.appearance.color_class)},
            {"pattern", pattern_kind_name(g.appearance.pattern)},
            {"base_bgr", json::array({g.appearance.base_bgr[0], g.appearance.base_bgr[1], g.appearance.base_bgr[2]})},
            {"graphic_text", g.appearance.graphic_text},
            {"v_neck", g.appearance.v_neck}};
  if (const auto lc = core::lying_category(g.category)) j["lying_category"] = *lc;
  return j;
}

json scene_json(const Scene& s) {
  json params = json::object();
  for (const auto& [k, v] : s.parameters) params[k] = v;
  return {{"name", s.name}, {"parameters", params}, {"simulated_s", s.simulated_s}, {"settled", s.settled}};
}

std::string frame_file(int number, const std::string& suffix) { return core::frame_stem(number) + "." + suffix; }

/// Writes an RGB-D capture as frame `number` of `dir` (colour, depth, camera.json, mask) and adds the files.
void write_rgbd(const std::string& dir, int number, const RgbdCapture& c, std::map<std::string, std::string>& files) {
  core::write_frame(dir, number, c.frame);
  core::write_image(p(dir, frame_file(number, "mask.png")), c.mask);
  files["color"] = frame_file(number, "color.png");
  files["depth"] = frame_file(number, "depth.png");
  files["mask"] = frame_file(number, "mask.png");
  files["camera"] = "camera.json";
}

void write_mesh(const std::string& path, const core::Mesh& m) { core::write_ply(path, m); }

/// All garments of a world in one mesh (vertex ranges in `ranges`: [first, count] per garment).
core::Mesh combined_mesh(const ClothWorld& world, json& ranges) {
  core::Mesh all;
  ranges = json::array();
  for (int g = 0; g < world.garment_count(); ++g) {
    const core::Mesh m = world.garment_mesh(g);
    const int off = static_cast<int>(all.vertices.size());
    ranges.push_back(json::array({off, static_cast<int>(m.vertices.size())}));
    all.vertices.insert(all.vertices.end(), m.vertices.begin(), m.vertices.end());
    all.uvs.insert(all.uvs.end(), m.uvs.begin(), m.uvs.end());
    all.normals.insert(all.normals.end(), m.normals.begin(), m.normals.end());
    for (auto f : m.faces) all.faces.push_back({f[0] + off, f[1] + off, f[2] + off});
  }
  if (all.uvs.size() != all.vertices.size()) all.uvs.clear();
  if (all.normals.size() != all.vertices.size()) all.normals.clear();
  return all;
}

GarmentOptions garment_options(const DatasetOptions& o) {
  GarmentOptions g;
  g.rest_spacing_m = o.quick ? o.quick_rest_spacing_m : o.rest_spacing_m;
  if (o.quick) g.texture_px_per_m = 300.0;
  return g;
}

SceneOptions scene_options(const DatasetOptions& o) {
  SceneOptions s;
  if (o.quick) s.settle.max_time_s = 3.0;
  return s;
}

core::DatasetItem make_item(const std::string& id, int article, const Garment& g, int instance) {
  core::DatasetItem item;
  item.id = id;
  item.article = article;
  item.category = core::category_name(g.category);
  item.characteristics = g.characteristics;
  item.instance = instance;
  return item;
}

std::string fmt(const char* pattern, int a, int b = 0, int c = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, a, b, c);
  return buf;
}

// ---- lying -------------------------------------------------------------------------------------

// Articles per lying category: Table 3.1's counts scaled to `total` by largest remainder, at least one
// per category when total ≥ 7.
std::vector<int> lying_counts(int total) {
  const auto& base = core::lying_category_article_counts();
  int sum = 0;
  for (int b : base) sum += b;
  std::vector<int> n(base.size());
  std::vector<std::pair<double, int>> rem;
  int given = 0;
  for (std::size_t c = 0; c < base.size(); ++c) {
    const double exact = double(total) * base[c] / sum;
    n[c] = static_cast<int>(std::floor(exact));
    if (total >= static_cast<int>(base.size())) n[c] = std::max(n[c], 1);
    given += n[c];
    rem.push_back({exact - std::floor(exact), static_cast<int>(c)});
  }
  std::stable_sort(rem.begin(), rem.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; given < total && i < rem.size(); ++i, ++given) ++n[rem[i].second];
  for (std::size_t c = base.size(); given > total && c-- > 0;)
    while (given > total && n[c] > 1) --n[c], --given;
  return n;
}

core::Category lying_to_category(const std::string& name, core::Rng& rng) {
  if (name == "shirt") return rng.bernoulli(0.5) ? core::Category::kShortSleeveShirt : core::Category::kLongSleeveShirt;
  if (name == "cloth") return core::Category::kCloth;
  if (name == "pants") return core::Category::kPants;
  if (name == "shorts") return core::Category::kShorts;
  if (name == "dress") return core::Category::kDress;
  if (name == "socks") return core::Category::kSocks;
  if (name == "jacket") return core::Category::kJacket;
  throw Error("lying dataset", "unknown lying category " + name);
}

int lying_article_count(const DatasetOptions& o) {
  if (o.count > 0) return o.count;
  return o.quick ? 7 : 202;  // [Diss Table 3.1]: 85 + 30 + 25 + 25 + 10 + 22 + 5
}

std::vector<Unit> lying_units(const DatasetOptions& o) {
  const int articles = lying_article_count(o);
  // [Diss §3.3.2.2]: five instances per article, one flat canonical and four crumpled drops.
  const int instances = o.instances > 0 ? o.instances : (o.quick ? 2 : 5);
  std::vector<int> per_cat = lying_counts(articles);
  if (o.balanced_categories)
    for (std::size_t c = 0; c < per_cat.size(); ++c)
      per_cat[c] = articles / static_cast<int>(per_cat.size()) + (static_cast<int>(c) < articles % static_cast<int>(per_cat.size()));
  std::vector<std::string> cat_of_article;
  for (std::size_t c = 0; c < per_cat.size(); ++c)
    for (int k = 0; k < per_cat[c]; ++k) cat_of_article.push_back(core::lying_categories()[c]);
  std::vector<Unit> units;
  for (int a = 0; a < static_cast<int>(cat_of_article.size()); ++a)
    for (int i = 0; i < instances; ++i) {
      Unit u;
      u.name = fmt("a%04d_i%d", a, i);
      const std::string lying_cat = cat_of_article[a];
      u.make = [o, a, i, lying_cat, id = u.name](const std::string& dir) {
        const std::uint64_t article_seed = core::derive_seed(o.seed, static_cast<std::uint64_t>(a));
        core::Rng cat_rng(article_seed);
        const core::Category cat = lying_to_category(lying_cat, cat_rng);
        const Garment garment = make_garment(cat, core::derive_seed(article_seed, 1), garment_options(o));
        const SceneOptions so = scene_options(o);
        const WorldCameras cams(o.cameras);
        // A drop may leave the article out of the overhead camera's view (seed 2, article 168): it is dropped
        // again from another seed, as an operator would, up to kLyingDropAttempts times; the labels say so.
        constexpr int kLyingDropAttempts = 8;
        std::uint64_t scene_seed = core::derive_seed(article_seed, 100 + static_cast<std::uint64_t>(i));
        int attempt = 0;
        std::optional<Scene> scene;
        RgbdCapture c;
        for (;; ++attempt) {
          if (attempt > 0) scene_seed = core::derive_seed(scene_seed, 1000 + static_cast<std::uint64_t>(attempt));
          scene = i == 0 ? flat_scene(garment, scene_seed, so) : drop_onto_table_scene(garment, scene_seed, so);
          core::Rng rng(core::derive_seed(scene_seed, 7));
          c = cams.capture_overhead_rgbd(scene->world, rng);
          if (cv::countNonZero(c.mask == garment_mask_id(0)) > 0) break;
          if (attempt + 1 == kLyingDropAttempts)
            throw Error("lying dataset", id + ": the article is out of the camera's view after " +
                                             std::to_string(kLyingDropAttempts) + " drops");
        }
        core::DatasetItem item = make_item(id, a, garment, i);
        write_rgbd(dir, 0, c, item.files);
        write_mesh(p(dir, frame_file(0, "vertices.ply")), scene->world.garment_mesh(0));
        item.files["vertices"] = frame_file(0, "vertices.ply");
        json labels = {{"format_version", kSimulatedDatasetVersion},
                       {"kind", "lying"},
                       {"article", a},
                       {"instance", i},
                       {"pose", i == 0 ? "flat" : "drop"},
                       {"garment", garment_json(garment)},
                       {"garment_mask_id", garment_mask_id(0)},
                       {"scene", scene_json(*scene)},
                       {"T_world_camera", pose_json(cams.overhead_rgbd_pose())}};
        if (attempt > 0) labels["drop_attempts"] = attempt + 1;  // absent = the first drop was seen
        core::write_text_file(p(dir, "labels.json"), labels.dump(1) + "\n");
        item.files["labels"] = "labels.json";
        item.attributes["pose"] = i == 0 ? "flat" : "drop";
        item.attributes["lying_category"] = lying_cat;
        const auto gp = scene->parameters.find("grasp_particle");
        if (gp != scene->parameters.end()) item.attributes["grasp"] = std::to_string(static_cast<long long>(gp->second));
        return std::vector<core::DatasetItem>{item};
      };
      units.push_back(std::move(u));
    }
  return units;
}

// ---- hanging -----------------------------------------------------------------------------------

const std::vector<core::Category>& hanging_categories() {
  // [Diss §3.3.1]: short-sleeve shirts, pants, shorts, long-sleeve shirts, socks, underwear.
  static const std::vector<core::Category> c = {core::Category::kShortSleeveShirt, core::Category::kLongSleeveShirt,
                                                core::Category::kPants,           core::Category::kShorts,
                                                core::Category::kSocks,           core::Category::kUnderwear};
  return c;
}

std::vector<Unit> hanging_units(const DatasetOptions& o) {
  const int items = o.count > 0 ? o.count : (o.quick ? 2 : 5);  // [Diss §3.3.1]: five of each category
  const int grasps = o.grasps > 0 ? o.grasps : (o.quick ? 2 : 10);  // [Diss §3.3.1]: ten grasps per item
  std::vector<Unit> units;
  const auto& cats = hanging_categories();
  for (int c = 0; c < static_cast<int>(cats.size()); ++c)
    for (int k = 0; k < items; ++k)
      for (int g = 0; g < grasps; ++g) {
        const int article = c * items + k;
        Unit u;
        u.name = fmt("h%03d_g%02d", article, g);
        const core::Category cat = cats[c];
        u.make = [o, article, g, cat](const std::string& dir) {
          const std::uint64_t article_seed = core::derive_seed(o.seed, static_cast<std::uint64_t>(article));
          const Garment garment = make_garment(cat, core::derive_seed(article_seed, 1), garment_options(o));
          const std::uint64_t scene_seed = core::derive_seed(article_seed, 100 + static_cast<std::uint64_t>(g));
          HangResult hang = hang_scene(garment, scene_seed, scene_options(o));
          const WorldCameras cams(o.cameras);
          core::Rng rng(core::derive_seed(scene_seed, 7));
          // The side camera looks along +y; between the views the robot turns the item 90° about
          // the vertical, so the camera stays and the item turns [Diss §3.3.1].
          const double azimuth = kPi / 2;
          std::vector<core::DatasetItem> out;
          json views = json::array();
          for (int v = 0; v < 2; ++v) {
            const Scene& s = v == 0 ? hang.first : hang.rotated;
            const SideView view = cams.capture_side_view(s.world, 0, azimuth, rng);
            core::RgbdFrame frame;
            frame.color = view.color;
            frame.depth_m = view.depth_m;
            frame.camera = view.camera;
            core::write_frame(dir, v, frame);
            core::write_image(p(dir, frame_file(v, "mask.png")), view.mask);
            core::write_image(p(dir, frame_file(v, "silhouette.png")), view.silhouette);
            core::write_image(p(dir, frame_file(v, "background.png")), view.background);
            write_mesh(p(dir, frame_file(v, "vertices.ply")), s.world.garment_mesh(0));
            const std::string view_name = v == 0 ? "front" : "side";
            core::DatasetItem item =
                make_item(fmt("h%03d_g%02d_", article, g) + view_name, article, garment, g);
            item.files = {{"color", frame_file(v, "color.png")},       {"depth", frame_file(v, "depth.png")},
                          {"mask", frame_file(v, "mask.png")},         {"silhouette", frame_file(v, "silhouette.png")},
                          {"background", frame_file(v, "background.png")}, {"vertices", frame_file(v, "vertices.ply")},
                          {"camera", "camera.json"},                     {"labels", "labels.json"}};
            item.attributes = {{"view", view_name}, {"grasp", std::to_string(g)},
                               {"grasp_particle", std::to_string(hang.grasp_particle)}};
            out.push_back(item);
            views.push_back({{"view", view_name}, {"frame", v}, {"T_world_camera", pose_json(view.T_world_camera)},
                             {"scene", scene_json(s)}});
          }
          const json labels = {{"format_version", kSimulatedDatasetVersion},
                               {"kind", "hanging"},
                               {"article", article},
                               {"grasp", g},
                               {"grasp_particle", hang.grasp_particle},
                               {"grasp_point_m", vec_json(hang.grasp_point_m)},
                               {"garment", garment_json(garment)},
                               {"garment_mask_id", garment_mask_id(0)},
                               {"views", views}};
          core::write_text_file(p(dir, "labels.json"), labels.dump(1) + "\n");
          return out;
        };
        units.push_back(std::move(u));
      }
  return units;
}

// ---- pile --------------------------------------------------------------------------------------

/// The stereo pair beside a pile frame: 8-bit images, mask and ground-truth disparity of the left image as 16-bit
/// PNG in 1/256 px (0 = no surface), and stereo.json.
void write_stereo_pair(const std::string& dir, const OverheadCapture& c, const StereoOptions& so, core::DatasetItem& item) {
  core::write_image(p(dir, "left.png"), c.stereo.left);
  core::write_image(p(dir, "right.png"), c.stereo.right);
  core::write_image(p(dir, "left_mask.png"), c.stereo.mask);
  cv::Mat disp16;
  c.stereo.disparity_px.convertTo(disp16, CV_16U, 256.0);
  core::write_image(p(dir, "disparity.png"), disp16);
  const json stereo = {{"format_version", kSimulatedDatasetVersion},
                       {"fx", so.camera.fx},
                       {"fy", so.camera.fy},
                       {"cx", so.camera.cx},
                       {"cy", so.camera.cy},
                       {"width", so.camera.width},
                       {"height", so.camera.height},
                       {"baseline_m", so.baseline_m},
                       {"disparity_scale", 256},
                       {"right_gain", so.right_gain},
                       {"right_offset", so.right_offset},
                       {"T_world_left", pose_json(c.T_world_left)}};
  core::write_text_file(p(dir, "stereo.json"), stereo.dump(1) + "\n");
  for (const char* role : {"left", "right", "left_mask", "disparity", "stereo"})
    item.files[role] = std::string(role) + (std::string(role) == "stereo" ? ".json" : ".png");
}

/// Each garment of a pile as labels.json lists it, and the top item.
struct PileGarments {
  json per = json::array();
  json uncovered = json::array();
  int top = -1;  ///< mask id of the top item, -1 = none
};

/// Top item: among garments seen on at least 0.04 % of the image (the minimum region size of [Diss §3.2.2]), the one
/// with the largest mean true height over its visible pixels — what [Diss]'s largest-average-disparity rule
/// estimates. Covered fraction: 1 − visible / seen alone.
PileGarments label_pile_garments(const Scene& scene, const std::vector<Garment>& garments, const WorldCameras& cams,
                                 const OverheadCapture& c, const json& ranges) {
  PileGarments out;
  const double min_pixels = 0.0004 * c.rgbd.mask.total();
  const RenderScene full = scene_from_world(scene.world, cams.options().scene);
  double top_height = -1;
  for (int g = 0; g < static_cast<int>(garments.size()); ++g) {
    const std::uint8_t gid = garment_mask_id(g);
    const cv::Mat vis = c.rgbd.mask == gid;
    const int visible = cv::countNonZero(vis);
    const double mean_h = visible > 0 ? cv::mean(c.height_m, vis)[0] : 0.0;
    RenderScene alone;
    alone.light = full.light;
    for (const auto& obj : full.objects)
      if (obj.kind != SurfaceKind::kGarment || obj.instance_id == gid) alone.objects.push_back(obj);
    const RenderOutput ra = cams.renderer().render(alone, cams.options().kinect.camera, c.T_world_rgbd);
    const int alone_px = cv::countNonZero(ra.mask == gid);
    const double covered = alone_px > 0 ? 1.0 - double(visible) / alone_px : 1.0;
    if (visible >= min_pixels && mean_h > top_height) {
      top_height = mean_h;
      out.top = gid;
    }
    if (alone_px > 0 && covered < 0.02) out.uncovered.push_back(gid);
    out.per.push_back({{"mask_id", gid},
                       {"garment", garment_json(garments[static_cast<std::size_t>(g)])},
                       {"visible_px", visible},
                       {"visible_fraction", double(visible) / c.rgbd.mask.total()},
                       {"mean_visible_height_m", mean_h},
                       {"covered_fraction", covered},
                       {"vertex_range", ranges[static_cast<std::size_t>(g)]}});
  }
  return out;
}

/// Pile k of the dataset: 5–8 seeded garments of seeded categories (5 with quick), dropped, captured overhead.
std::vector<core::DatasetItem> make_pile(const DatasetOptions& o, int k, const std::string& id, const std::string& dir) {
  const std::uint64_t pile_seed = core::derive_seed(o.seed, static_cast<std::uint64_t>(k));
  core::Rng rng(pile_seed);
  const int n = o.quick ? 5 : rng.uniform_int(5, 8);
  std::vector<Garment> garments;
  const auto& cats = core::all_categories();
  for (int g = 0; g < n; ++g) {
    const core::Category cat = cats[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(cats.size()) - 1))];
    garments.push_back(make_garment(cat, core::derive_seed(pile_seed, 10 + static_cast<std::uint64_t>(g)), garment_options(o)));
  }
  Scene scene = pile_scene(garments, core::derive_seed(pile_seed, 1), scene_options(o));
  const WorldCameras cams(o.cameras);
  core::Rng srng(core::derive_seed(pile_seed, 7));
  const OverheadCapture c = cams.capture_overhead(scene.world, srng);
  core::DatasetItem item;
  item.id = id;
  write_rgbd(dir, 0, c.rgbd, item.files);
  write_stereo_pair(dir, c, cams.options().stereo, item);
  json ranges;
  write_mesh(p(dir, frame_file(0, "vertices.ply")), combined_mesh(scene.world, ranges));
  item.files["vertices"] = frame_file(0, "vertices.ply");

  const PileGarments pg = label_pile_garments(scene, garments, cams, c, ranges);
  const json labels = {{"format_version", kSimulatedDatasetVersion},
                       {"kind", "pile"},
                       {"pile", k},
                       {"garments", pg.per},
                       {"top_item", pg.top},
                       {"uncovered_items", pg.uncovered},
                       {"scene", scene_json(scene)},
                       {"T_world_camera", pose_json(c.T_world_rgbd)}};
  core::write_text_file(p(dir, "labels.json"), labels.dump(1) + "\n");
  item.files["labels"] = "labels.json";
  item.instance = k;
  if (pg.top > 0) {
    const Garment& tg = garments[static_cast<std::size_t>(pg.top - kMaskFirstGarment)];
    item.category = core::category_name(tg.category);
    item.characteristics = tg.characteristics;
  }
  item.attributes = {{"top_item", std::to_string(pg.top)}, {"garments", std::to_string(n)}};
  return std::vector<core::DatasetItem>{item};
}

std::vector<Unit> pile_units(const DatasetOptions& o) {
  const int piles = o.count > 0 ? o.count : (o.quick ? 1 : 20);
  std::vector<Unit> units;
  for (int k = 0; k < piles; ++k) {
    Unit u;
    u.name = fmt("p%04d", k);
    u.make = [o, k, id = u.name](const std::string& dir) { return make_pile(o, k, id, dir); };
    units.push_back(std::move(u));
  }
  return units;
}

// ---- unfold ------------------------------------------------------------------------------------

// Height PNG of docs/formats.md "Height images" (what the unfolding skill reads): 16-bit, units of
// 0.1 mm, 0 = not cloth; a cloth pixel lower than one unit is stored as 1.
constexpr double kHeightUnitsPerMetre = 10000.0;

cv::Mat height_png(const cv::Mat& height_m, const cv::Mat& cloth) {
  cv::Mat out(height_m.size(), CV_16U, cv::Scalar(0));
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (!cloth.at<std::uint8_t>(y, x)) continue;
      const double units = std::round(height_m.at<float>(y, x) * kHeightUnitsPerMetre);
      out.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::clamp(units, 1.0, 65535.0));
    }
  return out;
}

std::vector<Unit> unfold_units(const DatasetOptions& o) {
  const int per_config = o.count > 0 ? o.count : (o.quick ? 1 : 10);
  // [Diss §4.4.3]: dropped, folded over the table corner, placed.
  static const std::vector<std::string> kConfigs = {"dropped", "folded", "placed"};
  std::vector<Unit> units;
  for (int c = 0; c < static_cast<int>(kConfigs.size()); ++c)
    for (int k = 0; k < per_config; ++k) {
      Unit u;
      u.name = kConfigs[static_cast<std::size_t>(c)] + fmt("_%03d", k);
      const std::string config = kConfigs[static_cast<std::size_t>(c)];
      const int index = c * per_config + k;
      u.make = [o, config, k, index, id = u.name](const std::string& dir) {
        // One washcloth for the whole dataset, as [Diss ch. 4] uses one cloth; starts differ.
        const Garment cloth = make_garment(core::Category::kCloth, core::derive_seed(o.seed, 1'000'000), garment_options(o));
        const std::uint64_t scene_seed = core::derive_seed(o.seed, static_cast<std::uint64_t>(index));
        const SceneOptions so = scene_options(o);
        Scene scene = config == "dropped"  ? drop_scene(cloth, scene_seed, so)
                      : config == "folded" ? fold_over_edge_scene(cloth, scene_seed, so)
                                           : place_scene(cloth, scene_seed, so);
        const WorldCameras cams(o.cameras);
        core::Rng rng(core::derive_seed(scene_seed, 7));
        const OverheadCapture c = cams.capture_overhead(scene.world, rng);
        core::DatasetItem item = make_item(id, 0, cloth, k);
        write_rgbd(dir, 0, c.rgbd, item.files);
        // docs/formats.md "Height images": 16-bit, 0.1 mm units, 0 = not cloth, cloth pixels ≥ 1.
        const cv::Mat cloth_px = c.rgbd.mask == garment_mask_id(0);
        core::write_image(p(dir, frame_file(0, "height.png")), height_png(c.height_m, cloth_px));
        core::write_image(p(dir, frame_file(0, "height_measured.png")),
                          height_png(c.measured_height_m, cloth_px & (c.rgbd.frame.depth_m > 0)));
        write_mesh(p(dir, frame_file(0, "vertices.ply")), scene.world.garment_mesh(0));
        item.files["height"] = frame_file(0, "height.png");
        item.files["height_measured"] = frame_file(0, "height_measured.png");
        item.files["vertices"] = frame_file(0, "vertices.ply");
        item.files["labels"] = "labels.json";
        item.attributes = {{"configuration", config}};
        const json labels = {{"format_version", kSimulatedDatasetVersion},
                             {"kind", "unfold"},
                             {"configuration", config},
                             {"garment", garment_json(cloth)},
                             {"garment_mask_id", garment_mask_id(0)},
                             {"height_units_per_metre", kHeightUnitsPerMetre},
                             {"scene", scene_json(scene)},
                             {"T_world_camera", pose_json(c.T_world_rgbd)}};
        core::write_text_file(p(dir, "labels.json"), labels.dump(1) + "\n");
        return std::vector<core::DatasetItem>{item};
      };
      units.push_back(std::move(u));
    }
  return units;
}

// ---- track -------------------------------------------------------------------------------------

struct TrackArticle {
  std::string object;  // "shirt", "pants", "shorts", "poster"
};

std::vector<TrackArticle> track_articles(int count) {
  // [Diss §5.5]: seven shirts, one pair of pants, two shorts, two posters, interleaved so that a
  // smaller count still mixes kinds.
  static const std::vector<std::string> kOrder = {"shirt", "poster", "pants", "shorts", "shirt", "shirt",
                                                  "poster", "shorts", "shirt", "shirt", "shirt", "shirt"};
  std::vector<TrackArticle> out;
  for (int i = 0; i < count; ++i) out.push_back({kOrder[static_cast<std::size_t>(i) % kOrder.size()]});
  return out;
}

std::vector<Unit> track_units(const DatasetOptions& o) {
  const int count = o.count > 0 ? o.count : (o.quick ? 2 : 12);
  const auto articles = track_articles(count);
  std::vector<Unit> units;
  for (int a = 0; a < count; ++a) {
    Unit u;
    u.name = fmt("t%03d", a);
    const std::string object = articles[static_cast<std::size_t>(a)].object;
    u.make = [o, a, object, id = u.name](const std::string& dir) {
      const std::uint64_t article_seed = core::derive_seed(o.seed, static_cast<std::uint64_t>(a));
      core::Rng rng(article_seed);
      core::Category cat = core::Category::kCloth;
      if (object == "shirt") cat = rng.bernoulli(0.5) ? core::Category::kShortSleeveShirt : core::Category::kLongSleeveShirt;
      if (object == "pants") cat = core::Category::kPants;
      if (object == "shorts") cat = core::Category::kShorts;
      const Garment garment = make_garment(cat, core::derive_seed(article_seed, 1), garment_options(o));
      SceneOptions so = scene_options(o);
      // A poster board is semi-rigid [Diss §5.5.4]: bending almost without compliance.
      if (object == "poster") so.cloth.bend_compliance = 1e-7;
      HoldOptions hold;
      if (o.quick) {
        hold.phase_s = 0.6;
        hold.keyframe_dt_s = 0.15;
      }
      HoldResult hr = hold_scene(garment, core::derive_seed(article_seed, 2), so, hold);
      ClothWorld& world = hr.scene.world;
      const Eigen::Vector3d target(0.0, 0.0, hold.hold_height_m - 0.5 * garment.height_m);
      const Eigen::Isometry3d T = look_at(hold.camera_position_m, target);
      // Sequences: one per motion phase (translate, scale, in-plane, out-of-plane, regrasp).
      std::vector<std::pair<std::string, std::vector<int>>> seqs;
      for (int f = 0; f < static_cast<int>(hr.keyframes.size()); ++f) {
        const std::string& ph = hr.keyframes[static_cast<std::size_t>(f)].phase;
        if (seqs.empty() || seqs.back().first != ph) seqs.push_back({ph, {}});
        seqs.back().second.push_back(f);
      }
      std::vector<core::DatasetItem> out;
      int seq_no = 0;
      for (int variant = 0; variant < 2; ++variant) {
        WorldCameraOptions co = o.cameras;
        co.scene.plain_garments = variant == 1;
        co.scene.back_wall = true;  // a lab wall behind the held article, 1.5 m beyond it
        co.scene.back_wall_y_m = 1.5;
        const WorldCameras cams(co);
        const std::string vname = variant == 0 ? "textured" : "textureless";
        for (const auto& [phase, frames] : seqs) {
          const std::string sname = vname + "_" + phase;
          const std::string sdir = p(dir, sname);
          core::ensure_directory(sdir);
          core::Rng srng(core::derive_seed(article_seed, 1000 + static_cast<std::uint64_t>(seq_no++)));
          json jframes = json::array();
          for (int j = 0; j < static_cast<int>(frames.size()); ++j) {
            const HoldKeyframe& kf = hr.keyframes[static_cast<std::size_t>(frames[static_cast<std::size_t>(j)])];
            world.set_garment_positions(0, kf.positions);
            std::vector<HandPose> hands;
            json jh = json::array();
            for (const HandPose& h : kf.hands) {
              if (h.holding) hands.push_back(h);
              jh.push_back({{"T_world_hand", pose_json(h.T_world_hand)}, {"radius_m", h.radius_m},
                            {"length_m", h.length_m}, {"holding", h.holding}});
            }
            RgbdCapture c = cams.capture_rgbd(world, T, srng, hands);
            c.frame.t_s = kf.t_s;
            core::write_frame(sdir, j, c.frame);
            core::write_image(p(sdir, frame_file(j, "mask.png")), c.mask);
            write_mesh(p(sdir, frame_file(j, "vertices.ply")), world.garment_mesh(0));
            jframes.push_back({{"frame", j}, {"t_s", kf.t_s}, {"hands", jh}});
          }
          const json labels = {{"format_version", kSimulatedDatasetVersion},
                               {"kind", "track"},
                               {"article", a},
                               {"object", object},
                               {"motion", phase},
                               {"texture", vname},
                               {"garment", garment_json(garment)},
                               {"garment_mask_id", garment_mask_id(0)},
                               {"corner_particles", json::array({hr.corner_particles[0], hr.corner_particles[1]})},
                               {"T_world_camera", pose_json(T)},
                               {"frames", jframes}};
          core::write_text_file(p(sdir, "labels.json"), labels.dump(1) + "\n");
          core::DatasetItem item = make_item(id + "_" + sname, a, garment, variant);
          item.files = {{"sequence", sname}, {"camera", sname + "/camera.json"}, {"labels", sname + "/labels.json"}};
          item.attributes = {{"motion", phase},
                             {"texture", vname},
                             {"object", object},
                             {"frames", std::to_string(frames.size())}};
          out.push_back(item);
        }
      }
      return out;
    };
    units.push_back(std::move(u));
  }
  return units;
}

std::vector<Unit> units_of(const std::string& kind, const DatasetOptions& o) {
  if (kind == "pile") return pile_units(o);
  if (kind == "lying") return lying_units(o);
  if (kind == "hanging") return hanging_units(o);
  if (kind == "unfold") return unfold_units(o);
  if (kind == "track") return track_units(o);
  throw Error("dataset", "unknown kind \"" + kind + "\" (pile, lying, hanging, unfold, track)");
}

}  // namespace

std::optional<std::string> DatasetOptions::validate() const {
  if (out_dir.empty()) return "out_dir is empty";
  if (count < 0) return "count must be non-negative";
  if (instances < 0 || grasps < 0) return "instances and grasps must be non-negative";
  if (shard_count < 1) return "shard_count must be at least 1";
  if (shard_index < 0 || shard_index >= shard_count)
    return "shard_index must lie in [0, " + std::to_string(shard_count) + "), got " + std::to_string(shard_index);
  if (!(rest_spacing_m > 0) || !(quick_rest_spacing_m > 0)) return "rest spacings must be positive";
  if (auto e = cameras.validate()) return "cameras: " + *e;
  return std::nullopt;
}

core::DatasetIndex generate_dataset(const std::string& kind, const DatasetOptions& options) {
  if (auto e = options.validate()) throw Error("DatasetOptions", *e);
  // Absolute from here on: unit indexes read back give paths under the folder as given, and the
  // top index is written relative to it.
  DatasetOptions o = options;
  o.out_dir = fs::absolute(options.out_dir).lexically_normal().string();
  // Units run side by side on the pool's threads: one ray-casting thread each (the output does not depend on it).
  if (o.pool && o.pool->threads() > 1) o.cameras.render.threads = 1;
  o.cameras.truth_outputs = kRenderSensor;  // no dataset file holds the renders' hit images
  return run_units(kind, o, o.count, units_of(kind, o));
}

core::DatasetIndex generate_pile_dataset(const DatasetOptions& o) { return generate_dataset("pile", o); }
core::DatasetIndex generate_lying_dataset(const DatasetOptions& o) { return generate_dataset("lying", o); }
core::DatasetIndex generate_hanging_dataset(const DatasetOptions& o) { return generate_dataset("hanging", o); }
core::DatasetIndex generate_unfold_dataset(const DatasetOptions& o) { return generate_dataset("unfold", o); }
core::DatasetIndex generate_track_dataset(const DatasetOptions& o) { return generate_dataset("track", o); }

const std::vector<std::string>& dataset_kinds() {
  static const std::vector<std::string> k = {"pile", "lying", "hanging", "unfold", "track"};
  return k;
}

int dataset_unit_count(const std::string& kind, const DatasetOptions& options) {
  return static_cast<int>(units_of(kind, options).size());
}

namespace {

// The settings a dataset folder was generated with (its generator.json), as options that name the same units.
DatasetOptions generator_settings(const std::string& dir, std::string& kind, std::string& text) {
  const fs::path path = fs::path(dir) / "generator.json";
  if (!fs::exists(path)) throw Error(dir, "not a dataset folder (no generator.json)");
  text = core::read_text_file(path.string());
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error(path.string(), "not valid JSON");
  DatasetOptions o;
  try {
    if (j.at("format_version").get<int>() != kSimulatedDatasetVersion)
      throw Error(path.string(), "format_version " + j.at("format_version").dump() + ", this build reads " +
                                     std::to_string(kSimulatedDatasetVersion));
    kind = j.at("kind").get<std::string>();
    o.seed = j.at("seed").get<std::uint64_t>();
    o.quick = j.at("quick").get<bool>();
    o.count = j.at("count").get<int>();
    o.instances = j.at("instances").get<int>();
    o.grasps = j.at("grasps").get<int>();
    o.balanced_categories = j.value("balanced_categories", false);
  } catch (const json::exception& e) {
    throw Error(path.string(), std::string("missing or mistyped field: ") + e.what());
  }
  return o;
}

}  // namespace

core::DatasetIndex merge_dataset_shards(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw Error("dataset merge", "no shard folders given");
  if (out_dir.empty()) throw Error("dataset merge", "the output folder is empty");
  std::string kind, generator;
  DatasetOptions o = generator_settings(shard_dirs[0], kind, generator);
  for (std::size_t s = 1; s < shard_dirs.size(); ++s) {
    std::string k, g;
    generator_settings(shard_dirs[s], k, g);
    if (g != generator)
      throw Error(shard_dirs[s], "generated with other settings than " + shard_dirs[0] + " (generator.json differs)");
  }
  o.out_dir = fs::absolute(out_dir).lexically_normal().string();
  const std::vector<Unit> units = units_of(kind, o);
  // Where each unit comes from: the output folder itself (an earlier merge) or the first shard that has it.
  // Everything is checked before anything is copied: a merge with a unit missing writes nothing.
  std::vector<std::string> source(units.size());
  std::size_t missing = 0;
  std::string first_missing;
  for (std::size_t k = 0; k < units.size(); ++k) {
    if (read_unit(unit_dir(o, units[k]))) continue;
    for (const std::string& d : shard_dirs)
      if (read_unit((fs::path(d) / units[k].name).string())) {
        source[k] = (fs::path(d) / units[k].name).string();
        break;
      }
    if (source[k].empty() && missing++ == 0) first_missing = units[k].name;
  }
  if (missing > 0)
    throw Error("dataset merge", std::to_string(missing) + " of " + std::to_string(units.size()) + " " + kind +
                                     " units are in none of the shard folders (first: " + first_missing +
                                     "); run the missing shards first");
  check_generator_file(kind, o, o.count);
  for (std::size_t k = 0; k < units.size(); ++k) {
    if (source[k].empty()) continue;
    // Copied beside the target and renamed, so an interrupted merge leaves no half unit.
    const fs::path target = unit_dir(o, units[k]);
    const fs::path tmp = fs::path(o.out_dir) / ("." + units[k].name + ".merge-tmp");
    std::error_code ec;
    fs::remove_all(tmp, ec);
    fs::copy(source[k], tmp, fs::copy_options::recursive, ec);
    if (!ec) fs::remove_all(target, ec);
    if (!ec) fs::rename(tmp, target, ec);
    if (ec) {
      fs::remove_all(tmp);
      throw Error(target.string(), "cannot copy the unit from " + source[k] + ": " + ec.message());
    }
  }
  return collect_index(kind, o, units);
}

}  // namespace clothsense::simulation
