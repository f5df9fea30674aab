#pragma once
// A toy laundry pile for the isolation tests: flat textured rectangles stacked at known heights on a textured table,
// seen by a rectified overhead stereo pair looking straight down. Gives the left and right images, the true
// disparity of the left image and the true instance of every left pixel.

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "clothsense/core/rng.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"

namespace clothsense::test {

/// One item: an axis-aligned rectangle [m, world x/y] lying flat at height_m, with a base colour and a texture.
struct PileLayer {
  double x0_m, y0_m, x1_m, y1_m;
  double height_m;
  cv::Vec3b color;  ///< BGR base colour
};

struct PileStereoScene {
  stereo::StereoCalibration calibration;
  double camera_height_m = 1.0;      ///< the camera looks straight down from here
  std::vector<PileLayer> layers;     ///< drawn in order of height (higher hides lower)
  cv::Vec3b table_color{90, 90, 90};
  double texture_amplitude = 40;     ///< grey levels of the fine texture on every item
  double table_texture_amplitude = 40;  ///< and on the table
  double texture_cell_m = 0.004;     ///< texture resolution [m]
  std::uint64_t seed = 1;

  /// Camera: x right, y down, z forward = world -z; the camera sits at (0, 0, camera_height_m). So the world point
  /// (X, Y, h) is seen at camera (X, -Y, H - h).
  static Eigen::Isometry3d overhead_pose(double camera_height_m) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    T.translation() = Eigen::Vector3d(0, 0, camera_height_m);
    return T;
  }

  /// A default rig: 400x300, fx = fy = 300, baseline 0.2 m, camera 1 m above the table; disparities 50..73.
  static PileStereoScene standard(std::uint64_t seed) {
    PileStereoScene s;
    s.seed = seed;
    s.calibration.camera = core::Camera{300, 300, 199.5, 149.5, 400, 300};
    s.calibration.baseline_m = 0.2;
    s.calibration.min_disparity = 50;
    s.calibration.num_disparities = 24;
    s.calibration.T_world_camera = overhead_pose(s.camera_height_m);
    return s;
  }

  struct Rendered {
    cv::Mat left, right;     ///< BGR
    cv::Mat disparity_px;    ///< CV_32F, true disparity of each left pixel
    cv::Mat instance;        ///< CV_32S, layer index + 1 of each left pixel, 0 = table
  };

  /// Renders both views; `right_gain` multiplies the right image's grey levels (photometric inconsistency) and
  /// `noise_sigma` adds seeded Gaussian noise [grey levels] to both.
  Rendered render(double right_gain = 1.0, double noise_sigma = 0.0) const {
    const core::Camera& c = calibration.camera;
    Rendered r;
    r.left = view(0.0, &r.disparity_px, &r.instance);
    r.right = view(calibration.baseline_m, nullptr, nullptr);
    if (right_gain != 1.0) r.right.convertTo(r.right, CV_8UC3, right_gain);
    if (noise_sigma > 0) {
      core::Rng rng(seed ^ 0xA5A5);
      for (cv::Mat* m : {&r.left, &r.right})
        for (int y = 0; y < c.height; ++y)
          for (int x = 0; x < c.width; ++x)
            for (int k = 0; k < 3; ++k) {
              uchar& v = m->at<cv::Vec3b>(y, x)[k];
              v = cv::saturate_cast<uchar>(v + rng.normal(0, noise_sigma));
            }
    }
    return r;
  }

 private:
  /// Texture value in [-1, 1] at world (X, Y) of surface `surface` (0 = table): a hashed value per cell, bilinear.
  double texture(double X, double Y, int surface) const {
    const double u = X / texture_cell_m, v = Y / texture_cell_m;
    const double fu = std::floor(u), fv = std::floor(v);
    auto cell = [&](long long i, long long j) {
      std::uint64_t h = seed * 0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(i) * 0xBF58476D1CE4E5B9ULL) ^
                        (static_cast<std::uint64_t>(j) * 0x94D049BB133111EBULL) ^ static_cast<std::uint64_t>(surface + 1);
      h ^= h >> 31;
      h *= 0xD6E8FEB86659FD93ULL;
      h ^= h >> 32;
      return static_cast<double>(h & 0xFFFF) / 32767.5 - 1.0;
    };
    const auto i = static_cast<long long>(fu), j = static_cast<long long>(fv);
    const double a = u - fu, b = v - fv;
    return (1 - a) * (1 - b) * cell(i, j) + a * (1 - b) * cell(i + 1, j) + (1 - a) * b * cell(i, j + 1) +
           a * b * cell(i + 1, j + 1);
  }

  /// The view of a camera at world x offset `offset_m` (0 = left, baseline = right).
  cv::Mat view(double offset_m, cv::Mat* disparity, cv::Mat* instance) const {
    const core::Camera& c = calibration.camera;
    cv::Mat img(c.height, c.width, CV_8UC3);
    if (disparity) *disparity = cv::Mat(c.height, c.width, CV_32F);
    if (instance) *instance = cv::Mat(c.height, c.width, CV_32S);
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        // Highest layer first: the first surface the ray meets.
        int hit = -1;
        double hit_h = 0;
        for (int i = 0; i < static_cast<int>(layers.size()); ++i) {
          const PileLayer& L = layers[static_cast<std::size_t>(i)];
          const double Z = camera_height_m - L.height_m;
          const double X = (x - c.cx) * Z / c.fx + offset_m, Y = -(y - c.cy) * Z / c.fy;
          if (X >= L.x0_m && X < L.x1_m && Y >= L.y0_m && Y < L.y1_m && (hit < 0 || L.height_m > hit_h)) {
            hit = i;
            hit_h = L.height_m;
          }
        }
        const double Z = camera_height_m - hit_h;
        const double X = (x - c.cx) * Z / c.fx + offset_m, Y = -(y - c.cy) * Z / c.fy;
        const cv::Vec3b base = hit < 0 ? table_color : layers[static_cast<std::size_t>(hit)].color;
        const double t = (hit < 0 ? table_texture_amplitude : texture_amplitude) * texture(X, Y, hit + 1);
        cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uchar>(base[k] + t);
        if (disparity) disparity->at<float>(y, x) = static_cast<float>(calibration.disparity_from_depth(Z));
        if (instance) instance->at<int>(y, x) = hit + 1;
      }
    return img;
  }
};

}  // namespace clothsense::test
