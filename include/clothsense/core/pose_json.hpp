#pragma once
/// \file pose_json.hpp
/// A rigid pose T (4 x 4, [R t; 0 0 0 1]) in the JSON files clothsense reads: 16 numbers row-major, or 4 rows of 4
/// (docs/formats.md, "Stereo calibration" and "Simulated datasets").

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

namespace clothsense::core {

/// The pose in `value`: 16 numbers (row-major) or 4 arrays of 4. Throws clothsense::Error naming `path` and `field`
/// when it is neither, not finite, its last row is not 0 0 0 1 or its rotation is not orthonormal.
Eigen::Isometry3d pose_from_json(const nlohmann::json& value, const std::string& path, const std::string& field);

}  // namespace clothsense::core
