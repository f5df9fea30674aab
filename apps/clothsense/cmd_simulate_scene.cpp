// clothsense simulate scene: one seeded cloth scene → PLY meshes with UVs, texture PNGs, labels.json.

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/ply.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/core/staged_folder.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "command.hpp"
#include "terminal.hpp"

namespace clothsense::app {

namespace {
struct SimulateSceneArgs {
  std::string scene;
  std::string category = "short_sleeve_shirt";
  std::uint64_t seed = 1;
  std::string out;
  double spacing_m = 0.02;
  double thickness_m = 0;
  int count = 4;
  bool heap = false;
  bool ascii = false;
  bool quiet = false;
};

nlohmann::json garment_json(const simulation::Garment& g) {
  nlohmann::json chars = nlohmann::json::array();
  for (int k = 0; k < core::kCharacteristicCount; ++k)
    if (g.characteristics.test(static_cast<std::size_t>(k))) chars.push_back(core::characteristic_names()[static_cast<std::size_t>(k)]);
  std::string bits;
  for (int k = 0; k < core::kCharacteristicCount; ++k) bits += g.characteristics.test(static_cast<std::size_t>(k)) ? '1' : '0';
  return {{"category", core::category_name(g.category)},
          {"lying_category", core::lying_category(g.category).value_or("")},
          {"characteristics", chars},
          {"characteristic_bits", bits},
          {"garment_seed", g.seed},
          {"particles", g.particle_count()},
          {"rest_spacing_m", g.rest_spacing_m},
          {"width_m", g.width_m},
          {"height_m", g.height_m},
          {"color_class", simulation::color_class_name(g.appearance.color_class)},
          {"pattern", simulation::pattern_kind_name(g.appearance.pattern)},
          {"base_bgr", g.appearance.base_bgr},
          {"graphic_text", g.appearance.graphic_text}};
}

nlohmann::json hand_json(const simulation::HandPose& h) {
  const Eigen::Matrix4d M = h.T_world_hand.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  const auto seg = h.segment();
  return {{"T_world_hand", rows},
          {"radius_m", h.radius_m},
          {"length_m", h.length_m},
          {"holding", h.holding},
          {"segment_m", {{seg[0].x(), seg[0].y(), seg[0].z()}, {seg[1].x(), seg[1].y(), seg[1].z()}}}};
}
/// The files of one scene's output folder and its labels.json as it is built.
struct SceneWriter {
  std::filesystem::path out;
  core::PlyFormat fmt;
  nlohmann::json labels;
  nlohmann::json files = nlohmann::json::array();

  std::string garment(const simulation::ClothWorld& world, int i, const std::string& stem) {
    const std::string ply = stem + ".ply";
    core::write_ply((out / ply).string(), world.garment_mesh(i), fmt);
    files.push_back(ply);
    return ply;
  }
  std::string texture(const simulation::Garment& g, int i) {
    const std::string png = "garment_" + std::to_string(i) + ".texture.png";
    core::write_image((out / png).string(), g.texture);
    files.push_back(png);
    return png;
  }
  void scene(const simulation::Scene& s) {
    labels["parameters"] = s.parameters;
    labels["simulated_s"] = s.simulated_s;
    labels["settled"] = s.settled;
  }
};

void write_single_scene(SceneWriter& w, const std::string& sc, const simulation::Garment& garment, std::uint64_t seed,
                        const simulation::SceneOptions& so) {
  const simulation::Scene s = sc == "drop"    ? simulation::drop_scene(garment, seed, so)
                              : sc == "flat"  ? simulation::flat_scene(garment, seed, so)
                              : sc == "fold"  ? simulation::fold_over_edge_scene(garment, seed, so)
                              : sc == "fold_half" ? simulation::fold_half_scene(garment, seed, so)
                                              : simulation::place_scene(garment, seed, so);
  nlohmann::json gj = garment_json(garment);
  gj["mesh"] = w.garment(s.world, 0, "garment_0");
  gj["texture"] = w.texture(garment, 0);
  w.labels["garments"] = {gj};
  w.scene(s);
  if (sc == "fold_half") {
    const simulation::LayerGap gap = simulation::fold_layer_gap(s.world);
    w.labels["layer_gap"] = {{"median_m", gap.median_m}, {"p95_m", gap.p95_m}, {"min_m", gap.min_m}, {"samples", gap.samples}};
  }
}

/// The first garment and count - 1 seeded others.
void write_pile_scene(SceneWriter& w, const simulation::Garment& garment, const SimulateSceneArgs& args,
                      const simulation::GarmentOptions& go, const simulation::SceneOptions& so) {
  std::vector<simulation::Garment> garments{garment};
  core::Rng rng(core::derive_seed(args.seed, 1));
  for (int k = 1; k < args.count; ++k) {
    const auto& cats = core::all_categories();
    const core::Category c = cats[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(cats.size()) - 1))];
    garments.push_back(simulation::make_garment(c, core::derive_seed(args.seed, static_cast<std::uint64_t>(k + 1)), go));
  }
  const simulation::Scene s = simulation::pile_scene(garments, args.seed, so);
  w.labels["garments"] = nlohmann::json::array();
  for (int k = 0; k < static_cast<int>(garments.size()); ++k) {
    nlohmann::json gj = garment_json(garments[static_cast<std::size_t>(k)]);
    gj["mesh"] = w.garment(s.world, k, "garment_" + std::to_string(k));
    gj["texture"] = w.texture(garments[static_cast<std::size_t>(k)], k);
    w.labels["garments"].push_back(gj);
  }
  const simulation::PileFootprint f = simulation::pile_footprint(s.world);
  w.labels["footprint"] = {{"covered_m2", f.covered_m2}, {"flat_m2", f.flat_m2},
                           {"covered_fraction", f.covered_fraction()}, {"max_stacked", f.max_stacked}};
  w.scene(s);
}

