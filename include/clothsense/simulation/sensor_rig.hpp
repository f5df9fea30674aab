#pragma once
/// \file sensor_rig.hpp
/// The sensors of the simulated laundry cell on a live ClothWorld, for experiments that close the
/// loop (isolation, unfolding, hanging, tracking): the overhead stereo pair and RGB-D camera of
/// [Diss §3.2] with the true instance mask, the overhead height image E(x, y) of [Diss ch. 4], and
/// the side-facing camera of [Diss §3.3.1] for a held item.
///
/// Mask ids: garment i of the world carries id kMaskFirstGarment + i (= i + 1); the table
/// kMaskTable, the floor and backdrops kMaskBackground, hands kMaskSkin (render_scene.hpp).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/frame_source.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/scenes.hpp"
#include "clothsense/simulation/sensor_models.hpp"

namespace clothsense::simulation {

/// How the world is turned into a render scene.
struct WorldSceneOptions {
  std::uint64_t table_texture_seed = 1;       ///< wood grain of the table top
  bool floor = true;                          ///< a floor plane at z = -table.height_m (kMaskBackground)
  cv::Vec3b floor_color{95, 100, 105};        ///< BGR
  bool plain_garments = false;                ///< textureless variant: each garment in its mean texture colour
  Light light;
  double forearm_radius_m = 0.035;            ///< forearm capsule behind each hand [m]
  double forearm_length_m = 0.26;             ///< [m]
  bool back_wall = false;                     ///< a wall (kMaskBackground) at y = back_wall_y_m facing -y
  double back_wall_y_m = 1.5;                 ///< [m]
  cv::Vec3b back_wall_color{185, 195, 200};   ///< BGR
};

/// The render scene of the world's current state: every garment (its current mesh and texture),
/// the table top and sides, the floor, and one hand + forearm capsule per holding hand.
RenderScene scene_from_world(const ClothWorld& world, const WorldSceneOptions& options = {},
                             const std::vector<HandPose>& hands = {});

/// Mask id of garment `index` of the world; throws clothsense::Error beyond kMaskLastGarment.
std::uint8_t garment_mask_id(int index);

struct WorldCameraOptions {
  WorldSceneOptions scene;
  RenderOptions render;
  /// Overhead sensors look straight down from this point (image x = world +x, image y = world -y);
  /// at 1.1 m the Kinect view (1.34 m × 1.0 m on the table) covers the default 1.2 m × 0.8 m table.
  Eigen::Vector3d overhead_position_m{0.0, 0.0, 1.1};
  KinectOptions kinect;       ///< overhead RGB-D
  StereoOptions stereo;       ///< overhead pair, centred on overhead_position_m (left at -B/2 along x)
  SideCameraOptions side;     ///< side camera for held items
  bool side_fit_item = true;  ///< move the side camera back until the held item fits with a margin
  /// The images the captures' noise-free renders (RgbdCapture::truth, StereoPair::truth_left) keep; the images
  /// the sensor models need are rendered whatever this says. kRenderSensor drops the per-pixel hit images
  /// (kRenderHits: object, triangle, barycentric), a third of a render's writes, for callers that do not look
  /// up surface points in the truth (surface_point_world).
  RenderOutputSet truth_outputs = kRenderAll;
  std::optional<std::string> validate() const;
};

/// Everything the overhead sensors see at one instant.
struct OverheadCapture {
  RgbdCapture rgbd;            ///< Kinect frame + true mask + noise-free render
  StereoPair stereo;           ///< rectified pair, true disparity and mask of the left image
  cv::Mat height_m;            ///< CV_32F true height above the table of the RGB-D pixels [m] (E(x, y))
  cv::Mat measured_height_m;   ///< CV_32F height from the noisy Kinect depth [m]; 0 = no reading
  Eigen::Isometry3d T_world_rgbd = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_left = Eigen::Isometry3d::Identity();
};

/// The cell's cameras. Holds one renderer; captures are const and thread-safe.
class WorldCameras {
 public:
  explicit WorldCameras(WorldCameraOptions options = {});

  /// Overhead RGB-D + stereo + height images of the current world (hands, if given, are drawn).
  OverheadCapture capture_overhead(const ClothWorld& world, core::Rng& rng,
                                   const std::vector<HandPose>& hands = {}) const;
  /// Overhead RGB-D only.
  RgbdCapture capture_overhead_rgbd(const ClothWorld& world, core::Rng& rng,
                                    const std::vector<HandPose>& hands = {}) const;
  /// Overhead stereo only.
  StereoPair capture_overhead_stereo(const ClothWorld& world, core::Rng& rng) const;
  /// True overhead height image (noise-free), CV_32F metres.
  cv::Mat overhead_height_image(const ClothWorld& world) const;
  /// RGB-D from any pose (tracking: a camera facing the held garment).
  RgbdCapture capture_rgbd(const ClothWorld& world, const Eigen::Isometry3d& T_world_camera, core::Rng& rng,
                           const std::vector<HandPose>& hands = {}) const;
  /// The side camera looking at garment `garment` (its bounding-box centre) along world direction
  /// (cos azimuth, sin azimuth, 0), in front of a plain backdrop; the table is left out.
  SideView capture_side_view(const ClothWorld& world, int garment, double azimuth_rad, core::Rng& rng) const;

  Eigen::Isometry3d overhead_rgbd_pose() const;
  Eigen::Isometry3d overhead_left_pose() const;
  const WorldCameraOptions& options() const { return options_; }
  const Renderer& renderer() const { return renderer_; }

 private:
  WorldCameraOptions options_;
  Renderer renderer_;
};

/// Height above the table of every valid pixel of a depth image seen from T_world_camera [m];
/// 0 where there is no reading. For the overhead camera, E(x, y) of [Diss ch. 4].
cv::Mat height_from_depth(const cv::Mat& depth_m, const core::Camera& camera, const Eigen::Isometry3d& T_world_camera);

/// A core::FrameSource that renders the world's current state each time next() is called
/// (SimCamera of DESIGN.md). The world and cameras must outlive it; it never ends (next() always
/// returns a frame). Timestamps are the world's simulated time.
class SimCamera : public core::FrameSource {
 public:
  SimCamera(const ClothWorld& world, const WorldCameras& cameras, const Eigen::Isometry3d& T_world_camera,
            std::uint64_t seed);
  std::optional<core::RgbdFrame> next() override;
  /// Hands drawn in the following frames.
  void set_hands(std::vector<HandPose> hands) { hands_ = std::move(hands); }
  /// The true mask of the last frame.
  const cv::Mat& last_mask() const { return last_mask_; }

 private:
  const ClothWorld& world_;
  const WorldCameras& cameras_;
  Eigen::Isometry3d T_world_camera_;
  core::Rng rng_;
  std::vector<HandPose> hands_;
  cv::Mat last_mask_;
};

}  // namespace clothsense::simulation
