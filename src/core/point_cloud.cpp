#include "clothsense/core/point_cloud.hpp"

#include <limits>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

namespace {
void check_inputs(const cv::Mat& depth_m, const Camera& camera, const cv::Mat& color, const cv::Mat& mask) {
  if (auto err = camera.validate()) throw Error("back_project", "camera: " + *err);
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("back_project", "expected CV_32F depth in metres");
  if (depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw Error("back_project", "depth " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                                    " does not match the camera's " + std::to_string(camera.width) + "x" +
                                    std::to_string(camera.height));
  if (!color.empty() && (color.size() != depth_m.size() || color.type() != CV_8UC3))
    throw Error("back_project", "colour must be CV_8UC3 of the depth's size");
  if (!mask.empty() && (mask.size() != depth_m.size() || mask.type() != CV_8UC1))
    throw Error("back_project", "mask must be CV_8U of the depth's size");
}
}  // namespace

cv::Mat back_project_organised(const cv::Mat& depth_m, const Camera& camera) {
  check_inputs(depth_m, camera, {}, {});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(depth_m.size(), CV_32FC3);
  const double ifx = 1.0 / camera.fx, ify = 1.0 / camera.fy;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    auto* o = out.ptr<cv::Vec3f>(y);
    const float ry = static_cast<float>((y - camera.cy) * ify);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = d[x];
      if (z > 0) {
        o[x] = cv::Vec3f(static_cast<float>((x - camera.cx) * ifx) * z, ry * z, z);
      } else {
        o[x] = cv::Vec3f(nan, nan, nan);
      }
    }
  }
  return out;
}

PointCloud back_project(const cv::Mat& depth_m, const Camera& camera, const cv::Mat& color, const cv::Mat& mask) {
  check_inputs(depth_m, camera, color, mask);
  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(cv::countNonZero(depth_m > 0));
  cloud.points.reserve(n);
  cloud.pixels.reserve(n);
  if (!color.empty()) cloud.colors.reserve(n);
  const double ifx = 1.0 / camera.fx, ify = 1.0 / camera.fy;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    const unsigned char* m = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    const float ry = static_cast<float>((y - camera.cy) * ify);
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = d[x];
      if (!(z > 0) || (m && !m[x])) continue;
      cloud.points.emplace_back(static_cast<float>((x - camera.cx) * ifx) * z, ry * z, z);
      cloud.pixels.emplace_back(x, y);
      if (!color.empty()) cloud.colors.push_back(color.at<cv::Vec3b>(y, x));
    }
  }
  return cloud;
}

PointCloud back_project(const RgbdFrame& frame, const cv::Mat& mask) {
  frame.validate();
  return back_project(frame.depth_m, frame.camera, frame.color, mask);
}

std::vector<Eigen::Vector2d> project(const std::vector<Eigen::Vector3f>& points, const Camera& camera) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : points) {
    if (p.z() > 0) {
      out.push_back(camera.project(p.cast<double>()));
    } else {
      out.emplace_back(nan, nan);
    }
  }
  return out;
}

}  // namespace clothsense::core
