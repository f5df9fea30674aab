#pragma once
// Analytic RGB-D rendering of a rectangular plane in front of a far wall, for tracking tests: every pixel's
// ray is intersected with the plane exactly, so depth is exact and the true 3-D point of any mesh vertex
// follows from the known rigid motion.

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::test {

struct PlanePose {
  Eigen::Vector3d centre_m{0, 0, 1.0};
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< plane axes u = R e_x, v = R e_y, normal R e_z
};

struct PlaneScene {
  double width_m = 0.40, height_m = 0.30;
  double wall_depth_m = 2.0;     ///< 0 = no reading behind the plane
  cv::Mat texture;               ///< BGR, covers the plane; empty = uniform colour
  cv::Vec3b uniform{40, 140, 200};
  cv::Vec3b wall{110, 110, 110};
  core::Camera camera = core::Camera::kinect();

  /// Random blobs of random colours on a mid-grey plane, `w` x `h` texels (seeded).
  static cv::Mat random_texture(std::uint64_t seed, int w = 400, int h = 300) {
    core::Rng rng(seed);
    cv::Mat t(h, w, CV_8UC3, cv::Scalar(128, 128, 128));
    for (int k = 0; k < 260; ++k) {
      const cv::Scalar c(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
      const cv::Point p(rng.uniform_int(0, w - 1), rng.uniform_int(0, h - 1));
      if (rng.bernoulli(0.5))
        cv::circle(t, p, rng.uniform_int(3, 14), c, cv::FILLED, cv::LINE_AA);
      else
        cv::rectangle(t, cv::Rect(p.x, p.y, rng.uniform_int(4, 24), rng.uniform_int(4, 24)), c, cv::FILLED);
    }
    cv::GaussianBlur(t, t, cv::Size(3, 3), 0.8);
    return t;
  }

  core::RgbdFrame render(const PlanePose& pose) const {
    core::RgbdFrame f;
    f.camera = camera;
    f.color = cv::Mat(camera.height, camera.width, CV_8UC3);
    f.depth_m = cv::Mat(camera.height, camera.width, CV_32F);
    const Eigen::Vector3d u = pose.R.col(0), v = pose.R.col(1), n = pose.R.col(2);
    auto hit = [&](double x, double y, Eigen::Vector2d& st, double& z) {
      const Eigen::Vector3d d((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      const double t = n.dot(pose.centre_m) / n.dot(d);
      const Eigen::Vector3d X = t * d;
      st = Eigen::Vector2d((X - pose.centre_m).dot(u), (X - pose.centre_m).dot(v));
      z = X.z();
      return std::abs(st.x()) <= width_m / 2 && std::abs(st.y()) <= height_m / 2 && t > 0;
    };
    auto texel = [&](const Eigen::Vector2d& st) -> cv::Vec3f {
      if (texture.empty()) return cv::Vec3f(uniform[0], uniform[1], uniform[2]);
      const double tx = (st.x() / width_m + 0.5) * (texture.cols - 1), ty = (st.y() / height_m + 0.5) * (texture.rows - 1);
      cv::Mat px;
      cv::getRectSubPix(texture, cv::Size(1, 1), cv::Point2f(static_cast<float>(tx), static_cast<float>(ty)), px);
      const cv::Vec3b b = px.at<cv::Vec3b>(0, 0);
      return cv::Vec3f(b[0], b[1], b[2]);
    };
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        Eigen::Vector2d st;
        double z;
        const bool on = hit(x, y, st, z);
        f.depth_m.at<float>(y, x) = on ? static_cast<float>(z) : static_cast<float>(wall_depth_m);
        // colour: 2x2 supersampled
        cv::Vec3f acc(0, 0, 0);
        for (int sy = 0; sy < 2; ++sy)
          for (int sx = 0; sx < 2; ++sx) {
            Eigen::Vector2d s2;
            double z2;
            acc += hit(x - 0.25 + 0.5 * sx, y - 0.25 + 0.5 * sy, s2, z2)
                       ? texel(s2)
                       : cv::Vec3f(wall[0], wall[1], wall[2]);
          }
        acc *= 0.25f;
        f.color.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(acc[0]), cv::saturate_cast<uchar>(acc[1]),
                                                cv::saturate_cast<uchar>(acc[2]));
      }
    return f;
  }
};

}  // namespace clothsense::test
