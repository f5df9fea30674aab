#pragma once
/// \file stereo_calibration.hpp
/// A rectified stereo rig: the left camera's intrinsics, the baseline, the disparity search range and
/// (optionally) where the left camera sits in the world. On disk: docs/formats.md, "Stereo calibration".

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "clothsense/core/camera.hpp"

namespace clothsense::stereo {

/// Rectified pair: both images share `camera`; the right camera sits `baseline_m` along the left camera's +x.
/// A point at depth z [m] appears in the right image shifted left by the disparity d = fx * B / z [px].
struct StereoCalibration {
  core::Camera camera;            ///< intrinsics of the (rectified) left image, shared by the right one
  double baseline_m = 0.1;        ///< distance between the optical centres [m]
  int min_disparity = 0;          ///< smallest disparity searched [px]
  int num_disparities = 64;       ///< number of disparities searched [px]: min .. min + num - 1
  /// Pose of the left camera in the world (table plane z = 0, z up); absent = heights and points are
  /// given in the camera frame only.
  std::optional<Eigen::Isometry3d> T_world_camera;

  std::optional<std::string> validate() const;  ///< nullopt = valid

  /// z = fx * B / d [m]; d must be > 0.
  double depth_from_disparity(double d_px) const { return camera.fx * baseline_m / d_px; }
  /// d = fx * B / z [px].
  double disparity_from_depth(double z_m) const { return camera.fx * baseline_m / z_m; }
};

/// Reads the JSON calibration file (docs/formats.md, "Stereo calibration", version 1). Throws clothsense::Error
/// naming the file and field when something is missing or invalid.
StereoCalibration read_stereo_calibration(const std::string& path);
/// Writes it (atomically).
void write_stereo_calibration(const std::string& path, const StereoCalibration& calibration);

}  // namespace clothsense::stereo
