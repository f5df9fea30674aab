#pragma once
/// \file ply.hpp
/// PLY meshes and point clouds (docs/formats.md, "Meshes"): ASCII and binary little-endian;
/// vertex x y z, optional nx ny nz, red green blue (uchar), texture_u texture_v (float); faces as
/// `list uchar int vertex_indices`. Reading also accepts double/int vertex properties, `s t` /
/// `u v` for texture coordinates, `vertex_index`, and ignores unknown elements and properties.

#include <string>

#include "clothsense/core/mesh.hpp"
#include "clothsense/core/point_cloud.hpp"

namespace clothsense::core {

enum class PlyFormat { kAscii, kBinaryLittleEndian };

/// Writes a mesh (faces may be empty: a point cloud) atomically.
void write_ply(const std::string& path, const Mesh& mesh, PlyFormat format = PlyFormat::kBinaryLittleEndian);
/// Writes a point cloud (with its colours, if any) atomically.
void write_ply(const std::string& path, const PointCloud& cloud, PlyFormat format = PlyFormat::kBinaryLittleEndian);

/// Reads a PLY file. Throws clothsense::Error naming the file when it is missing, its header is
/// malformed, or it holds fewer vertices/faces than its header declares.
Mesh read_ply(const std::string& path);

}  // namespace clothsense::core
