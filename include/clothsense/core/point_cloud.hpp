#pragma once
/// \file point_cloud.hpp
/// Back-projection of depth images into point clouds, and projection back.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/rgbd_frame.hpp"

namespace clothsense::core {

/// An unorganised point cloud in the camera frame [m], with optional per-point colour (BGR) and the
/// pixel each point came from.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<cv::Vec3b> colors;     ///< empty or one per point (BGR)
  std::vector<cv::Point> pixels;     ///< empty or one per point: the source pixel (x, y)

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

/// Organised cloud: CV_32FC3 of the image's size, (X, Y, Z) in the camera frame [m];
/// NaN in all three channels where the depth has no reading.
cv::Mat back_project_organised(const cv::Mat& depth_m, const Camera& camera);

/// Unorganised cloud of the valid pixels, row-major order. `mask` (CV_8U, optional) keeps only
/// pixels where it is non-zero. `color` (CV_8UC3, optional) fills `colors`.
PointCloud back_project(const cv::Mat& depth_m, const Camera& camera, const cv::Mat& color = {},
                        const cv::Mat& mask = {});

/// The frame's cloud with colours (valid depth only).
PointCloud back_project(const RgbdFrame& frame, const cv::Mat& mask = {});

/// Pixels of camera-frame points; points with z <= 0 get NaN.
std::vector<Eigen::Vector2d> project(const std::vector<Eigen::Vector3f>& points, const Camera& camera);

}  // namespace clothsense::core
