#pragma once
/// \file sensor_models.hpp
/// What the robot's sensors would deliver, made from noise-free renders (render_scene.hpp):
/// a Kinect-class RGB-D camera, the overhead rectified stereo pair of [Diss §3.2], and the
/// side-facing camera for hanging items of [Diss §3.3.1]. Every model is seeded through core::Rng
/// and has a switch that turns its noise off (for tests against exact ground truth).

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/simulation/render_scene.hpp"

namespace clothsense::simulation {

// --- Kinect-class RGB-D ---------------------------------------------------------------------

struct KinectOptions {
  core::Camera camera = core::Camera::kinect();  ///< 640×480, fx = fy = 525, principal point at the centre
  bool noise = true;                  ///< false: no random depth or colour noise (holes and quantisation stay)
  double axial_sigma_1m_m = 0.0014;   ///< σ(z) = axial_sigma_1m_m · (z / 1 m)² [m] (Kinect axial noise)
  double quantisation_m = 0.001;      ///< depth step [m]; 0 = none
  double min_depth_m = 0.5;           ///< nearer readings are invalid (0) [m]
  double max_depth_m = 6.0;           ///< farther readings are invalid (0) [m]
  double edge_jump_fraction = 0.04;   ///< a pixel whose 4-neighbour's depth differs by more than this
                                      ///< fraction of its own depth (or hit nothing) reads 0 (edge holes)
  double grazing_max_deg = 80.0;      ///< readings where the angle between the ray and the surface normal
                                      ///< exceeds this are invalid [deg]
  double color_noise_sigma = 3.0;     ///< per-channel Gaussian colour noise [8-bit levels]
  std::optional<std::string> validate() const;
};

/// The sensor reading of a render (`truth` must come from options.camera): depth in metres with
/// noise, quantisation and holes; colour with noise. Deterministic for a given Rng state.
core::RgbdFrame kinect_frame(const RenderOutput& truth, const KinectOptions& options, core::Rng& rng);

/// Standard deviation of the axial depth noise at depth z: σ(z) = σ_1m · z² (z in metres).
inline double kinect_axial_sigma_m(const KinectOptions& o, double z_m) { return o.axial_sigma_1m_m * z_m * z_m; }

/// One RGB-D capture with its ground truth.
struct RgbdCapture {
  core::RgbdFrame frame;  ///< what the sensor delivers
  cv::Mat mask;           ///< CV_8U true instance ids (kMask* of render_scene.hpp)
  RenderOutput truth;     ///< the noise-free render (depth, hits, normals: the images of its output set)
};

/// `truth_outputs`: the images `truth` keeps; those the Kinect model needs (kRenderSensor) are always rendered,
/// kRenderHits only when asked for (the default keeps everything).
RgbdCapture capture_rgbd(const Renderer& renderer, const RenderScene& scene, const Eigen::Isometry3d& T_world_camera,
                         const KinectOptions& options, core::Rng& rng, RenderOutputSet truth_outputs = kRenderAll);

// --- Overhead rectified stereo pair ------------------------------------------------------------

struct StereoOptions {
  core::Camera camera = core::Camera::kinect();  ///< both cameras (rectified: same intrinsics and orientation)
  double baseline_m = 0.10;       ///< right camera sits baseline_m along the left camera's +x [m]
  /// Photometric inconsistency between the cameras, the one [Diss §3.2.2] corrects by adjusting
  /// the gain of one image: right = gain · left-like + offset, per channel [8-bit levels].
  double right_gain = 1.18;
  double right_offset = -12.0;
  bool noise = true;              ///< false: no image noise (the gain/offset difference stays)
  double image_noise_sigma = 2.0; ///< per-channel Gaussian image noise [8-bit levels]
  std::optional<std::string> validate() const;
};

struct StereoPair {
  cv::Mat left, right;     ///< CV_8UC3 BGR, rectified (epipolar lines are rows)
  cv::Mat disparity_px;    ///< CV_32F ground-truth disparity of the left image, d = f·B / z; 0 = no hit
  cv::Mat depth_m;         ///< CV_32F true depth of the left image [m]; 0 = no hit (shares truth_left.depth_m)
  cv::Mat mask;            ///< CV_8U true instance ids of the left image (shares truth_left.mask)
  core::Camera camera;
  double baseline_m = 0;
  Eigen::Isometry3d T_world_left = Eigen::Isometry3d::Identity();
  RenderOutput truth_left; ///< the noise-free left render (the images of its output set)
};

/// Renders both cameras of the rig whose left camera has pose T_world_left. `truth_outputs`: the images
/// `truth_left` keeps; colour, depth and mask are always rendered (the default keeps everything). The right
/// camera's render is colour only.
StereoPair capture_stereo(const Renderer& renderer, const RenderScene& scene, const Eigen::Isometry3d& T_world_left,
                          const StereoOptions& options, core::Rng& rng, RenderOutputSet truth_outputs = kRenderAll);

// --- Side camera for hanging items ------------------------------------------------------------

struct SideCameraOptions {
  core::Camera camera = core::Camera::kinect();
  double distance_m = 1.6;                  ///< camera to the item's centre [m]
  double backdrop_behind_m = 0.8;           ///< plain backdrop this far behind the item's centre [m]
  double backdrop_size_m = 6.0;             ///< square backdrop side [m]
  cv::Vec3b backdrop_color{235, 235, 235};  ///< BGR, plain, for background subtraction [Diss §3.3.1]
  bool noise = true;
  double color_noise_sigma = 2.0;           ///< [8-bit levels]
  std::optional<std::string> validate() const;
};

struct SideView {
  cv::Mat color;       ///< CV_8UC3 BGR, the item in front of the plain backdrop
  cv::Mat background;  ///< CV_8UC3 BGR, the same view without garments and hands (for subtraction)
  cv::Mat silhouette;  ///< CV_8U 255 where a garment is seen, 0 elsewhere (true silhouette)
  cv::Mat mask;        ///< CV_8U true instance ids
  cv::Mat depth_m;     ///< CV_32F true depth [m]
  core::Camera camera;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

/// Side camera pose: horizontal, `distance_m` from `target_world`, looking along the world
/// direction (cos azimuth, sin azimuth, 0).
Eigen::Isometry3d side_camera_pose(const Eigen::Vector3d& target_world, double distance_m, double azimuth_rad);

/// Views `target_world` (the hanging item's centre) from the side; the backdrop is added to a copy of
/// the scene, and the table, if any, is left out (the item hangs beside it).
SideView capture_side_view(const Renderer& renderer, const RenderScene& scene, const Eigen::Vector3d& target_world,
                           double azimuth_rad, const SideCameraOptions& options, core::Rng& rng);

}  // namespace clothsense::simulation
