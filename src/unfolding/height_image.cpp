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
  if (!(smoothing_sigma_px >= 0 && smoothing_sigma_px <= 50)) return "smoothing_sigma_px must be in [0, 50]";
  if (floor_refits < 0 || floor_refits > 20) return "floor_refits must be in [0, 20]";
  if (!(floor_band_m > 0)) return "floor_band_m must be positive";
  if (!(low_noise_factor >= 0 && high_noise_factor >= low_noise_factor))
    return "noise factors must be >= 0 with high_noise_factor >= low_noise_factor";
  if (!(min_low_m > 0 && min_high_m >= min_low_m)) return "min_low_m must be positive and min_high_m >= min_low_m";
  if (!(max_cloth_height_m > min_high_m)) return "max_cloth_height_m must exceed min_high_m";
  if (!(max_hole_fraction >= 0 && max_hole_fraction <= 1)) return "max_hole_fraction must be in [0, 1]";
  return std::nullopt;
}

HeightFromDepthOptions HeightFromDepthOptions::diss() {
  HeightFromDepthOptions o;
  o.hysteresis = false;
  o.open_radius_px = 1;
  return o;
}

namespace {

cv::Mat open_mask(const cv::Mat& mask, int radius_px) {
  cv::Mat m = mask.clone();
  if (radius_px > 0) {
    const int k = 2 * radius_px + 1;
    cv::morphologyEx(m, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  return m;
}

// [Diss]'s mask: one threshold on the raw heights, the opening, the largest region.
cv::Mat threshold_mask(const cv::Mat& height_m, const HeightFromDepthOptions& o) {
  const cv::Mat in_range = (height_m > o.min_cloth_height_m) & (height_m < o.max_cloth_height_m);
  cv::Mat m = open_mask(in_range, o.open_radius_px);
  if (o.keep_largest_component) m = core::largest_component(m);
  return m;
}

// Normalised convolution: the Gaussian-weighted mean of the valid heights around each pixel. `support` receives
// where enough valid pixels contribute (weight > 5 % of a full neighbourhood's).
cv::Mat smooth_valid(const cv::Mat& height_m, const cv::Mat& valid, double sigma_px, cv::Mat* support) {
  if (sigma_px <= 0) {
    *support = valid.clone();
    return height_m.clone();
  }
  cv::Mat w, hw, ws, hs;
  valid.convertTo(w, CV_32F, 1.0 / 255.0);
  hw = height_m.mul(w);
  cv::GaussianBlur(hw, hs, cv::Size(), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  cv::GaussianBlur(w, ws, cv::Size(), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  *support = ws > 0.05f;
  cv::divide(hs, cv::max(ws, 0.05f), hs);
  hs.setTo(0.0f, ~*support);
  return hs;
}

// The floor's residual shape: f(u, v) = c0 + c1 u + c2 v + c3 u² + c4 u v + c5 v², u, v = pixel offsets from the
// image centre in units of half the width, fitted by least squares to every 4th pixel within
// (-5 band, band) of the surface of the round before (the first round: of the plane, f = 0).
cv::Mat floor_surface(const cv::Mat& hs, const cv::Mat& support, const HeightFromDepthOptions& o) {
  cv::Mat surf = cv::Mat::zeros(hs.size(), CV_32F);
  const double cx = 0.5 * hs.cols, cy = 0.5 * hs.rows, s = 2.0 / hs.cols;
  for (int round = 0; round < o.floor_refits; ++round) {
    Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
    int n = 0;
    for (int y = 0; y < hs.rows; y += 4)
      for (int x = 0; x < hs.cols; x += 4) {
        if (!support.at<std::uint8_t>(y, x)) continue;
        const double h = hs.at<float>(y, x), r = h - surf.at<float>(y, x);
        if (!(r < o.floor_band_m && r > -5 * o.floor_band_m)) continue;
        const double u = (x - cx) * s, v = (y - cy) * s;
        Eigen::Matrix<double, 6, 1> a;
        a << 1, u, v, u * u, u * v, v * v;
        AtA += a * a.transpose();
        Atb += a * h;
        ++n;
      }
    if (n < 60) break;  // too little floor to shape: keep the surface of the round before
    const Eigen::Matrix<double, 6, 1> c = AtA.ldlt().solve(Atb);
    if (!c.allFinite()) break;
    for (int y = 0; y < hs.rows; ++y) {
      float* f = surf.ptr<float>(y);
      const double v = (y - cy) * s;
      for (int x = 0; x < hs.cols; ++x) {
        const double u = (x - cx) * s;
        f[x] = static_cast<float>(c[0] + c[1] * u + c[2] * v + c[3] * u * u + c[4] * u * v + c[5] * v * v);
      }
    }
  }
  return surf;
}

// Beyond [Diss]: the hysteresis mask of HeightFromDepthOptions' documentation. `height_m` (raw heights above the
// plane, 0 without depth) is replaced by the smoothed heights above the floor surface on the cloth, 0 elsewhere.
cv::Mat hysteresis_mask(cv::Mat& height_m, const cv::Mat& valid, const HeightFromDepthOptions& o, HeightMaskStats* stats) {
  cv::Mat support;
  cv::Mat r = smooth_valid(height_m, valid, o.smoothing_sigma_px, &support);
  r -= floor_surface(r, support, o);
  r.setTo(0.0f, ~support);
  // The floor's noise: below the floor surface lies floor alone, so E[r² | r < 0] = sigma² (half-normal).
  double s2 = 0;
  long n = 0;
  for (int y = 0; y < r.rows; ++y) {
    const float* p = r.ptr<float>(y);
    const std::uint8_t* sp = support.ptr<std::uint8_t>(y);
    for (int x = 0; x < r.cols; ++x)
      if (sp[x] && p[x] < 0) s2 += static_cast<double>(p[x]) * p[x], ++n;
  }
  const double sigma = n > 0 ? std::sqrt(s2 / n) : 0.0;
  const double low = std::max(o.min_low_m, o.low_noise_factor * sigma);
  const double high = std::max(o.min_high_m, o.high_noise_factor * sigma);
  const cv::Mat weak = support & (r > low) & (r < o.max_cloth_height_m);
  const cv::Mat strong = weak & (r > high);
  // Hysteresis: the weak regions that hold a strong pixel.
  cv::Mat labels;
  const int count = cv::connectedComponents(weak, labels, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(count), 0);
  for (int y = 0; y < r.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const std::uint8_t* st = strong.ptr<std::uint8_t>(y);
    for (int x = 0; x < r.cols; ++x)
      if (st[x]) keep[static_cast<std::size_t>(l[x])] = 1;
  }
  keep[0] = 0;
  cv::Mat m = cv::Mat::zeros(r.size(), CV_8U);
  for (int y = 0; y < r.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* mp = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < r.cols; ++x) mp[x] = keep[static_cast<std::size_t>(l[x])] ? 255 : 0;
  }
  m = open_mask(m, o.open_radius_px);
  if (o.keep_largest_component) m = core::largest_component(m);
  // Holes: the 4-connected background regions that do not reach the image border, up to max_hole_fraction of the
  // cloth's area.
  const cv::Mat before = m.clone();
  cv::Mat bg_labels, bg_stats, bg_centroids;
  const int bg = cv::connectedComponentsWithStats(~m, bg_labels, bg_stats, bg_centroids, 4, CV_32S);
  const double max_hole_px = o.max_hole_fraction * cv::countNonZero(m);
  std::vector<std::uint8_t> fill(static_cast<std::size_t>(bg), 0);
  for (int i = 1; i < bg; ++i) {
    const int x0 = bg_stats.at<int>(i, cv::CC_STAT_LEFT), y0 = bg_stats.at<int>(i, cv::CC_STAT_TOP);
    const int x1 = x0 + bg_stats.at<int>(i, cv::CC_STAT_WIDTH), y1 = y0 + bg_stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool border = x0 == 0 || y0 == 0 || x1 == m.cols || y1 == m.rows;
    fill[static_cast<std::size_t>(i)] = !border && bg_stats.at<int>(i, cv::CC_STAT_AREA) <= max_hole_px;
  }
  for (int y = 0; y < m.rows; ++y) {
    const int* l = bg_labels.ptr<int>(y);
    std::uint8_t* mp = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols; ++x)
      if (!mp[x] && fill[static_cast<std::size_t>(l[x])]) mp[x] = 255;
  }
  // Heights: the smoothed ones; a filled hole's pixel without a usable neighbourhood (or below the low threshold)
  // is given the low threshold, so that it counts as cloth.
  cv::Mat out = cv::Mat::zeros(r.size(), CV_32F);
  for (int y = 0; y < r.rows; ++y) {
    const float* p = r.ptr<float>(y);
    const std::uint8_t* mp = m.ptr<std::uint8_t>(y);
    float* q = out.ptr<float>(y);
    for (int x = 0; x < r.cols; ++x)
      if (mp[x]) q[x] = std::max(p[x], static_cast<float>(low));
  }
  height_m = out;
  if (stats) {
    stats->floor_sigma_m = sigma;
    stats->low_threshold_m = low;
    stats->high_threshold_m = high;
    stats->holes_filled_px = cv::countNonZero(m & ~before);
  }
  return m;
}

}  // namespace

HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const Eigen::Isometry3d& T_world_camera, const HeightFromDepthOptions& options,
                                    HeightMaskStats* stats) {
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
  if (options.hysteresis) {
    img.cloth_mask = hysteresis_mask(img.height_m, depth_m > 0, options, stats);
    img.smoothing_sigma_px = options.smoothing_sigma_px;
  } else {
    img.cloth_mask = threshold_mask(img.height_m, options);
    img.height_m.setTo(0.0f, ~img.cloth_mask);
    if (stats) *stats = HeightMaskStats{0, options.min_cloth_height_m, options.min_cloth_height_m, 0};
  }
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
                                    const TablePlaneOptions& plane_options, const HeightFromDepthOptions& options,
                                    HeightMaskStats* stats) {
  const auto fit = fit_table_plane(depth_m, camera, plane_options);
  if (!fit) throw Error("height_image_from_depth", "no table plane found in the depth image");
  return height_image_from_depth(depth_m, camera, fit->T_world_camera, options, stats);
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
