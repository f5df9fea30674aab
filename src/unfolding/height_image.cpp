#include "clothsense/unfolding/height_image.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/image_file.hpp"
#include "clothsense/core/mask_regions.hpp"
#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/geometry/plane_fit.hpp"

namespace clothsense::unfolding {

namespace {

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

// --- TableView ---------------------------------------------------------------------------------

TableView TableView::orthographic(int width, int height, double pixel_size_m) {
  TableView v;
  v.camera.width = width;
  v.camera.height = height;
  v.camera.cx = (width - 1) / 2.0;
  v.camera.cy = (height - 1) / 2.0;
  v.pixel_size_m = pixel_size_m;
  if (auto e = v.validate()) throw Error("orthographic table view", *e);
  return v;
}

TableView TableView::overhead(const core::Camera& camera, double camera_height_m) {
  TableView v;
  v.camera = camera;
  // Camera axes in the world: x -> +x, y (image down) -> -y, z (optical axis) -> -z (down).
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  v.T_world_camera.linear() = R;
  v.T_world_camera.translation() = Eigen::Vector3d(0, 0, camera_height_m);
  if (!(camera_height_m > 0)) throw Error("overhead table view", "camera height must be positive");
  if (auto e = v.validate()) throw Error("overhead table view", *e);
  return v;
}

std::optional<std::string> TableView::validate() const {
  if (camera.width <= 0 || camera.height <= 0) return "image size must be positive";
  if (pixel_size_m < 0 || !std::isfinite(pixel_size_m)) return "pixel_size_m must be >= 0 and finite";
  if (!is_orthographic()) {
    if (auto e = camera.validate()) return e;
    if (!T_world_camera.matrix().allFinite()) return "T_world_camera is not finite";
  }
  return std::nullopt;
}

Eigen::Vector3d TableView::pixel_to_world(double x_px, double y_px, double height_m) const {
  if (is_orthographic())
    return {(x_px - camera.cx) * pixel_size_m, -(y_px - camera.cy) * pixel_size_m, height_m};
  const Eigen::Vector3d ray_c((x_px - camera.cx) / camera.fx, (y_px - camera.cy) / camera.fy, 1.0);
  const Eigen::Vector3d o = T_world_camera.translation();
  const Eigen::Vector3d d = T_world_camera.linear() * ray_c;
  const double s = (height_m - o.z()) / d.z();
  if (!(s > 0) || !std::isfinite(s)) {
    std::ostringstream m;
    m << "the ray of pixel (" << x_px << ", " << y_px << ") does not reach the plane z = " << height_m << " m";
    throw Error("table view", m.str());
  }
  return o + s * d;
}

Eigen::Vector2d TableView::world_to_pixel(const Eigen::Vector3d& p) const {
  if (is_orthographic()) return {p.x() / pixel_size_m + camera.cx, -p.y() / pixel_size_m + camera.cy};
  return camera.project(T_world_camera.inverse() * p);
}

double TableView::pixel_area_m2(double x_px, double y_px) const {
  if (is_orthographic()) return pixel_size_m * pixel_size_m;
  const Eigen::Vector3d dx = pixel_to_world(x_px + 0.5, y_px, 0) - pixel_to_world(x_px - 0.5, y_px, 0);
  const Eigen::Vector3d dy = pixel_to_world(x_px, y_px + 0.5, 0) - pixel_to_world(x_px, y_px - 0.5, 0);
  return dx.cross(dy).norm();
}

// --- HeightImage -------------------------------------------------------------------------------

void HeightImage::validate(const std::string& where) const {
  if (height_m.empty()) throw Error(where, "empty height image");
  if (height_m.type() != CV_32FC1) throw Error(where, "height must be CV_32F single channel");
  if (cloth_mask.type() != CV_8UC1) throw Error(where, "cloth mask must be CV_8U single channel");
  if (cloth_mask.size() != height_m.size())
    throw Error(where, "mask " + size_str(cloth_mask.cols, cloth_mask.rows) + " does not match height " +
                           size_str(height_m.cols, height_m.rows));
  if (view.camera.width != height_m.cols || view.camera.height != height_m.rows)
    throw Error(where, "view " + size_str(view.camera.width, view.camera.height) + " does not match height " +
                           size_str(height_m.cols, height_m.rows));
  if (auto e = view.validate()) throw Error(where, *e);
  if (!cv::checkRange(height_m)) throw Error(where, "height holds NaN or infinite values");
}

Eigen::Vector3d HeightImage::surface_point(double x_px, double y_px) const {
  const int x = std::clamp(static_cast<int>(std::lround(x_px)), 0, height_m.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(y_px)), 0, height_m.rows - 1);
  return view.pixel_to_world(x_px, y_px, std::max(0.0f, height_m.at<float>(y, x)));
}

HeightImage make_height_image(const cv::Mat& height_m, const TableView& view, double min_cloth_height_m) {
  if (height_m.empty() || height_m.type() != CV_32FC1) throw Error("make_height_image", "height must be non-empty CV_32F");
  HeightImage img;
  img.height_m = height_m.clone();
  img.cloth_mask = height_m > min_cloth_height_m;
  img.height_m.setTo(0.0f, ~img.cloth_mask);
  img.view = view;
  img.validate("make_height_image");
  return img;
}

std::optional<std::string> HeightFromDepthOptions::validate() const {
  if (!(min_cloth_height_m >= 0)) return "min_cloth_height_m must be >= 0";
  if (!(max_cloth_height_m > min_cloth_height_m)) return "max_cloth_height_m must exceed min_cloth_height_m";
  if (open_radius_px < 0) return "open_radius_px must be >= 0";
  return std::nullopt;
}

namespace {

cv::Mat clean_mask(const cv::Mat& mask, const HeightFromDepthOptions& o) {
  cv::Mat m = mask.clone();
  if (o.open_radius_px > 0) {
    const int k = 2 * o.open_radius_px + 1;
    cv::morphologyEx(m, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  if (o.keep_largest_component) m = core::largest_component(m);
  return m;
}

}  // namespace

HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const Eigen::Isometry3d& T_world_camera, const HeightFromDepthOptions& options) {
  if (auto e = options.validate()) throw Error("height from depth options", *e);
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("height_image_from_depth", "depth must be non-empty CV_32F");
  if (depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw Error("height_image_from_depth", "depth " + size_str(depth_m.cols, depth_m.rows) +
                                              " does not match camera " + size_str(camera.width, camera.height));
  core::check_depth_m(depth_m, "height_image_from_depth");
  HeightImage img;
  img.view.camera = camera;
  img.view.T_world_camera = T_world_camera;
  img.height_m = cv::Mat::zeros(depth_m.size(), CV_32F);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d t = T_world_camera.translation();
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* d = depth_m.ptr<float>(y);
    float* h = img.height_m.ptr<float>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      if (d[x] <= 0) continue;
      const Eigen::Vector3d p = R * camera.back_project(x, y, d[x]) + t;
      h[x] = static_cast<float>(p.z());
    }
  }
  const cv::Mat in_range = (img.height_m > options.min_cloth_height_m) & (img.height_m < options.max_cloth_height_m);
  img.cloth_mask = clean_mask(in_range, options);
  img.height_m.setTo(0.0f, ~img.cloth_mask);
  img.validate("height_image_from_depth");
  return img;
}

std::optional<std::string> TablePlaneOptions::validate() const {
  if (!(inlier_distance_m > 0)) return "inlier_distance_m must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (sample_stride_px < 1) return "sample_stride_px must be >= 1";
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1)) return "min_inlier_fraction must be in [0, 1]";
  return std::nullopt;
}

