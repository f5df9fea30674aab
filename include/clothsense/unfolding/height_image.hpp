#pragma once
/// \file height_image.hpp
/// The input of unfolding: the height image E(x, y) of the cloth above the table [Diss §4.3.1], with
/// the view that maps its pixels to the world (table plane z = 0, z up; DESIGN.md, "Conventions").
///
/// A height image comes from an overhead RGB-D frame (known camera pose, or the table plane fitted by
/// RANSAC and removed), or from a height PNG (docs/formats.md, "Height images").

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "clothsense/core/camera.hpp"

namespace clothsense::unfolding {

/// How the pixels of a height image map to the world frame (table plane z = 0, z up).
/// Either a pinhole camera with its pose, or an orthographic top view (`pixel_size_m` > 0).
struct TableView {
  core::Camera camera;  ///< intrinsics (pinhole) or just the image size (orthographic)
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< camera pose in the world (pinhole)
  double pixel_size_m = 0.0;  ///< > 0: orthographic top view with square pixels of this size [m]

  /// Orthographic top view: world x = (x - (w-1)/2)·s, world y = -(y - (h-1)/2)·s (image up = +y).
  static TableView orthographic(int width, int height, double pixel_size_m);
  /// A pinhole camera looking straight down at the table from `camera_height_m` above the world
  /// origin; image right = world +x, image up = world +y.
  static TableView overhead(const core::Camera& camera, double camera_height_m);

  bool is_orthographic() const { return pixel_size_m > 0.0; }
  /// World point [m] at height `height_m` above the table seen at pixel (x, y): the pixel's ray
  /// meets the plane z = height_m. Throws clothsense::Error if the ray does not reach that plane.
  Eigen::Vector3d pixel_to_world(double x_px, double y_px, double height_m) const;
  /// Pixel where the world point is seen.
  Eigen::Vector2d world_to_pixel(const Eigen::Vector3d& point_world) const;
  /// Area [m²] of the table covered by pixel (x, y) (its footprint on the plane z = 0).
  double pixel_area_m2(double x_px, double y_px) const;
  /// nullopt when valid, else what is wrong.
  std::optional<std::string> validate() const;
};

/// E(x, y) and the cloth mask, in one view.
struct HeightImage {
  cv::Mat height_m;    ///< CV_32F, E(x, y): height above the table [m]; 0 off the cloth
  cv::Mat cloth_mask;  ///< CV_8U, 255 on cloth pixels (the segmented cloth of [Diss App. A.2]), 0 elsewhere
  TableView view;

  int width() const { return height_m.cols; }
  int rows() const { return height_m.rows; }
  /// Throws clothsense::Error naming `where` if types, sizes or values are inconsistent.
  void validate(const std::string& where = "height image") const;
  /// World point [m] of the cloth surface at pixel (x, y) (height read from the nearest pixel).
  Eigen::Vector3d surface_point(double x_px, double y_px) const;
};

/// Builds a height image from a height map: mask = height > min_cloth_height_m.
HeightImage make_height_image(const cv::Mat& height_m, const TableView& view, double min_cloth_height_m = 0.0);

/// Options of the cloth segmentation in a height image made from depth.
struct HeightFromDepthOptions {
  /// A pixel is cloth when it lies more than this above the table [m]. Our choice ([Diss] segments a
  /// clean simulated image): 3 sigma of Kinect-class depth noise at about 1 m (~1.5 mm) -> 5 mm.
  double min_cloth_height_m = 0.005;
  /// Heights above this are not cloth on the table (arms, the sensor rig) [m].
  double max_cloth_height_m = 0.5;
  /// Morphological opening radius that removes isolated noise pixels from the mask [px]; 0 = none.
  int open_radius_px = 1;
  /// Keep only the largest connected cloth region (one cloth on the table, [Diss] ch. 4).
  bool keep_largest_component = true;
  std::optional<std::string> validate() const;
};

/// Height image of a depth frame whose camera pose in the world (table z = 0) is known.
HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const Eigen::Isometry3d& T_world_camera,
                                    const HeightFromDepthOptions& options = {});

/// Options of the RANSAC fit of the table plane in a depth image.
struct TablePlaneOptions {
  double inlier_distance_m = 0.01;  ///< a point within this of the plane supports it [m]
  int iterations = 300;             ///< RANSAC hypotheses
  int sample_stride_px = 4;         ///< fit on every n-th pixel in x and y
  std::uint64_t seed = 1;           ///< seeds the RANSAC samples
  double min_inlier_fraction = 0.2; ///< fewer inliers (of the sampled valid pixels) = no table found
  std::optional<std::string> validate() const;
};

/// The table plane in the camera frame: n·p + d = 0 with |n| = 1 and the camera on the side n points to.
struct TablePlaneFit {
  Eigen::Vector3d normal_camera = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double inlier_fraction = 0.0;  ///< of the sampled valid pixels
  /// World frame on the plane: origin under the camera centre, z = normal, x along the camera's x axis.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

/// The table plane by geometry::fit_plane_ransac on every sample_stride_px-th pixel's 3-D point (hypotheses drawn
/// from all of them, two least-squares refinements on the inliers). nullopt when no plane holds
/// `min_inlier_fraction` of the points. Throws clothsense::Error on a bad depth image or options.
std::optional<TablePlaneFit> fit_table_plane(const cv::Mat& depth_m, const core::Camera& camera,
                                             const TablePlaneOptions& options = {});

/// Fits the table plane and removes it: the height image of an overhead frame of unknown pose.
/// Throws clothsense::Error when no table plane is found.
HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const TablePlaneOptions& plane_options,
                                    const HeightFromDepthOptions& options = {});

/// Height PNG (docs/formats.md, "Height images"): 16-bit single channel, height above the table in
/// units of 1/`units_per_metre` m (default 0.1 mm), 0 = table (not cloth).
constexpr double kHeightPngUnitsPerMetre = 10000.0;
/// Reads a height PNG into a height image in `view`; the mask is every non-zero pixel.
/// Throws clothsense::Error if the file is missing, not 16-bit single channel, or the view's size differs.
HeightImage read_height_png(const std::string& path, const std::optional<TableView>& view = std::nullopt,
                            double units_per_metre = kHeightPngUnitsPerMetre);
/// Writes the height of the cloth pixels (off-cloth pixels as 0), atomically. Heights are rounded to
/// units; a cloth pixel below one unit is written as 1 so it stays cloth.
void write_height_png(const std::string& path, const HeightImage& image,
                      double units_per_metre = kHeightPngUnitsPerMetre);

}  // namespace clothsense::unfolding
