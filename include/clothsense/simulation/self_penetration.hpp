#pragma once
/// \file self_penetration.hpp
/// Counts where a cloth mesh passes through itself: edges that cross a triangle they do not touch.

#include <cstddef>
#include <utility>
#include <vector>

#include "clothsense/core/mesh.hpp"

namespace clothsense::simulation {

struct SelfPenetration {
  std::size_t edges = 0;            ///< unique mesh edges
  std::size_t crossing_edges = 0;   ///< edges that cross at least one non-adjacent triangle
  double fraction() const { return edges ? static_cast<double>(crossing_edges) / static_cast<double>(edges) : 0.0; }
};

/// An edge crosses a triangle when the open segment meets the triangle's interior and the triangle
/// shares no vertex with the edge. `joined` lists vertex pairs that count as one vertex (the seams
/// of a garment, whose two particles coincide). Uses a uniform grid over triangle bounding boxes,
/// so it is roughly linear in the mesh size; exact up to a 1e-6 relative tolerance at the borders.
SelfPenetration count_self_penetrations(const core::Mesh& mesh, const std::vector<std::pair<int, int>>& joined = {});

}  // namespace clothsense::simulation
