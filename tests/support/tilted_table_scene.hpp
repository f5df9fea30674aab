#pragma once
// A toy RGB-D pile on a tilted table, for the support-plane foreground of the isolation skill: a textured grey table
// plane seen by a camera pitched about its x axis, and flat boxes (image rectangles) raised to known heights above
// it, one of which may run off the right border. Depth is exact (ray-plane intersection), colour has seeded noise.

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::test {

struct TiltedTableBox {
  cv::Rect rect_px;   ///< where its top is seen [px]
  double height_m;    ///< above the table
  cv::Vec3b color;    ///< BGR
};

struct TiltedTableScene {
  core::Camera camera{300, 300, 199.5, 149.5, 400, 300};
  double pitch_deg = 20;       ///< table normal tilted from the optical axis by this, about the camera x axis
  double distance_m = 1.0;     ///< camera centre to the table plane [m]
  std::vector<TiltedTableBox> boxes;
  std::uint64_t seed = 1;

  /// The table in the camera frame: height(X) = normal . X + offset, normal toward the camera.
  Eigen::Vector3d normal() const {
    const double a = pitch_deg * M_PI / 180.0;
    return Eigen::Vector3d(0, -std::sin(a), -std::cos(a));
  }
  /// A world frame on the table (z up, origin under the camera): T_world_camera.
  Eigen::Isometry3d T_world_camera() const {
    const Eigen::Vector3d z = normal();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R_world_camera;
    R_world_camera.row(0) = x.transpose();
    R_world_camera.row(1) = y.transpose();
    R_world_camera.row(2) = z.transpose();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_camera;
    T.translation() = Eigen::Vector3d(0, 0, distance_m);  // camera centre at height distance_m
    return T;
  }

  /// The frame and each pixel's box (index + 1, 0 = table).
  core::RgbdFrame render(cv::Mat* instance = nullptr) const {
    core::RgbdFrame f;
    f.camera = camera;
    f.color = cv::Mat(camera.height, camera.width, CV_8UC3);
    f.depth_m = cv::Mat(camera.height, camera.width, CV_32F);
    cv::Mat id(camera.height, camera.width, CV_32S, cv::Scalar(0));
    core::Rng rng(seed);
    const Eigen::Vector3d n = normal();
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        double h = 0;
        cv::Vec3b c(110, 110, 110);
        for (std::size_t b = 0; b < boxes.size(); ++b)
          if (boxes[b].rect_px.contains(cv::Point(x, y))) {
            h = boxes[b].height_m;
            c = boxes[b].color;
            id.at<int>(y, x) = static_cast<int>(b) + 1;
          }
        // height(z r) = z n.r + distance = h, r = ((x - cx) / fx, (y - cy) / fy, 1)
        const Eigen::Vector3d r((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
        f.depth_m.at<float>(y, x) = static_cast<float>((h - distance_m) / n.dot(r));
        for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(c[k] + rng.normal(0, 2.0));
        f.color.at<cv::Vec3b>(y, x) = c;
      }
    if (instance) *instance = id;
    return f;
  }
};

}  // namespace clothsense::test
