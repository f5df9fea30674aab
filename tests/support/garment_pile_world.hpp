#pragma once
// Three flat garments stacked on the table, turned and shifted (the render bench's pile, smaller): the scene of the
// rasteriser and SIMD-path tests.

#include <Eigen/Geometry>
#include <cmath>

#include "clothsense/core/clothing.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"

namespace clothsense::test {

inline simulation::ClothWorld garment_pile_world() {
  simulation::ClothWorld w;
  const core::Category cats[3] = {core::Category::kShortSleeveShirt, core::Category::kPants, core::Category::kCloth};
  for (int i = 0; i < 3; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.9 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.08 * std::cos(2.0 * i), 0.06 * std::sin(2.0 * i), 0.01 * (i + 1));
    w.add_garment(simulation::make_garment(cats[i], 100 + i), T);
  }
  return w;
}

}  // namespace clothsense::test