std::optional<TablePlaneFit> fit_table_plane(const cv::Mat& depth_m, const core::Camera& camera,
                                             const TablePlaneOptions& options) {
  if (auto e = options.validate()) throw Error("table plane options", *e);
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw Error("fit_table_plane", "depth must be non-empty CV_32F");
  if (depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw Error("fit_table_plane", "depth " + size_str(depth_m.cols, depth_m.rows) + " does not match camera " +
                                       size_str(camera.width, camera.height));
  core::check_depth_m(depth_m, "fit_table_plane");
  geometry::PlaneRansacOptions ransac;
  ransac.inlier_m = options.inlier_distance_m;
  ransac.iterations = options.iterations;
  ransac.seed = options.seed;
  ransac.refinements = 2;
  int n = 0;
  const auto plane = geometry::fit_depth_plane(depth_m, camera, options.sample_stride_px, ransac, &n);
  if (!plane || plane->score < 3) return std::nullopt;
  // The camera centre (origin) is on the positive side: n·0 + d > 0.
  const Eigen::Vector3d best_n = plane->plane.normal;
  const double best_d = plane->plane.offset;
  const int best_count = plane->inliers;
  TablePlaneFit fit;
  fit.normal_camera = best_n;
  fit.d = best_d;
  fit.inlier_fraction = static_cast<double>(best_count) / n;
  if (fit.inlier_fraction < options.min_inlier_fraction) return std::nullopt;
  // World frame: z = n, origin = foot of the camera centre on the plane, x = camera x projected.
  const Eigen::Vector3d z = best_n;
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z * z.y();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_camera_world;
  R_camera_world.col(0) = x;
  R_camera_world.col(1) = y;
  R_camera_world.col(2) = z;
  const Eigen::Vector3d origin_camera = -best_d * z;  // foot of the perpendicular from the camera centre
  Eigen::Isometry3d T_camera_world = Eigen::Isometry3d::Identity();
  T_camera_world.linear() = R_camera_world;
  T_camera_world.translation() = origin_camera;
  fit.T_world_camera = T_camera_world.inverse();
  return fit;
}

HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const TablePlaneOptions& plane_options, const HeightFromDepthOptions& options) {
  const auto fit = fit_table_plane(depth_m, camera, plane_options);
  if (!fit) throw Error("height_image_from_depth", "no table plane found in the depth image");
  return height_image_from_depth(depth_m, camera, fit->T_world_camera, options);
}

// --- PNG ---------------------------------------------------------------------------------------

HeightImage read_height_png(const std::string& path, const std::optional<TableView>& view, double units_per_metre) {
  if (!(units_per_metre > 0)) throw Error(path, "units_per_metre must be positive");
  const cv::Mat raw = core::read_image_file(path, cv::IMREAD_UNCHANGED);
  if (raw.type() != CV_16UC1) throw Error(path, "a height PNG must be 16-bit single channel");
  core::check_sensor_image_size(raw, path);
  HeightImage img;
  raw.convertTo(img.height_m, CV_32F, 1.0 / units_per_metre);
  img.cloth_mask = raw > 0;
  img.view = view ? *view : TableView::orthographic(raw.cols, raw.rows, 0.001);
  img.validate(path);
  return img;
}

void write_height_png(const std::string& path, const HeightImage& image, double units_per_metre) {
  image.validate(path);
  if (!(units_per_metre > 0)) throw Error(path, "units_per_metre must be positive");
  cv::Mat raw(image.height_m.size(), CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      if (!image.cloth_mask.at<std::uint8_t>(y, x)) continue;
      const double v = std::round(std::max(0.0f, image.height_m.at<float>(y, x)) * units_per_metre);
      raw.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::clamp(v, 1.0, 65535.0));
    }
  core::write_image(path, raw);
}

}  // namespace clothsense::unfolding