void write_hang_scene(SceneWriter& w, const simulation::Garment& garment, std::uint64_t seed, const simulation::SceneOptions& so) {
  const simulation::HangResult h = simulation::hang_scene(garment, seed, so);
  nlohmann::json gj = garment_json(garment);
  gj["mesh"] = w.garment(h.first.world, 0, "garment_0");
  gj["mesh_rotated"] = w.garment(h.rotated.world, 0, "garment_0.rotated");
  gj["texture"] = w.texture(garment, 0);
  w.labels["garments"] = {gj};
  w.scene(h.rotated);
  w.labels["grasp_particle"] = h.grasp_particle;
  w.labels["grasp_point_m"] = {h.grasp_point_m.x(), h.grasp_point_m.y(), h.grasp_point_m.z()};
  w.labels["rotation_rad"] = M_PI / 2;
}

void write_hold_scene(SceneWriter& w, const simulation::Garment& garment, std::uint64_t seed, const simulation::SceneOptions& so) {
  const simulation::HoldResult r = simulation::hold_scene(garment, seed, so);
  nlohmann::json gj = garment_json(garment);
  gj["texture"] = w.texture(garment, 0);
  w.labels["garments"] = {gj};
  w.labels["corner_particles"] = r.corner_particles;
  nlohmann::json keys = nlohmann::json::array();
  simulation::ClothWorld scratch = r.scene.world;  // computes each keyframe's normals
  for (std::size_t k = 0; k < r.keyframes.size(); ++k) {
    const auto& kf = r.keyframes[k];
    char name[64];
    std::snprintf(name, sizeof name, "keyframe_%04zu.ply", k);
    scratch.set_garment_positions(0, kf.positions);
    core::write_ply((w.out / name).string(), scratch.garment_mesh(0), w.fmt);
    w.files.push_back(name);
    keys.push_back({{"t_s", kf.t_s}, {"phase", kf.phase}, {"mesh", name}, {"hands", {hand_json(kf.hands[0]), hand_json(kf.hands[1])}}});
  }
  w.labels["keyframes"] = keys;
  w.scene(r.scene);
}

