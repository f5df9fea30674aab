#pragma once
/// \file mesh.hpp
/// A triangle mesh with optional per-vertex colours, normals and texture coordinates.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace clothsense::core {

/// Indexed triangle mesh. Attribute arrays are empty or hold one entry per vertex.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;        ///< [m]
  std::vector<std::array<int, 3>> faces;        ///< counter-clockwise seen from the front
  std::vector<Eigen::Vector3f> normals;         ///< unit, optional
  std::vector<std::array<unsigned char, 3>> colors;  ///< RGB, optional
  std::vector<Eigen::Vector2f> uvs;             ///< texture coordinates in [0, 1], optional (v down)

  /// Throws clothsense::Error when an attribute array has the wrong length or a face index is out of range.
  void validate(const std::string& where = "mesh") const;
};

}  // namespace clothsense::core
