#pragma once
/// \file render_scene.hpp
/// Rendering of the simulated world: textured triangle meshes (garments, the table, a background wall) and
/// skin-coloured capsules (hands and forearms), seen from any camera pose. Each pixel's nearest triangle comes from a
/// z-buffer rasteriser (or Embree 3's ray cast, RenderOptions::primary), its ray is met with that triangle in double
/// precision, and capsules are ray cast. One render gives colour, depth, the instance mask and, per pixel, the surface
/// hit (object, triangle, barycentrics) from which exact correspondences to garment particles follow.
///
/// Frames (DESIGN.md, "Conventions"): the world has the table top at z = 0, z up; the camera frame
/// has x right, y down, z forward. `T_world_camera` maps camera coordinates to world coordinates,
/// p_world = T_world_camera * p_camera.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/core/mesh.hpp"

namespace clothsense::simulation {

/// What a surface is; the mask of every sensor labels pixels by the object's instance id, and the
/// kinds below fix the reserved ids (docs/formats.md, "Simulated datasets").
enum class SurfaceKind { kGarment, kTable, kSkin, kBackground };

inline constexpr std::uint8_t kMaskNone = 0;          ///< no surface hit
inline constexpr std::uint8_t kMaskFirstGarment = 1;  ///< garments carry ids 1 .. kMaskLastGarment
inline constexpr std::uint8_t kMaskLastGarment = 249;
inline constexpr std::uint8_t kMaskTable = 250;       ///< the table top
inline constexpr std::uint8_t kMaskBackground = 251;  ///< walls, the side camera's plain backdrop
inline constexpr std::uint8_t kMaskSkin = 255;        ///< hands and forearms

/// A textured triangle mesh in world coordinates.
struct RenderObject {
  core::Mesh mesh;                      ///< vertices [m] in the world frame; uvs used with `texture`
  /// CV_8UC3 BGR, sampled bilinearly at the per-vertex uvs (v down); may be empty. Where a pixel spans more than
  /// √2 texels (mean texel size on the surface against the hit depth) a texture of at least 256 × 256 is read at
  /// its half level (2 × 2 texel means), which the renderer keeps per texture buffer and shares with copies of the
  /// same pixels: a texture is read as immutable, do not change its pixels in place between renders of one renderer.
  cv::Mat texture;
  cv::Vec3b color{128, 128, 128};       ///< BGR albedo when there is neither texture nor vertex colours
  std::uint8_t instance_id = kMaskFirstGarment;  ///< value written into the mask
  SurfaceKind kind = SurfaceKind::kGarment;
};

/// A capsule (cylinder with hemispherical ends) from `a` to `b`: a hand or a forearm.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< [m] world
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  ///< [m] world
  double radius_m = 0.04;                       ///< [m]
  cv::Vec3b color{120, 150, 205};               ///< BGR, skin
  std::uint8_t instance_id = kMaskSkin;
};

/// A directional light plus ambient: colour = albedo · (ambient + diffuse · max(0, n·l)).
struct Light {
  Eigen::Vector3d to_light_world{0.25, -0.35, 1.0};  ///< direction towards the light (normalised on use)
  double ambient = 0.4;                              ///< [0, 1]
  double diffuse = 0.6;                              ///< [0, 1]
};

struct RenderScene {
  std::vector<RenderObject> objects;
  std::vector<Capsule> capsules;
  Light light;
  cv::Vec3b sky_color{0, 0, 0};  ///< BGR of pixels that hit nothing
};

/// How a render finds each pixel's nearest triangle. Either way the depth is the pixel's ray met with that triangle's
/// plane in double precision; capsules are intersected ray by ray after either.
enum class PrimaryVisibility {
  /// Rasterise the triangle meshes into a z-buffer (per pixel centre the nearest triangle whose image holds it),
  /// then intersect each ray with its pixel's triangle in double precision (depth and barycentrics). Falls back to kRayCast for a frame in which a mesh vertex
  /// lies less than 1 mm in front of the camera (or behind it). Pixels on a triangle edge, or where two surfaces
  /// meet at equal depth to float precision, may take the other of the two triangles than a ray cast does.
  kRasterise,
  kRayCast,  ///< cast every pixel's ray through Embree's BVH of the meshes (barycentrics: Embree's, in float)
};

struct RenderOptions {
  int threads = 2;             ///< rendering threads
  bool smooth_normals = true;  ///< shade with area-weighted vertex normals (else face normals)
  PrimaryVisibility primary = PrimaryVisibility::kRasterise;
  std::optional<std::string> validate() const;
};

/// Which images one render writes: a bitwise or of the flags below (kRenderAll by default). Images not asked
/// for stay empty and cost neither the writes nor, where nothing asked for needs it, the shading; the images
/// that are written are byte for byte those of a full render.
using RenderOutputSet = unsigned;
inline constexpr RenderOutputSet kRenderColor = 1u << 0;   ///< `color`
inline constexpr RenderOutputSet kRenderDepth = 1u << 1;   ///< `depth_m`
inline constexpr RenderOutputSet kRenderMask = 1u << 2;    ///< `mask`
inline constexpr RenderOutputSet kRenderHits = 1u << 3;    ///< `object`, `triangle`, `barycentric` (ground-truth lookups)
inline constexpr RenderOutputSet kRenderNormal = 1u << 4;  ///< `normal_camera`
inline constexpr RenderOutputSet kRenderViewCos = 1u << 5;  ///< `view_cos`
inline constexpr RenderOutputSet kRenderAll =
    kRenderColor | kRenderDepth | kRenderMask | kRenderHits | kRenderNormal | kRenderViewCos;
