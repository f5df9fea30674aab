#pragma once
// Set-up shared by the thin-layer tests: a garment built at a given particle spacing (and front-panel height), and
// scene options with cloth layers of a given thickness.

#include <cstdint>

#include "clothsense/core/clothing.hpp"
#include "clothsense/simulation/garment.hpp"
#include "clothsense/simulation/scenes.hpp"

namespace clothsense::test::thin_layers {

constexpr double kThicknessM = 0.002;  // a cotton layer

inline simulation::Garment make(core::Category c, std::uint64_t seed, double h, double layer_separation_m = 0) {
  simulation::GarmentOptions o;
  o.rest_spacing_m = h;
  o.texture_px_per_m = 200;
  o.layer_separation_m = layer_separation_m;
  return simulation::make_garment(c, seed, o);
}

inline simulation::SceneOptions thin_scene(double thickness_m = kThicknessM) {
  simulation::SceneOptions o;
  o.cloth.layer_thickness_m = thickness_m;
  return o;
}

}  // namespace clothsense::test::thin_layers
