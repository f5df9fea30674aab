// clothsense.simulate: the world — garments, cloth scenes, the overhead RGB-D and stereo sensors with their ground
// truth as arrays, pulls, and the datasets of the experiments.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "clothsense/core/clothing.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/core/task_pool.hpp"
#include "clothsense/simulation/datasets.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_rig.hpp"

namespace clothsense::python {

namespace {

namespace sim = simulation;

py::dict mesh_dict(const core::Mesh& m) {
  py::array_t<double> v({static_cast<py::ssize_t>(m.vertices.size()), py::ssize_t{3}});
  py::array_t<std::int32_t> f({static_cast<py::ssize_t>(m.faces.size()), py::ssize_t{3}});
  py::array_t<double> uv({static_cast<py::ssize_t>(m.uvs.size()), py::ssize_t{2}});
  auto rv = v.mutable_unchecked<2>();
  auto rf = f.mutable_unchecked<2>();
  auto ru = uv.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) rv(static_cast<py::ssize_t>(i), c) = m.vertices[i][c];
  for (std::size_t i = 0; i < m.faces.size(); ++i)
    for (int c = 0; c < 3; ++c) rf(static_cast<py::ssize_t>(i), c) = m.faces[i][static_cast<std::size_t>(c)];
  for (std::size_t i = 0; i < m.uvs.size(); ++i)
    for (int c = 0; c < 2; ++c) ru(static_cast<py::ssize_t>(i), c) = m.uvs[i][c];
  py::dict d;
  d["vertices"] = v;
  d["faces"] = f;
  d["uvs"] = uv;
  return d;
}

py::list characteristic_list(const core::Characteristics& ch) {
  py::list out;
  const auto& names = core::characteristic_names();
  for (int k = 0; k < core::kCharacteristicCount; ++k)
    if (ch.test(static_cast<std::size_t>(k))) out.append(names[static_cast<std::size_t>(k)]);
  return out;
}

sim::Garment make(const std::string& category, std::uint64_t seed, double spacing_m) {
  const auto c = core::category_from_name(category);
  if (!c) throw Error("simulate", "unknown category '" + category + "'");
  sim::GarmentOptions go;
  go.rest_spacing_m = spacing_m;
  return sim::make_garment(*c, seed, go);
}

/// A simulated cell: the cloth world of a scene and its cameras.
struct World {
  sim::Scene scene;
  std::vector<sim::Garment> garments;
  std::shared_ptr<const sim::WorldCameras> cameras;
};

py::dict capture_dict(const sim::OverheadCapture& c) {
  py::dict d;
  d["color"] = to_numpy(c.rgbd.frame.color);
  d["depth_m"] = to_numpy(c.rgbd.frame.depth_m);
  d["camera"] = c.rgbd.frame.camera;
  d["mask"] = to_numpy(c.rgbd.mask);
  d["height_m"] = to_numpy(c.height_m);
  d["measured_height_m"] = to_numpy(c.measured_height_m);
  d["T_world_camera"] = Eigen::Matrix4d(c.T_world_rgbd.matrix());
  d["left"] = to_numpy(c.stereo.left);
  d["right"] = to_numpy(c.stereo.right);
  d["disparity_px"] = to_numpy(c.stereo.disparity_px);
  d["left_mask"] = to_numpy(c.stereo.mask);
  d["T_world_left"] = Eigen::Matrix4d(c.T_world_left.matrix());
  return d;
}

sim::Scene make_scene(const std::string& kind, const std::vector<sim::Garment>& garments, std::uint64_t seed) {
  sim::SceneOptions so;
  const sim::Garment& g = garments.front();
  if (kind == "drop") return sim::drop_scene(g, seed, so);
  if (kind == "flat") return sim::flat_scene(g, seed, so);
  if (kind == "fold") return sim::fold_over_edge_scene(g, seed, so);
  if (kind == "place") return sim::place_scene(g, seed, so);
  if (kind == "pile") return sim::pile_scene(garments, seed, so);
  throw Error("simulate.scene", "scene must be drop, flat, fold, place or pile, got '" + kind + "'");
}

void bind_world(py::module_& m) {
  py::class_<World>(m, "World", "A cloth scene on the table of the simulated cell, with its overhead cameras.")
      .def_property_readonly("garment_count", [](const World& w) { return w.scene.world.garment_count(); })
      .def_property_readonly("simulated_s", [](const World& w) { return w.scene.simulated_s; })
      .def_property_readonly("parameters", [](const World& w) { return w.scene.parameters; })
      .def(
          "garment_mesh", [](const World& w, int i) { return mesh_dict(w.scene.world.garment_mesh(i)); }, py::arg("i") = 0,
          "Garment i's true mesh now: vertices N x 3 (world, table z = 0, z up) [m], faces M x 3, uvs N x 2.")
      .def(
          "capture",
          [](const World& w, std::uint64_t seed) {
            core::Rng rng(seed);
            sim::OverheadCapture c;
            {
              py::gil_scoped_release release;
              c = w.cameras->capture_overhead(w.scene.world, rng);
            }
            return capture_dict(c);
          },
          py::arg("seed") = 1,
          "The overhead Kinect frame (color, depth_m, camera, mask = true instance ids, height_m = true height above "
          "the table, measured_height_m, T_world_camera) and stereo pair (left, right, disparity_px, left_mask, "
          "T_world_left); sensor noise seeded.")
      .def(
          "pull",
          [](World& w, const Eigen::Vector3d& grasp_point_m, const Eigen::Vector2d& direction, double distance_m,
             double lift_height_m) {
            sim::PullResult r;
            {
              py::gil_scoped_release release;
              r = sim::pull(w.scene.world, grasp_point_m, direction, distance_m, lift_height_m);
            }
            return r.grasped;
          },
          py::arg("grasp_point_m"), py::arg("direction"), py::arg("distance_m"), py::arg("lift_height_m") = 0.05,
          "One unfolding pull: grasp at the world point, lift, move along direction (x, y) by distance_m, release, "
          "settle. False when the gripper reached no cloth.");
}

}  // namespace

