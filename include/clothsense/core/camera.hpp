#pragma once
/// \file camera.hpp
/// Pinhole camera without distortion (DESIGN.md, "Conventions": x right, y down, z forward).

#include <Eigen/Core>
#include <optional>
#include <string>

namespace clothsense::core {

/// Pinhole intrinsics. Pixel (x, y) = (column, row), origin at the top-left pixel's centre.
struct Camera {
  double fx = 525.0;  ///< focal length along x [px]
  double fy = 525.0;  ///< focal length along y [px]
  double cx = 319.5;  ///< principal point x [px]
  double cy = 239.5;  ///< principal point y [px]
  int width = 640;    ///< image width [px]
  int height = 480;   ///< image height [px]

  /// nullopt when valid, else what is wrong ("fx must be positive, got -1").
  std::optional<std::string> validate() const;

  /// 3-D point in the camera frame [m] of pixel (x, y) at depth z [m] (z along the optical axis).
  Eigen::Vector3d back_project(double x_px, double y_px, double z_m) const {
    return {(x_px - cx) * z_m / fx, (y_px - cy) * z_m / fy, z_m};
  }
  /// Pixel of a camera-frame point [m]; the point must have z > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
  /// True when the pixel lies inside the image.
  bool contains(const Eigen::Vector2d& px) const {
    return px.x() >= -0.5 && px.y() >= -0.5 && px.x() < width - 0.5 && px.y() < height - 0.5;
  }
  /// The same camera for an image resized by `factor` (0.5 = half resolution).
  Camera scaled(double factor) const;

  /// Kinect-class default: 640x480, fx = fy = 525, principal point at the centre.
  static Camera kinect() { return Camera{}; }
};

bool operator==(const Camera& a, const Camera& b);

}  // namespace clothsense::core
