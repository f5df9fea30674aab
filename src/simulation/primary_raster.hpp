#pragma once
/// \file primary_raster.hpp
/// Primary visibility of a render's triangle meshes by rasterisation (private to the renderer): a z-buffer in the
/// camera's pixel grid that keeps, per pixel centre, the nearest triangle whose projection holds it. The renderer
/// then intersects each pixel's ray with that one triangle in double precision, which is what a ray cast finds too,
/// without traversing a BVH. Pixel (x, y) is the ray through image point (x, y) (RenderOutput's convention).

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "clothsense/core/camera.hpp"
#include "clothsense/simulation/render_scene.hpp"

namespace clothsense::simulation::detail {

/// The z-buffer of one band of kBandRows image rows (the band's rows from y0; a thread's scratch).
struct RasterBand {
  int y0 = 0, stride = 0;  ///< stride: row length of the buffers (a multiple of 4, padded)
  std::vector<float> depth;         ///< per pixel: 1 / z of the nearest triangle so far (0: none)
  std::vector<std::int32_t> face;   ///< per pixel: its face, -1: none
  /// The nearest triangle at pixel (x, y) (y inside the band) as an index into the scene's faces numbered object after
  /// object (FacePlanes' numbering), or -1 where no triangle covers the pixel centre.
  int face_at(int x, int y) const { return face[static_cast<std::size_t>(y - y0) * stride + x]; }
};

class PrimaryRaster {
 public:
  static constexpr double kMinDepthM = 1e-3;
  static constexpr int kBandRows = 32;  ///< rows of a band: its buffers (165 kB at 640 columns) stay in the cache

  /// Projects every mesh vertex of `scene` and sorts the faces into the bands their rows meet; false (nothing set
  /// up) if a vertex lies less than kMinDepthM in front of the camera, where the projection would need clipping: the
  /// caller then casts rays instead.
  bool setup(const RenderScene& scene, const core::Camera& camera, const Eigen::Isometry3d& T_camera_world);

  int bands() const { return (height_ + kBandRows - 1) / kBandRows; }

  /// Rasterises band `b` (rows [b·kBandRows, (b + 1)·kBandRows) of the image) into `out`, reusing its buffers. A
  /// pixel's result depends on the triangles alone (taken in scene order), so on no thread count.
  void rasterise_band(int b, RasterBand& out) const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<float> sx_, sy_, inv_z_;    ///< per vertex (objects in order): pixel x, y and 1 / z_camera
  std::vector<std::int32_t> corners_;     ///< per face: 3 vertex indices into sx_ …
  std::vector<std::int32_t> band_faces_;  ///< the faces of band 0, then of band 1, … (each in scene order)
  std::vector<std::size_t> band_start_;   ///< band b's faces: band_faces_[band_start_[b] .. band_start_[b + 1])
};

}  // namespace clothsense::simulation::detail