/// What a depth sensor model needs (kinect_frame reads depth and the viewing angle; captures return colour and mask).
inline constexpr RenderOutputSet kRenderSensor = kRenderColor | kRenderDepth | kRenderMask | kRenderViewCos;

/// Everything one cast gives, all images of the camera's size (those of a render's RenderOutputSet; the
/// others empty).
struct RenderOutput {
  core::Camera camera;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  cv::Mat color;          ///< CV_8UC3 BGR, noise-free
  cv::Mat depth_m;        ///< CV_32F depth along the optical axis z [m]; 0 = no hit
  cv::Mat mask;           ///< CV_8U instance id per pixel (kMask* constants)
  cv::Mat object;         ///< CV_32S hit object: index into scene.objects, objects.size() + k for
                          ///< capsule k, -1 = no hit
  cv::Mat triangle;       ///< CV_32S face index into the object's mesh; -1 for capsules and no hit
  cv::Mat barycentric;    ///< CV_32FC2 (u, v): hit = (1 - u - v)·p0 + u·p1 + v·p2 of the face
  cv::Mat normal_camera;  ///< CV_32FC3 unit surface normal in the camera frame, facing the camera
  /// CV_32F cos θ = |n · d| / |d| of the angle θ between the viewing ray d and the surface normal n (the one that
  /// normal_camera holds, in float arithmetic), in [0, 1]; 0 = no hit. A depth sensor's grazing-angle holes need
  /// only this (4 bytes a pixel instead of the normal's 12).
  cv::Mat view_cos;
};

/// Owns the Embree device. Rendering is const and may be called from several threads.
class Renderer {
 public:
  explicit Renderer(RenderOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Casts one ray per pixel centre and writes the images of `outputs` (all by default). Throws
  /// clothsense::Error for an invalid camera, a mesh that fails validation, a texture without uvs, or
  /// an empty output set.
  RenderOutput render(const RenderScene& scene, const core::Camera& camera, const Eigen::Isometry3d& T_world_camera,
                      RenderOutputSet outputs = kRenderAll) const;

  const RenderOptions& options() const { return options_; }

 private:
  struct Impl;
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// The world point of pixel (x, y) from its hit record: barycentric interpolation of the mesh for
/// triangles, the ray point at the stored depth for capsules; nullopt where nothing was hit or the render
/// has no hit images (rendered without kRenderHits).
std::optional<Eigen::Vector3d> surface_point_world(const RenderScene& scene, const RenderOutput& out, int x,
                                                   int y);

/// Height above the table of every pixel's surface point (world z, [Diss ch. 4]'s E(x, y)), CV_32F,
/// 0 where nothing was hit or the point lies below the table.
cv::Mat height_image(const RenderOutput& out);

// --- camera poses ---------------------------------------------------------------------------

/// Camera at `eye` looking at `target`, image "up" towards `up_world` (x right, y down, z forward).
/// Throws clothsense::Error if eye == target or the view direction is parallel to `up_world`.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up_world = Eigen::Vector3d::UnitZ());

/// Overhead camera `height_m` above the table point (x, y), looking straight down; image x along
/// world +x, image y along world -y.
Eigen::Isometry3d overhead_pose(double x_m, double y_m, double height_m);

// --- scene building blocks ----------------------------------------------------------------

/// A rectangular grid mesh of nx × ny cells in the plane z = 0 centred on the origin, uvs spanning
/// [0, 1]² (u along +x, v along -y), normals +z, transformed by `T_world_plane`.
core::Mesh make_plane_mesh(double size_x_m, double size_y_m, int nx, int ny,
                           const Eigen::Isometry3d& T_world_plane = Eigen::Isometry3d::Identity());

/// The table top: a `size_x_m` × `size_y_m` plane at z = 0 centred on the origin with a seeded
/// wood-grain texture, kind kTable, id kMaskTable.
RenderObject make_table(double size_x_m, double size_y_m, std::uint64_t seed);

/// A plain backdrop (kind kBackground, id kMaskBackground) of one colour, `size_m` square, facing
/// direction `normal_world`, centred at `centre_world`.
RenderObject make_backdrop(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& normal_world, double size_m,
                           const cv::Vec3b& color);

/// A hand holding a point: the hand capsule ends at `grasp_world` (its surface touches the point)
/// and extends along `arm_direction_world` (from the grasp towards the elbow), the forearm follows.
/// Returns {hand, forearm}.
std::vector<Capsule> make_hand(const Eigen::Vector3d& grasp_world, const Eigen::Vector3d& arm_direction_world);

}  // namespace clothsense::simulation
