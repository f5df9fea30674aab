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
  /// The heights were smoothed by a Gaussian of this sigma [px] (the hysteresis mask of a depth image); 0 = raw.
  /// A smoothed cloth's edge falls off over about 2 sigma: the flap planner widens its outline by that much.
  double smoothing_sigma_px = 0;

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
///
/// The default (beyond [Diss], for real Kinect-class depth): the height above the fitted plane is smoothed
/// (normalised Gaussian convolution over the valid pixels), the floor's residual shape (a quadratic surface fitted to
/// the pixels near the plane: a real floor is not flat to a millimetre and a Kinect's depth bows) is taken out, the
/// floor's own noise sigma is measured on the pixels below it, and the cloth is thresholded with hysteresis: cloth
/// where the height exceeds max(min_low_m, low_noise_factor · sigma) and the region holds a pixel above
/// max(min_high_m, high_noise_factor · sigma) (2.5 and 5 sigma: at 2 and 4 the shared CloPeMa frames' floor leaked in); then the opening, the largest region, its enclosed holes filled. A
/// single layer 2 mm above a table 1.1 m away survives pixel noise of sigma 1.5–3 mm.
/// diss(): one threshold at 5 mm on the raw heights, the opening and the largest region ([Diss] segments a clean
/// simulated image; the 5 mm is ours).
struct HeightFromDepthOptions {
  /// Single-threshold mask (diss()) or the hysteresis mask on the smoothed heights (default).
  bool hysteresis = true;
  /// diss(): a pixel is cloth when it lies more than this above the table [m]. 3 sigma of Kinect-class depth noise
  /// at about 1 m (~1.5 mm) -> 5 mm. Unused by the hysteresis mask.
  double min_cloth_height_m = 0.005;
  /// Heights above this are not cloth on the table (arms, the sensor rig) [m].
  double max_cloth_height_m = 0.5;
  /// Morphological opening radius that removes isolated noise pixels and thin bridges to floor bumps [px]; 0 = none.
  int open_radius_px = 3;
  /// Keep only the largest connected cloth region (one cloth on the table, [Diss] ch. 4).
  bool keep_largest_component = true;
  // --- the hysteresis mask
  double smoothing_sigma_px = 3.0;  ///< Gaussian sigma of the height smoothing [px]; the heights returned are smoothed
  int floor_refits = 3;             ///< rounds of the quadratic floor surface fit (0 = the plane alone)
  double floor_band_m = 0.001;      ///< a pixel within this above the floor surface takes part in its fit [m]
  double low_noise_factor = 2.5;    ///< low threshold in floor sigmas
  double high_noise_factor = 5.0;   ///< high threshold in floor sigmas
  double min_low_m = 0.001;         ///< the low threshold is at least this [m]
  double min_high_m = 0.0015;       ///< the high threshold is at least this [m]
  /// Enclosed holes of the cloth (no depth, or a dip below the low threshold) up to this fraction of its area are
  /// filled, their heights from the smoothed neighbourhood; larger ones are kept as holes. 1 = fill every hole.
  double max_hole_fraction = 0.25;
  std::optional<std::string> validate() const;
  /// [Diss]'s mask (single 5 mm threshold, 1 px opening, largest region), for the `diss` preset.
  static HeightFromDepthOptions diss();
};

/// What the hysteresis mask measured (for reports and tests).
struct HeightMaskStats {
  double floor_sigma_m = 0;     ///< noise of the smoothed floor heights (from the pixels below the floor surface) [m]
  double low_threshold_m = 0;   ///< the hysteresis thresholds used [m]
  double high_threshold_m = 0;
  int holes_filled_px = 0;      ///< pixels added by hole filling
};

/// Height image of a depth frame whose camera pose in the world (table z = 0) is known.
HeightImage height_image_from_depth(const cv::Mat& depth_m, const core::Camera& camera,
                                    const Eigen::Isometry3d& T_world_camera,
                                    const HeightFromDepthOptions& options = {}, HeightMaskStats* stats = nullptr);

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
                                    const HeightFromDepthOptions& options = {}, HeightMaskStats* stats = nullptr);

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