void bind_simulation(py::module_ m) {
  bind_world(m);
  m.def(
      "garment",
      [](const std::string& category, std::uint64_t seed, double spacing_m) {
        const sim::Garment g = make(category, seed, spacing_m);
        py::dict d;
        d["category"] = category;
        d["characteristics"] = characteristic_list(g.characteristics);
        d["texture"] = to_numpy(g.texture);
        d["particles"] = g.particle_count();
        d["width_m"] = g.width_m;
        d["height_m"] = g.height_m;
        return d;
      },
      py::arg("category"), py::arg("seed") = 1, py::arg("spacing_m") = 0.02,
      "A seeded garment: its true characteristics [Diss Table 3.2], texture atlas (BGR), particle count and size.");
  m.def(
      "scene",
      [](const std::string& kind, const std::string& category, std::uint64_t seed, int count, double spacing_m) {
        if (count < 1 || count > 20) throw Error("simulate.scene", "count must be in 1..20");
        std::vector<sim::Garment> garments{make(category, seed, spacing_m)};
        core::Rng rng(core::derive_seed(seed, 1));
        const auto& cats = core::all_categories();
        for (int k = 1; kind == "pile" && k < count; ++k) {
          const core::Category c = cats[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(cats.size()) - 1))];
          garments.push_back(make(core::category_name(c), core::derive_seed(seed, static_cast<std::uint64_t>(k + 1)), spacing_m));
        }
        py::gil_scoped_release release;
        return World{make_scene(kind, garments, seed), garments, std::make_shared<const sim::WorldCameras>()};
      },
      py::arg("kind"), py::arg("category") = "short_sleeve_shirt", py::kw_only(), py::arg("seed") = 1, py::arg("count") = 6,
      py::arg("spacing_m") = 0.02,
      "Simulates a seeded scene (drop, flat, fold, place, or a pile of count garments, the first of `category`) as "
      "`clothsense simulate scene` does, and returns the World.");
  m.def(
      "dataset",
      [](const std::string& kind, const std::string& out, std::uint64_t seed, int count, bool quick, int threads) {
        core::TaskPool pool(threads);  // throws for threads outside [1, 256]
        sim::DatasetOptions o;
        o.pool = &pool;
        o.out_dir = out;
        o.seed = seed;
        o.count = count;
        o.quick = quick;
        o.progress = interruptible();
        py::gil_scoped_release release;
        return sim::generate_dataset(kind, o).items.size();
      },
      py::arg("kind"), py::arg("out"), py::kw_only(), py::arg("seed") = 1, py::arg("count") = 0, py::arg("quick") = false,
      py::arg("threads") = 1,
      "Writes a labelled dataset (pile, lying, hanging, unfold, track) into folder out, as `clothsense simulate` does "
      "(docs/formats.md), its units on `threads` threads (the same bytes for any number); returns the number of "
      "items. A second call resumes.");
  m.attr("categories") = [] {
    std::vector<std::string> names;
    for (core::Category c : core::all_categories()) names.push_back(core::category_name(c));
    return names;
  }();
}

}  // namespace clothsense::python