int run_simulate_scene(const SimulateSceneArgs& args) {
  const auto category = core::category_from_name(args.category);
  if (!category) throw Error("simulate scene", "unknown category '" + args.category + "'");
  simulation::GarmentOptions go;
  go.rest_spacing_m = args.spacing_m;
  go.layer_separation_m = args.thickness_m;
  simulation::SceneOptions so;
  so.cloth.layer_thickness_m = args.thickness_m;
  so.progress = progress_bar(args.quiet);
  if (args.heap) so.pile_style = simulation::PileStyle::kHeap;
  core::StagedFolder out(args.out);  // all or nothing: the files appear in OUT once the scene is complete
  SceneWriter w{std::filesystem::path(out.path()), args.ascii ? core::PlyFormat::kAscii : core::PlyFormat::kBinaryLittleEndian,
                {{"format_version", 1}, {"scene", args.scene}, {"seed", args.seed},
                 {"units", "metres, world frame z up, table top z = 0"}}};
  const simulation::Garment garment = simulation::make_garment(*category, args.seed, go);
  const simulation::Table& tb = so.table;
  if (args.thickness_m > 0) w.labels["layer_thickness_m"] = args.thickness_m;
  w.labels["table"] = {{"x_min", tb.x_min}, {"x_max", tb.x_max}, {"y_min", tb.y_min}, {"y_max", tb.y_max}, {"height_m", tb.height_m}};
  const std::string& sc = args.scene;
  if (sc == "drop" || sc == "flat" || sc == "fold" || sc == "fold_half" || sc == "place") write_single_scene(w, sc, garment, args.seed, so);
  else if (sc == "pile") write_pile_scene(w, garment, args, go, so);
  else if (sc == "hang") write_hang_scene(w, garment, args.seed, so);
  else write_hold_scene(w, garment, args.seed, so);
  end_progress();
  w.files.push_back("labels.json");
  w.labels["files"] = w.files;
  core::write_text_file((w.out / "labels.json").string(), w.labels.dump(2) + "\n");
  out.commit();
  std::printf("scene %s, %s seed %llu: %zu particles, %.2f s simulated%s\nwrote %zu files to %s\n", sc.c_str(),
              args.category.c_str(), static_cast<unsigned long long>(args.seed), garment.particle_count(),
              w.labels.value("simulated_s", 0.0), w.labels.value("settled", true) ? "" : " (time cap reached)", w.files.size(),
              args.out.c_str());
  return 0;
}

}  // namespace

Command register_simulate_scene(CLI::App& app) {
  auto args = std::make_shared<SimulateSceneArgs>();
  CLI::App* sub = group_command(app, "simulate")
                      .add_subcommand("scene",
                                      "Simulate one seeded cloth scene and write its garment meshes.\n"
                                      "Writes OUT/garment_<i>.ply (binary PLY: positions, normals, texture_u/v),\n"
                                      "OUT/garment_<i>.texture.png (BGR atlas: front panel left half, back right half)\n"
                                      "and OUT/labels.json (category, characteristics, scene parameters, files).\n"
                                      "hang writes garment_0.ply (settled) and garment_0.rotated.ply (after 90 degrees);\n"
                                      "hold writes keyframe_NNNN.ply per keyframe and the two hand poses in labels.json.");
  sub->add_option("scene", args->scene, "drop | flat | fold | fold_half | place | pile | hang | hold")
      ->required()
      ->check(CLI::IsMember(simulation::scene_names()));
  sub->add_option("--category", args->category,
                  "garment category: short_sleeve_shirt, long_sleeve_shirt, pants, shorts, dress, socks, cloth, jacket, "
                  "underwear (pile: the first garment; the others are seeded)");
  add_seed_option(sub, args->seed, "seed of the garment and the scene");
  sub->add_option("--out", args->out, "output folder (created if needed)")->required();
  sub->add_option("--spacing", args->spacing_m, "particle rest spacing in metres (coarser = faster; 0.02 ≈ 2k particles per shirt)")
      ->check(CLI::Range(0.005, 0.1));
  sub->add_option("--thickness", args->thickness_m,
                  "thin layers: cloth-cloth contact at this thickness a layer in metres (e.g. 0.002), garments built at "
                  "it; 0 = cloth one particle spacing thick")
      ->check(CLI::Range(0.0, 0.05));
  sub->add_option("--count", args->count, "pile: number of garments")->check(CLI::Range(1, 20));
  sub->add_flag("--heap", args->heap,
                "pile: drop the garments into a basket (20 cm radius) and lift it off, so the pile heaps; without it "
                "each garment falls 35 cm onto the pile and spreads");
  sub->add_flag("--ascii", args->ascii, "write ASCII PLY instead of binary little-endian");
  sub->add_flag("--quiet", args->quiet, "no progress bar");
  return {sub, [args]() -> int { return run_simulate_scene(*args); }};
}

}  // namespace clothsense::app
