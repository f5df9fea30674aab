#pragma once
/// \file lying_scene.hpp
/// Constructed overhead RGB-D frames of a textured article lying on a table, for the lying
/// low-level feature tests and bench: a table plane at a known depth seen by a downward camera,
/// an elliptical article with a smooth wavy height and seeded texture blobs.

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::test {

struct LyingScene {
  core::RgbdFrame frame;
  cv::Mat mask;  ///< CV_8U, 255 = article
};

/// `semi_axes_px` of the article ellipse (default ~20k pixels), rotated by `angle_deg`; the
/// table at `table_depth_m`, the article up to `wave_height_m` above it.
inline LyingScene make_lying_scene(std::uint64_t seed, cv::Size2d semi_axes_px = {100, 64}, double angle_deg = 20.0,
                                   double table_depth_m = 1.0, double wave_height_m = 0.03) {
  core::Rng rng(seed);
  LyingScene s;
  s.frame.camera = core::Camera::kinect();
  const int W = s.frame.camera.width, H = s.frame.camera.height;
  s.frame.color = cv::Mat(H, W, CV_8UC3, cv::Scalar(200, 200, 200));  // light table
  s.frame.depth_m = cv::Mat(H, W, CV_32F, cv::Scalar(static_cast<float>(table_depth_m)));
  s.mask = cv::Mat::zeros(H, W, CV_8U);
  const cv::Point centre(W / 2, H / 2);
  cv::ellipse(s.mask, centre, cv::Size(static_cast<int>(semi_axes_px.width), static_cast<int>(semi_axes_px.height)),
              angle_deg, 0, 360, cv::Scalar(255), cv::FILLED);
  // Article colour and texture: a base colour, stripes and random blobs.
  const cv::Scalar base(rng.uniform(40, 200), rng.uniform(40, 200), rng.uniform(40, 200));
  cv::Mat art(H, W, CV_8UC3, base);
  for (int y = 0; y < H; y += 16) cv::line(art, {0, y}, {W - 1, y + 40}, base * 0.5, 3);
  for (int i = 0; i < 60; ++i) {
    const cv::Point p(rng.uniform_int(0, W - 1), rng.uniform_int(0, H - 1));
    const cv::Scalar c(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    if (rng.bernoulli(0.5)) {
      cv::circle(art, p, rng.uniform_int(3, 12), c, cv::FILLED);
    } else {
      cv::rectangle(art, cv::Rect(p.x, p.y, rng.uniform_int(4, 20), rng.uniform_int(4, 20)), c, cv::FILLED);
    }
  }
  art.copyTo(s.frame.color, s.mask);
  // Height: a smooth random wave inside the mask, depth = table - height.
  const double kx = rng.uniform(0.02, 0.06), ky = rng.uniform(0.02, 0.06), ph = rng.uniform(0, 6.28);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      if (!s.mask.at<std::uint8_t>(y, x)) continue;
      const double h = 0.5 * wave_height_m * (1.0 + std::sin(kx * x + ph) * std::cos(ky * y));
      s.frame.depth_m.at<float>(y, x) = static_cast<float>(table_depth_m - h);
    }
  }
  return s;
}

}  // namespace clothsense::test
