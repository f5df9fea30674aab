// Renderer of the simulated world: rasterised (primary_raster.hpp) or Embree 3 ray-cast primary hits, shaded
// in 4 × 4 pixel tiles (see render_scene.hpp).

#include "clothsense/simulation/render_scene.hpp"

#include <embree3/rtcore.h>
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"
#include "image_pool.hpp"
#include "primary_raster.hpp"
#include "simd_paths.hpp"

namespace clothsense::simulation {

namespace {

/// The functions of a tile's pipeline are inlined into render_tile_avx2 and render_tile_sse2 (render_tiles): the
/// AVX2 one is compiled for AVX2 (VEX encoding, 8-wide vectors where the compiler finds them), without FMA, so that
/// each does the same IEEE operations in the same order and writes the same bytes.
#define CS_TILE_INLINE inline __attribute__((always_inline))

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string embree_error_text(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

// Area-weighted vertex normals (unnormalised face normals summed, then normalised).
std::vector<Eigen::Vector3f> vertex_normals(const core::Mesh& m) {
  std::vector<Eigen::Vector3f> n(m.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : m.faces) {
    const Eigen::Vector3f& p0 = m.vertices[f[0]];
    const Eigen::Vector3f fn = (m.vertices[f[1]] - p0).cross(m.vertices[f[2]] - p0);
    for (int k = 0; k < 3; ++k) n[f[k]] += fn;
  }
  for (auto& v : n) {
    const float len = v.norm();
    v = len > 0 ? Eigen::Vector3f(v / len) : Eigen::Vector3f::UnitZ();
  }
  return n;
}

/// Where one bilinear texture read takes its four texels and with what weights; texel_quads4 finds them,
/// blend_texels reads and mixes them. Textured lanes of a packet find all their quads first and then blend,
/// so the texel reads of different lanes (cache misses on large textures) are in flight together.
/// No default member values: a tile's 16 quads are not cleared, each is set by texel_quads4 before it is read.
struct TexelQuad {
  const std::uint8_t* r0;  ///< texel row y0
  const std::uint8_t* r1;  ///< texel row y1
  int b0, b1;              ///< byte offsets of texel columns x0 and x1 in a row
  float ax, ay;            ///< weights of column x1 and row y1
  bool wide;               ///< a texel may be read as 4 bytes (the 4th lies inside the image)
};

/// A CV_8UC3 texture as plain values (no cv::Mat header to read per texel): rows, columns, first row, row step and
/// the end of its data.
struct TextureView {
  const std::uint8_t* data = nullptr;
  const std::uint8_t* end = nullptr;
  std::size_t step = 0;
  int rows = 0, cols = 0;
  TextureView() = default;
  explicit TextureView(const cv::Mat& tex)
      : data(tex.data), end(tex.dataend), step(tex.step[0]), rows(tex.rows), cols(tex.cols) {}
};

/// std::clamp(v, lo, hi) of four floats, decided as std::clamp decides: v < lo ? lo : (hi < v ? hi : v).
CS_TILE_INLINE __m128 clamp_ps(__m128 v, __m128 lo, __m128 hi) {
  const __m128 below = _mm_cmplt_ps(v, lo), above = _mm_cmplt_ps(hi, v);
  const __m128 upper = _mm_or_ps(_mm_and_ps(above, hi), _mm_andnot_ps(above, v));
  return _mm_or_ps(_mm_and_ps(below, lo), _mm_andnot_ps(below, upper));
}

/// m ? a : b of four ints.
CS_TILE_INLINE __m128i select_epi32(__m128i m, __m128i a, __m128i b) {
  return _mm_or_si128(_mm_and_si128(m, a), _mm_andnot_si128(m, b));
}

/// The texel quads of four lanes at once (SSE2): lane k reads tex[k] at (u[k], v[k]); lanes without a texture
/// (nullptr) are skipped. Texel centres lie at ((i + ½) / W, (j + ½) / H), v runs down the image (core::Mesh):
///   x = clamp(u, 0, 1) · W − ½,  x0 = clamp(trunc(x), 0, W − 1),  x1 = min(x0 + 1, W − 1),  ax = clamp(x − x0, 0, 1)
/// and the same in y (x ≥ −½: truncation differs from the floor only on (−1, 0), where both clamp to 0).
CS_TILE_INLINE void texel_quads4(const TextureView* const* tex, const float* u, const float* v, TexelQuad* q) {
  // The lanes' sizes go into registers directly (four scalar stores read back as one vector would stall).
  int cols[4], rows[4];
  for (int k = 0; k < 4; ++k) cols[k] = tex[k] ? tex[k]->cols : 1, rows[k] = tex[k] ? tex[k]->rows : 1;
  const __m128i cols_i = _mm_setr_epi32(cols[0], cols[1], cols[2], cols[3]);
  const __m128i rows_i = _mm_setr_epi32(rows[0], rows[1], rows[2], rows[3]);
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), half = _mm_set1_ps(0.5f);
  const __m128 u4 = _mm_setr_ps(u[0], u[1], u[2], u[3]), v4 = _mm_setr_ps(v[0], v[1], v[2], v[3]);
  const __m128 x = _mm_sub_ps(_mm_mul_ps(clamp_ps(u4, zero, one), _mm_cvtepi32_ps(cols_i)), half);
  const __m128 y = _mm_sub_ps(_mm_mul_ps(clamp_ps(v4, zero, one), _mm_cvtepi32_ps(rows_i)), half);
  const __m128i zero_i = _mm_setzero_si128(), one_i = _mm_set1_epi32(1);
  const __m128i x_max = _mm_sub_epi32(cols_i, one_i), y_max = _mm_sub_epi32(rows_i, one_i);
  auto clamp_epi32 = [&](__m128i i, __m128i hi) {  // std::clamp(i, 0, hi)
    return select_epi32(_mm_cmplt_epi32(i, zero_i), zero_i, select_epi32(_mm_cmplt_epi32(hi, i), hi, i));
  };
  auto min_epi32 = [](__m128i a, __m128i b) { return select_epi32(_mm_cmplt_epi32(b, a), b, a); };  // std::min
  const __m128i x0 = clamp_epi32(_mm_cvttps_epi32(x), x_max), y0 = clamp_epi32(_mm_cvttps_epi32(y), y_max);
  const __m128i x1 = min_epi32(_mm_add_epi32(x0, one_i), x_max), y1 = min_epi32(_mm_add_epi32(y0, one_i), y_max);
  alignas(16) int ix0[4], iy0[4], ix1[4], iy1[4];
  alignas(16) float ax[4], ay[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(ix0), x0);
  _mm_store_si128(reinterpret_cast<__m128i*>(iy0), y0);
  _mm_store_si128(reinterpret_cast<__m128i*>(ix1), x1);
  _mm_store_si128(reinterpret_cast<__m128i*>(iy1), y1);
  _mm_store_ps(ax, clamp_ps(_mm_sub_ps(x, _mm_cvtepi32_ps(x0)), zero, one));
  _mm_store_ps(ay, clamp_ps(_mm_sub_ps(y, _mm_cvtepi32_ps(y0)), zero, one));
  for (int k = 0; k < 4; ++k) {
    if (!tex[k]) continue;
    q[k].r0 = tex[k]->data + tex[k]->step * iy0[k];
    q[k].r1 = tex[k]->data + tex[k]->step * iy1[k];
    q[k].b0 = 3 * ix0[k];
    q[k].b1 = 3 * ix1[k];
    q[k].ax = ax[k];
    q[k].ay = ay[k];
    q[k].wide = q[k].r1 + q[k].b1 + 4 <= tex[k]->end;
  }
}

/// The texel at p as floats (B, G, R, ·); `wide`: one 4-byte read whose 4th byte is ignored.
CS_TILE_INLINE __m128 texel_ps(const std::uint8_t* p, bool wide) {
  if (!wide) return _mm_cvtepi32_ps(_mm_setr_epi32(p[0], p[1], p[2], 0));
  std::uint32_t bytes;
  std::memcpy(&bytes, p, sizeof bytes);
  const __m128i zero = _mm_setzero_si128();
  const __m128i b = _mm_unpacklo_epi8(_mm_cvtsi32_si128(static_cast<int>(bytes)), zero);
  return _mm_cvtepi32_ps(_mm_unpacklo_epi16(b, zero));
}

/// (1 − ay)·((1 − ax)·c00 + ax·c01) + ay·((1 − ax)·c10 + ax·c11), the three channels side by side in one SSE
/// register (B, G, R, ·): per channel the same float operations in the same order as a scalar loop, so the same bits.
CS_TILE_INLINE __m128 blend_texels(const TexelQuad& q) {
  const __m128 one = _mm_set1_ps(1.0f), ax = _mm_set1_ps(q.ax), ay = _mm_set1_ps(q.ay);
  const __m128 bx = _mm_sub_ps(one, ax), by = _mm_sub_ps(one, ay);
  const __m128 top =
      _mm_add_ps(_mm_mul_ps(bx, texel_ps(q.r0 + q.b0, q.wide)), _mm_mul_ps(ax, texel_ps(q.r0 + q.b1, q.wide)));
  const __m128 bottom =
      _mm_add_ps(_mm_mul_ps(bx, texel_ps(q.r1 + q.b0, q.wide)), _mm_mul_ps(ax, texel_ps(q.r1 + q.b1, q.wide)));
  return _mm_add_ps(_mm_mul_ps(by, top), _mm_mul_ps(ay, bottom));
}

// Ray (origin o, unit direction d) against a capsule; returns the ray parameter of the first hit in
// front of the origin, or +inf. [Quilez, "capsule intersection"]: solve |(o + t d - a) × ba|² = r² |ba|²
// for the cylinder body, then the sphere of the nearer end for the caps.
double intersect_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c) {
  const Eigen::Vector3d ba = c.b - c.a, oa = o - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double r2 = c.radius_m * c.radius_m;
  const double a = baba - bard * bard;
  if (a > 1e-18 * std::max(baba, 1e-30)) {
    const double b = baba * rdoa - baoa * bard;
    const double cc = baba * oaoa - baoa * baoa - r2 * baba;
    const double h = b * b - a * cc;
    if (h < 0) return kInf;
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba && t > 0) return t;
  }
  // Caps: the two end spheres, nearest positive hit.
  double best = kInf;
  for (const Eigen::Vector3d* end : {&c.a, &c.b}) {
    const Eigen::Vector3d oc = o - *end;
    const double b = d.dot(oc), cc = oc.dot(oc) - r2, h = b * b - cc;
    if (h < 0) continue;
    const double t = -b - std::sqrt(h);
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

Eigen::Vector3d capsule_normal(const Eigen::Vector3d& p, const Capsule& c) {
  const Eigen::Vector3d ba = c.b - c.a;
  const double baba = ba.dot(ba);
  const double s = baba > 0 ? std::clamp((p - c.a).dot(ba) / baba, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d n = p - (c.a + s * ba);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

}  // namespace

std::optional<std::string> RenderOptions::validate() const {
  if (threads < 1) return "threads must be at least 1, got " + std::to_string(threads);
  if (primary != PrimaryVisibility::kRasterise && primary != PrimaryVisibility::kRayCast)
    return "primary must be kRasterise or kRayCast, got " + std::to_string(static_cast<int>(primary));
  return std::nullopt;
}

namespace {



/// Half-resolution levels of large textures: each texel the rounded mean of a 2 × 2 block of the full texture.
/// A 640×480 view of the pile sees ~1.6 garment texels per pixel; sampling the full atlases (11 MB) misses the
/// cache on nearly every read, the half levels (a quarter of that) do not, and they are the better prefiltered
/// image for pixels that span more than one texel. Kept per texture buffer (and found again for a copy of the same
/// pixels): an entry holds a reference to its texture, so the buffer cannot be freed and its address reused while
/// the entry lives; textures are read as immutable (a texture changed in place after a render keeps its old half
/// level until evicted).
class HalfTextureCache {
 public:
  /// The half level of `tex`, or an empty image for textures too small to need one or not owned by OpenCV.
  cv::Mat half_of(const cv::Mat& tex) {
    if (tex.u == nullptr || tex.rows < 2 * kMinSide || tex.cols < 2 * kMinSide) return {};
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_)
      if (e.full.data == tex.data && e.full.u == tex.u && e.full.rows == tex.rows && e.full.cols == tex.cols &&
          e.full.step[0] == tex.step[0])
        return e.half;
    // A copy of a texture seen before (each scene's table top is one) has the same half level: comparing the pixels
    // costs a tenth of making it again.
    for (const Entry& e : entries_)
      if (same_pixels(e.full, tex)) return e.half;
    if (entries_.size() == kMaxEntries) entries_.erase(entries_.begin());
    entries_.push_back({tex, half_level(tex)});
    return entries_.back().half;
  }

 private:
  static bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
    if (a.rows != b.rows || a.cols != b.cols || a.type() != b.type()) return false;
    const std::size_t row_bytes = static_cast<std::size_t>(a.cols) * a.elemSize();
    for (int y = 0; y < a.rows; ++y)
      if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0) return false;
    return true;
  }
  static cv::Mat half_level(const cv::Mat& tex) {
    cv::Mat half(tex.rows / 2, tex.cols / 2, CV_8UC3);
    for (int y = 0; y < half.rows; ++y) {
      const std::uint8_t* r0 = tex.ptr<std::uint8_t>(2 * y);
      const std::uint8_t* r1 = tex.ptr<std::uint8_t>(2 * y + 1);
      std::uint8_t* o = half.ptr<std::uint8_t>(y);
      for (int x = 0; x < half.cols; ++x)
        for (int c = 0; c < 3; ++c)
          o[3 * x + c] = static_cast<std::uint8_t>(
              (r0[6 * x + c] + r0[6 * x + 3 + c] + r1[6 * x + c] + r1[6 * x + 3 + c] + 2) / 4);
    }
    return half;
  }
  struct Entry {
    cv::Mat full, half;
  };
  static constexpr int kMinSide = 128;            ///< the half level exists for textures of at least 256 × 256
  static constexpr std::size_t kMaxEntries = 32;  ///< garment textures of a few scenes
  std::mutex mutex_;
  std::vector<Entry> entries_;
};

}  // namespace

namespace {

void validate_scene(const RenderScene& scene, const core::Camera& camera) {
  if (auto e = camera.validate()) throw Error("render camera", *e);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const RenderObject& o = scene.objects[i];
    const std::string where = "render object " + std::to_string(i);
    o.mesh.validate(where);
    if (!o.texture.empty()) {
      if (o.texture.type() != CV_8UC3) throw Error(where, "texture must be CV_8UC3 (BGR)");
      if (o.mesh.uvs.size() != o.mesh.vertices.size()) throw Error(where, "a texture needs one uv per vertex");
    }
  }
  for (std::size_t k = 0; k < scene.capsules.size(); ++k)
    if (!(scene.capsules[k].radius_m > 0))
      throw Error("render capsule " + std::to_string(k), "radius must be positive");
}

/// The scene's triangle meshes as one committed Embree scene; geometry id = object index. The scene is
/// rebuilt for every frame (the cloth moves), so the BVH is built at low quality: the fast Morton
/// builder costs less than the traversal it would save on one 640×480 frame.
class EmbreeScene {
 public:
  EmbreeScene(RTCDevice device, const RenderScene& scene) : scene_(rtcNewScene(device)) {
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const core::Mesh& m = scene.objects[i].mesh;
      if (m.faces.empty()) continue;
      RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_LOW);
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                             3 * sizeof(float), m.vertices.size()));
      auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                3 * sizeof(unsigned), m.faces.size()));
      if (!vb || !ib) {
        rtcReleaseGeometry(geom);
        throw Error("renderer", "Embree buffer allocation failed: " + embree_error_text(rtcGetDeviceError(device)));
      }
      for (std::size_t v = 0; v < m.vertices.size(); ++v)
        for (int c = 0; c < 3; ++c) vb[3 * v + c] = m.vertices[v][c];
      for (std::size_t f = 0; f < m.faces.size(); ++f)
        for (int c = 0; c < 3; ++c) ib[3 * f + c] = static_cast<unsigned>(m.faces[f][c]);
      rtcCommitGeometry(geom);
      rtcAttachGeometryByID(scene_, geom, static_cast<unsigned>(i));
      rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene_);
  }
  ~EmbreeScene() { rtcReleaseScene(scene_); }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  RTCScene get() const { return scene_; }

 private:
  RTCScene scene_;
};

/// The Embree scenes of the last few renders with the geometry they were built from (every object's vertices and
/// faces), so that renders of unchanged geometry (the RGB-D and both stereo views of one overhead capture, a pile
/// seen again) share one BVH instead of building it again; a scene whose geometry differs in any byte is built anew.
class SceneCache {
 public:
  std::shared_ptr<const EmbreeScene> scene_of(RTCDevice device, const RenderScene& scene) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const Entry& e : entries_)
        if (same_geometry(e, scene)) return e.scene;
    }
    Entry e{{}, {}, std::make_shared<const EmbreeScene>(device, scene)};
    for (const RenderObject& o : scene.objects) {
      e.vertices.push_back(o.mesh.vertices);
      e.faces.push_back(o.mesh.faces);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() == kMaxEntries) entries_.erase(entries_.begin());
    entries_.push_back(std::move(e));
    return entries_.back().scene;
  }

 private:
  struct Entry {
    std::vector<std::vector<Eigen::Vector3f>> vertices;
    std::vector<std::vector<std::array<int, 3>>> faces;
    std::shared_ptr<const EmbreeScene> scene;
  };
  template <class T>
  static bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
  }
  static bool same_geometry(const Entry& e, const RenderScene& scene) {
    if (e.vertices.size() != scene.objects.size()) return false;
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      if (!same_bytes(e.faces[i], scene.objects[i].mesh.faces) ||
          !same_bytes(e.vertices[i], scene.objects[i].mesh.vertices))
        return false;
    return true;
  }
  static constexpr std::size_t kMaxEntries = 2;  ///< the geometry of two scenes rendered in turn
  std::mutex mutex_;
  std::vector<Entry> entries_;
};

/// Rasterisers of earlier renders (projected vertices, faces by band), for reuse of their buffers.
class RasterPool {
 public:
  std::unique_ptr<detail::PrimaryRaster> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<detail::PrimaryRaster>();
    std::unique_ptr<detail::PrimaryRaster> r = std::move(free_.back());
    free_.pop_back();
    return r;
  }
  void give(std::unique_ptr<detail::PrimaryRaster> r) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (r && free_.size() < kMaxFree) free_.push_back(std::move(r));
  }

 private:
  static constexpr std::size_t kMaxFree = 4;  ///< renders in flight at once
  std::mutex mutex_;
  std::vector<std::unique_ptr<detail::PrimaryRaster>> free_;
};

}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;
  detail::ImagePool pool;
  HalfTextureCache half_textures;
  SceneCache scenes;
  RasterPool rasters;
};


Renderer::Renderer(RenderOptions options) : options_(options), impl_(std::make_unique<Impl>()) {
  if (auto e = options_.validate()) throw Error("RenderOptions", *e);
  const std::string config = "threads=" + std::to_string(options_.threads);
  impl_->device = rtcNewDevice(config.c_str());
  if (!impl_->device) throw Error("renderer", "cannot create the Embree device: " + embree_error_text(rtcGetDeviceError(nullptr)));
}

Renderer::~Renderer() {
  if (impl_ && impl_->device) rtcReleaseDevice(impl_->device);
}

namespace {

/// Per-frame shading data of one mesh object: unit vertex normals when smoothing (the mesh's own when it
/// has them, else area-weighted ones), and whether its albedo comes from vertex colours.
struct ObjectShading {
  std::vector<Eigen::Vector3f> normals;
  bool textured = false;
  bool vertex_colors = false;
  bool simple = false;  ///< the albedo is the texture or `color` (not vertex colours)
  float color[3] = {0, 0, 0};  ///< the object's colour (BGR)
  cv::Mat half_texture;  ///< the texture's half level (empty: always the full texture)
  TextureView full_view, half_view;  ///< the texture and its half level
  /// Hits at least this deep (unit-z ray parameter) read the half level: there a pixel spans ≥ √2 full texels
  /// (texture level of detail ≥ ½, the nearer level), from the object's mean texel size on the surface.
  double half_from_depth = kInf;
};

/// Mean edge of a full texel on the mesh surface [m]: √(surface area / texture area in texels²), 0 if degenerate.
double texel_size_m(const core::Mesh& m, const cv::Mat& tex) {
  double area_world = 0, area_uv = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3f& p0 = m.vertices[f[0]];
    area_world += (m.vertices[f[1]] - p0).cross(m.vertices[f[2]] - p0).norm();
    const Eigen::Vector2f a = m.uvs[f[1]] - m.uvs[f[0]], b = m.uvs[f[2]] - m.uvs[f[0]];
    area_uv += std::abs(a.x() * b.y() - a.y() * b.x());
  }
  area_uv *= static_cast<double>(tex.cols) * tex.rows;
  return area_uv > 0 ? std::sqrt(area_world / area_uv) : 0.0;
}

std::vector<ObjectShading> object_shading(const RenderScene& scene, bool smooth, bool color, const core::Camera& cam,
                                          HalfTextureCache& half_textures) {
  std::vector<ObjectShading> shading(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const core::Mesh& m = scene.objects[i].mesh;
    shading[i].textured = !scene.objects[i].texture.empty();
    if (color && shading[i].textured) {
      shading[i].half_texture = half_textures.half_of(scene.objects[i].texture);
      shading[i].full_view = TextureView(scene.objects[i].texture);
      shading[i].half_view = TextureView(shading[i].half_texture);
      const double texel = texel_size_m(m, scene.objects[i].texture);
      if (!shading[i].half_texture.empty() && texel > 0)
        shading[i].half_from_depth = std::sqrt(2.0) * texel * std::min(cam.fx, cam.fy);
    }
    shading[i].vertex_colors = m.colors.size() == m.vertices.size() && !m.colors.empty();
    shading[i].simple = shading[i].textured || !shading[i].vertex_colors;
    for (int c = 0; c < 3; ++c) shading[i].color[c] = scene.objects[i].color[c];
    if (!smooth) continue;
    if (m.normals.size() == m.vertices.size() && !m.normals.empty()) {
      shading[i].normals.resize(m.normals.size());
      for (std::size_t v = 0; v < m.normals.size(); ++v) shading[i].normals[v] = m.normals[v].normalized();
    } else {
      shading[i].normals = vertex_normals(m);
    }
  }
  return shading;
}

/// Pixels [x0, x1) × [y0, y1) whose rays may meet a capsule.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

/// A conservative screen rectangle of a capsule: the bounding box of the projected corners of its world
/// bounding box (the image of a convex set in front of the camera is the hull of its corners' images),
/// one pixel wider on every side; the whole image when a corner is not in front of the camera.
PixelRect capsule_screen_rect(const Capsule& c, const core::Camera& cam, const Eigen::Isometry3d& T_camera_world) {
  const PixelRect all{0, 0, cam.width, cam.height};
  const Eigen::Vector3d lo = c.a.cwiseMin(c.b).array() - c.radius_m, hi = c.a.cwiseMax(c.b).array() + c.radius_m;
  double u_min = kInf, u_max = -kInf, v_min = kInf, v_max = -kInf;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    const Eigen::Vector3d p = T_camera_world * corner;
    if (!(p.z() > 1e-6)) return all;
    const double u = cam.fx * p.x() / p.z() + cam.cx, v = cam.fy * p.y() / p.z() + cam.cy;
    u_min = std::min(u_min, u), u_max = std::max(u_max, u), v_min = std::min(v_min, v), v_max = std::max(v_max, v);
  }
  auto clamp_to = [](double value, int hi_px) {
    return static_cast<int>(std::clamp(value, -1.0, static_cast<double>(hi_px) + 1.0));
  };
  PixelRect r;
  r.x0 = std::max(0, clamp_to(std::floor(u_min) - 1, cam.width));
  r.y0 = std::max(0, clamp_to(std::floor(v_min) - 1, cam.height));
  r.x1 = std::min(cam.width, clamp_to(std::ceil(u_max) + 2, cam.width));
  r.y1 = std::min(cam.height, clamp_to(std::ceil(v_max) + 2, cam.height));
  return r;
}

RenderOutput allocate_output(const core::Camera& camera, const Eigen::Isometry3d& T_world_camera, detail::ImagePool& pool,
                             RenderOutputSet outputs) {
  RenderOutput out;
  out.camera = camera;
  out.T_world_camera = T_world_camera;
  const int W = camera.width, H = camera.height;
  if (outputs & kRenderColor) out.color = pool.take(H, W, CV_8UC3);
  if (outputs & kRenderDepth) out.depth_m = pool.take(H, W, CV_32F);
  if (outputs & kRenderMask) out.mask = pool.take(H, W, CV_8U);
  if (outputs & kRenderHits) {
    out.object = pool.take(H, W, CV_32S);
    out.triangle = pool.take(H, W, CV_32S);
    out.barycentric = pool.take(H, W, CV_32FC2);
  }
  if (outputs & kRenderNormal) out.normal_camera = pool.take(H, W, CV_32FC3);
  if (outputs & kRenderViewCos) out.view_cos = pool.take(H, W, CV_32F);
  return out;
}

/// The nearest hit along one ray: object index (meshes first, then capsules), triangle, barycentrics (u, v) and the
/// ray parameter t of a direction with unit camera z (t = depth). object < 0: nothing hit.
struct RayHit {
  double t = kInf;
  int object = -1, triangle = -1;
  double u = 0, v = 0;
};

/// A capsule nearer than the mesh hit replaces it; only capsules whose screen rectangle holds the pixel are cast.
void intersect_capsules(const RenderScene& scene, const std::vector<PixelRect>& rects, int x, int y,
                        const Eigen::Vector3d& origin, const Eigen::Vector3d& d, RayHit& hit) {
  const int n_objects = static_cast<int>(scene.objects.size());
  for (std::size_t k = 0; k < scene.capsules.size(); ++k) {
    if (!rects[k].contains(x, y)) continue;
    const double d_len = d.norm();
    const double s = intersect_capsule(origin, d / d_len, scene.capsules[k]);
    const double t = s / d_len;  // along the unit-z direction
    if (t < hit.t) {
      hit.t = t;
      hit.object = n_objects + static_cast<int>(k);
      hit.triangle = -1;
      hit.u = hit.v = 0;
    }
  }
}

/// (a0 b0 + a1 b1) + a2 b2, the order of Eigen's Vector3d::dot.
CS_TILE_INLINE double dot3(double a0, double a1, double a2, double b0, double b1, double b2) {
  return (a0 * b0 + a1 * b1) + a2 * b2;
}

/// The plane of every triangle of the frame: n = e1 × e2 of the float corners and c = n · (p0 − o), o the camera
/// centre, in double precision; a ray o + t·d meets it at t = c / (n · d). `base[k]`: the first face of object k.
struct FacePlanes {
  struct Plane {
    double n[3], c;
  };
  /// With the rasteriser, per face the vectors U = w × e2 and V = e1 × w (w = p0 − o) of the barycentrics of a ray
  /// o + t·d: u = −(U · d) / (n · d), v = −(V · d) / (n · d) (Möller–Trumbore's, by the scalar triple product).
  struct Bary {
    double U[3], V[3];
    int object, triangle;  ///< the face's object and its index in the object's mesh
  };
  std::vector<Plane> planes;
  std::vector<Bary> bary;  ///< empty when ray casting
  std::vector<std::size_t> base;
};

FacePlanes face_planes(const RenderScene& scene, const Eigen::Vector3d& origin, bool barycentric) {
  FacePlanes fp;
  std::size_t total = 0;
  for (const RenderObject& o : scene.objects) {
    fp.base.push_back(total);
    total += o.mesh.faces.size();
  }
  fp.planes.resize(total);
  if (barycentric) fp.bary.resize(total);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const core::Mesh& m = scene.objects[k].mesh;
    FacePlanes::Plane* out = fp.planes.data() + fp.base[k];
    for (const auto& face : m.faces) {
      const Eigen::Vector3f &v0 = m.vertices[face[0]], &v1 = m.vertices[face[1]], &v2 = m.vertices[face[2]];
      double e1[3], e2[3], w[3];
      for (int c = 0; c < 3; ++c) {
        e1[c] = static_cast<double>(v1[c]) - static_cast<double>(v0[c]);
        e2[c] = static_cast<double>(v2[c]) - static_cast<double>(v0[c]);
        w[c] = static_cast<double>(v0[c]) - origin[c];
      }
      FacePlanes::Plane& p = *out++;
      p.n[0] = e1[1] * e2[2] - e1[2] * e2[1];
      p.n[1] = e1[2] * e2[0] - e1[0] * e2[2];
      p.n[2] = e1[0] * e2[1] - e1[1] * e2[0];
      p.c = dot3(p.n[0], p.n[1], p.n[2], w[0], w[1], w[2]);
      if (!barycentric) continue;
      FacePlanes::Bary& b = fp.bary[&p - fp.planes.data()];
      b.U[0] = w[1] * e2[2] - w[2] * e2[1], b.U[1] = w[2] * e2[0] - w[0] * e2[2], b.U[2] = w[0] * e2[1] - w[1] * e2[0];
      b.V[0] = e1[1] * w[2] - e1[2] * w[1], b.V[1] = e1[2] * w[0] - e1[0] * w[2], b.V[2] = e1[0] * w[1] - e1[1] * w[0];
      b.object = static_cast<int>(k);
      b.triangle = static_cast<int>(&face - m.faces.data());
    }
  }
  return fp;
}

/// The shading normals (ObjectShading::normals, when smoothing) and texture coordinates (textured objects, when
/// colour is rendered) of a triangle's three corners, copied from its object so that a hit reads them in one place.
struct alignas(64) FaceSurface {
  Eigen::Vector3f normal[3];
  Eigen::Vector2f uv[3];
};

std::vector<FaceSurface> face_surfaces(const RenderScene& scene, const std::vector<ObjectShading>& shading,
                                       const FacePlanes& planes) {
  std::vector<FaceSurface> out(planes.planes.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const core::Mesh& m = scene.objects[k].mesh;
    const std::vector<Eigen::Vector3f>& n = shading[k].normals;
    const bool uv = shading[k].textured;
    FaceSurface* fs = out.data() + planes.base[k];
    for (const auto& face : m.faces) {
      for (int c = 0; c < 3; ++c) {
        fs->normal[c] = n.empty() ? Eigen::Vector3f::Zero() : n[face[c]];
        fs->uv[c] = uv ? m.uvs[face[c]] : Eigen::Vector2f::Zero();
      }
      ++fs;
    }
  }
  return out;
}

/// What every pixel of one render shares.
struct FrameSetup {
  const RenderScene& scene;
  const core::Camera& camera;
  RTCScene rtc_scene;
  std::vector<ObjectShading> shading;
  std::vector<PixelRect> capsule_rects;
  Eigen::Matrix3d R;          ///< camera to world rotation
  Eigen::Vector3d origin;     ///< camera centre, world
  Eigen::Vector3f to_light;   ///< unit, world
  bool smooth_normals;
  RenderOutputSet outputs;    ///< the images to write
  /// Component c of R · ((x − cx) / fx, 0, 0) of every column x, then of column W − 1 again up to a whole tile (the
  /// columns of a tile past the image's edge are cast as column W − 1).
  std::vector<double> ray_x[3];
  std::vector<double> ray_y[3];  ///< the same of R · (0, (y − cy) / fy, 0) and the rows
  FacePlanes planes;                   ///< of every triangle, for the depth refinement
  const detail::PrimaryRaster* raster = nullptr;  ///< the frame's z-buffer; nullptr: cast rays through rtc_scene
  /// Per triangle (FacePlanes' numbering) what shading reads of its corners, side by side: one cache line per hit
  /// instead of a chain of mesh lookups. Empty when no image reads surfaces.
  std::vector<FaceSurface> surfaces;
};

/// The surface normal at a hit of the ray with direction d, not normalised and not yet facing the camera.
CS_TILE_INLINE Eigen::Vector3f surface_normal(const FrameSetup& f, const RayHit& hit, const Eigen::Vector3d& d) {
  const int n_objects = static_cast<int>(f.scene.objects.size());
  if (hit.object >= n_objects)
    return capsule_normal(f.origin + hit.t * d, f.scene.capsules[hit.object - n_objects]).cast<float>();
  const core::Mesh& m = f.scene.objects[hit.object].mesh;
  if (!f.smooth_normals) {
    const auto& face = m.faces[hit.triangle];
    return (m.vertices[face[1]] - m.vertices[face[0]]).cross(m.vertices[face[2]] - m.vertices[face[0]]);
  }
  const float w0 = static_cast<float>(1 - hit.u - hit.v), w1 = static_cast<float>(hit.u),
              w2 = static_cast<float>(hit.v);
  const Eigen::Vector3f* n = f.surfaces[f.planes.base[hit.object] + hit.triangle].normal;
  return w0 * n[0] + w1 * n[1] + w2 * n[2];
}

/// Albedo (BGR) at a hit: the texture, else vertex colours, else the object's colour. A textured hit returns the
/// texture level it reads with its texture coordinates in `uv` (the albedo is the blend of its texel quad:
/// texel_quads4, blend_texels); every other hit returns nullptr and sets `albedo`.
CS_TILE_INLINE const TextureView* surface_albedo(const FrameSetup& f, const RayHit& hit, cv::Vec3f& albedo, Eigen::Vector2f& uv) {
  const int n_objects = static_cast<int>(f.scene.objects.size());
  if (hit.object >= n_objects) {
    const cv::Vec3b& c = f.scene.capsules[hit.object - n_objects].color;
    albedo = cv::Vec3f(c[0], c[1], c[2]);
    return nullptr;
  }
  const RenderObject& o = f.scene.objects[hit.object];
  const core::Mesh& m = o.mesh;
  const float w0 = static_cast<float>(1 - hit.u - hit.v), w1 = static_cast<float>(hit.u),
              w2 = static_cast<float>(hit.v);
  const ObjectShading& sh = f.shading[hit.object];
  if (sh.textured) {
    const Eigen::Vector2f* c = f.surfaces[f.planes.base[hit.object] + hit.triangle].uv;
    uv = w0 * c[0] + w1 * c[1] + w2 * c[2];
    return hit.t >= sh.half_from_depth ? &sh.half_view : &sh.full_view;
  }
  if (f.shading[hit.object].vertex_colors) {
    const auto& face = m.faces[hit.triangle];
    // Vertex colours are RGB; the images are BGR.
    for (int c = 0; c < 3; ++c)
      albedo[2 - c] = w0 * m.colors[face[0]][c] + w1 * m.colors[face[1]][c] + w2 * m.colors[face[2]][c];
    return nullptr;
  }
  albedo = cv::Vec3f(o.color[0], o.color[1], o.color[2]);
  return nullptr;
}

/// Primary rays are cast as coherent packets of 16 over 4 × 4 pixel tiles. The tiling is fixed by the image
/// alone, so every ray meets the same packet whatever the thread count. Each stage below runs over all 16
/// lanes before the next, so the CPU overlaps the lanes' independent arithmetic.
constexpr int kTileSide = 4;
constexpr int kLanes = kTileSide * kTileSide;

/// One packet: its pixels, rays and hits.
struct Tile {
  int x0 = 0, y0 = 0;
  alignas(64) int valid[kLanes];  ///< -1 for a lane inside the image (Embree's mask convention), 0 outside
  alignas(32) double dx[kLanes], dy[kLanes], dz[kLanes];  ///< ray directions with unit camera z
  RTCRayHit16 rh;                 ///< Embree's packet: the directions in float, its hits
  RayHit hit[kLanes];
  int x(int i) const { return x0 + (i % kTileSide); }
  int y(int i) const { return y0 + (i / kTileSide); }
  Eigen::Vector3d d(int i) const { return {dx[i], dy[i], dz[i]}; }
};

/// Embree's triangle depths refined in double precision on the hit triangle's plane (FacePlanes), so depth is exact
/// to the float vertex positions, not to Embree's float arithmetic; the barycentrics stay Embree's (float). A lane
/// keeps the refined depth where n · d ≠ 0 and it agrees with Embree's.
CS_TILE_INLINE void refine_triangle_depths(const FrameSetup& f, Tile& t) {
  for (int i = 0; i < kLanes; ++i) {
    RayHit& h = t.hit[i];
    if (h.object < 0) continue;
    const FacePlanes::Plane& p = f.planes.planes[f.planes.base[h.object] + h.triangle];
    const double nd = dot3(p.n[0], p.n[1], p.n[2], t.dx[i], t.dy[i], t.dz[i]);
    if (!(std::abs(nd) > 1e-300)) continue;
    const double tr = p.c / nd;
    if (tr > 0 && std::abs(tr - h.t) < 1e-3 * std::max(1.0, h.t)) h.t = tr;
  }
}

/// The packet's hits from the frame's z-buffer: each lane's ray met with its pixel's triangle in double precision,
/// the depth as refine_triangle_depths finds it (the same bits for the same triangle), the barycentrics by FacePlanes'
/// U and V. A lane whose ray runs parallel to its triangle's plane, or meets it behind the camera, misses.
CS_TILE_INLINE void raster_hits(const FrameSetup& f, const detail::RasterBand& band, Tile& t) {
  const FacePlanes& fp = f.planes;
  // The lanes that hold a triangle, then two at a time in SSE2 doubles (the scalar operations per lane, in order:
  // the same bits); an odd last lane is taken twice.
  int lane[kLanes + 1], face[kLanes + 1], n = 0;
  for (int i = 0; i < kLanes; ++i) {
    if (!t.valid[i]) continue;
    const int fi = band.face_at(t.x(i), t.y(i));
    if (fi < 0) continue;
    lane[n] = i, face[n] = fi, ++n;
  }
  if (n % 2) lane[n] = lane[n - 1], face[n] = face[n - 1];
  const __m128d minus_one = _mm_set1_pd(-1.0);
  auto dot = [](const double* a, const double* b, const __m128d dx, const __m128d dy, const __m128d dz) {
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_setr_pd(a[0], b[0]), dx), _mm_mul_pd(_mm_setr_pd(a[1], b[1]), dy)),
                      _mm_mul_pd(_mm_setr_pd(a[2], b[2]), dz));
  };
  for (int j = 0; j < n; j += 2) {
    const FacePlanes::Plane &pa = fp.planes[face[j]], &pb = fp.planes[face[j + 1]];
    const FacePlanes::Bary &ba = fp.bary[face[j]], &bb = fp.bary[face[j + 1]];
    const int la = lane[j], lb = lane[j + 1];
    const __m128d dx = _mm_setr_pd(t.dx[la], t.dx[lb]), dy = _mm_setr_pd(t.dy[la], t.dy[lb]),
                  dz = _mm_setr_pd(t.dz[la], t.dz[lb]);
    const __m128d nd = dot(pa.n, pb.n, dx, dy, dz);
    const __m128d tr = _mm_div_pd(_mm_setr_pd(pa.c, pb.c), nd);
    const __m128d minus_per_nd = _mm_div_pd(minus_one, nd);
    // u, v may lie a hair outside [0, 1] at an edge: the point stays on the ray.
    const __m128d u = _mm_mul_pd(dot(ba.U, bb.U, dx, dy, dz), minus_per_nd);
    const __m128d v = _mm_mul_pd(dot(ba.V, bb.V, dx, dy, dz), minus_per_nd);
    alignas(16) double nd_k[2], tr_k[2], u_k[2], v_k[2];
    _mm_store_pd(nd_k, nd), _mm_store_pd(tr_k, tr), _mm_store_pd(u_k, u), _mm_store_pd(v_k, v);
    for (int k = 0; k < 2; ++k) {
      // A lane whose ray runs parallel to its triangle's plane, or meets it behind the camera, misses.
      if (!(std::abs(nd_k[k]) > 1e-300) || !(tr_k[k] > 0)) continue;
      const FacePlanes::Bary& b = k ? bb : ba;
      RayHit& h = t.hit[lane[j + k]];
      h.object = b.object;
      h.triangle = b.triangle;
      h.t = tr_k[k];
      h.u = u_k[k];
      h.v = v_k[k];
    }
  }
}

/// Rows a, b, c, d of four doubles to their four columns (AVX).
__attribute__((target("avx2"))) inline void transpose4_pd(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b), t2 = _mm256_unpacklo_pd(c, d),
                t3 = _mm256_unpackhi_pd(c, d);
  a = _mm256_permute2f128_pd(t0, t2, 0x20), b = _mm256_permute2f128_pd(t1, t3, 0x20);
  c = _mm256_permute2f128_pd(t0, t2, 0x31), d = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// (a₀ d_x + a₁ d_y) + a₂ d_z of four lanes, dot3's order (AVX).
__attribute__((target("avx2"))) inline __m256d dot3_pd(__m256d a0, __m256d a1, __m256d a2, __m256d dx, __m256d dy,
                                                       __m256d dz) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a0, dx), _mm256_mul_pd(a1, dy)), _mm256_mul_pd(a2, dz));
}

/// raster_hits four lanes at a time in AVX doubles, for CPUs with AVX2: per lane the same operations in the same order
/// (compiled without FMA), so the same bits. A lane's plane (n, c) is one 4-double row and its U with V₀ another; the
/// rows of four lanes are transposed into one vector per component.
__attribute__((target("avx2"))) void raster_hits_avx2(const FrameSetup& f, const detail::RasterBand& band, Tile& t) {
  const FacePlanes& fp = f.planes;
  int lane[kLanes + 3], face[kLanes + 3], n = 0;
  for (int i = 0; i < kLanes; ++i) {
    if (!t.valid[i]) continue;
    const int fi = band.face_at(t.x(i), t.y(i));
    if (fi < 0) continue;
    lane[n] = i, face[n] = fi, ++n;
  }
  for (int k = n; k % 4; ++k) lane[k] = lane[n - 1], face[k] = face[n - 1];  // the last lane again
  const __m256d minus_one = _mm256_set1_pd(-1.0);
  for (int j = 0; j < n; j += 4) {
    const FacePlanes::Plane* p[4] = {&fp.planes[face[j]], &fp.planes[face[j + 1]], &fp.planes[face[j + 2]],
                                     &fp.planes[face[j + 3]]};
    const FacePlanes::Bary* b[4] = {&fp.bary[face[j]], &fp.bary[face[j + 1]], &fp.bary[face[j + 2]],
                                    &fp.bary[face[j + 3]]};
    __m256d nx = _mm256_loadu_pd(p[0]->n), ny = _mm256_loadu_pd(p[1]->n), nz = _mm256_loadu_pd(p[2]->n),
            c = _mm256_loadu_pd(p[3]->n);  // rows (n₀, n₁, n₂, c)
    transpose4_pd(nx, ny, nz, c);
    __m256d ux = _mm256_loadu_pd(b[0]->U), uy = _mm256_loadu_pd(b[1]->U), uz = _mm256_loadu_pd(b[2]->U),
            vx = _mm256_loadu_pd(b[3]->U);  // rows (U₀, U₁, U₂, V₀)
    transpose4_pd(ux, uy, uz, vx);
    const __m128d q0 = _mm_loadu_pd(b[0]->V + 1), q1 = _mm_loadu_pd(b[1]->V + 1), q2 = _mm_loadu_pd(b[2]->V + 1),
                  q3 = _mm_loadu_pd(b[3]->V + 1);  // rows (V₁, V₂)
    const __m256d vy = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_unpacklo_pd(q0, q1)), _mm_unpacklo_pd(q2, q3), 1);
    const __m256d vz = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_unpackhi_pd(q0, q1)), _mm_unpackhi_pd(q2, q3), 1);
    const int* l = lane + j;
    const __m256d dx = _mm256_setr_pd(t.dx[l[0]], t.dx[l[1]], t.dx[l[2]], t.dx[l[3]]);
    const __m256d dy = _mm256_setr_pd(t.dy[l[0]], t.dy[l[1]], t.dy[l[2]], t.dy[l[3]]);
    const __m256d dz = _mm256_setr_pd(t.dz[l[0]], t.dz[l[1]], t.dz[l[2]], t.dz[l[3]]);
    const __m256d nd = dot3_pd(nx, ny, nz, dx, dy, dz);
    const __m256d tr = _mm256_div_pd(c, nd);
    const __m256d minus_per_nd = _mm256_div_pd(minus_one, nd);
    const __m256d u = _mm256_mul_pd(dot3_pd(ux, uy, uz, dx, dy, dz), minus_per_nd);
    const __m256d v = _mm256_mul_pd(dot3_pd(vx, vy, vz, dx, dy, dz), minus_per_nd);
    alignas(32) double nd_k[4], tr_k[4], u_k[4], v_k[4];
    _mm256_store_pd(nd_k, nd), _mm256_store_pd(tr_k, tr), _mm256_store_pd(u_k, u), _mm256_store_pd(v_k, v);
    for (int k = 0; k < 4; ++k) {
      if (!(std::abs(nd_k[k]) > 1e-300) || !(tr_k[k] > 0)) continue;
      RayHit& h = t.hit[l[k]];
      h.object = b[k]->object;
      h.triangle = b[k]->triangle;
      h.t = tr_k[k];
      h.u = u_k[k];
      h.v = v_k[k];
    }
  }
}

/// The packet's rays cast by Embree (or taken from the frame's z-buffer), the depths refined in double precision,
/// then capsules in front of them.
template <bool kAvx2>
CS_TILE_INLINE void cast_tile(const FrameSetup& f, const detail::RasterBand* band, Tile& t) {
  const int W = f.camera.width, H = f.camera.height;
  // The ray direction of pixel (x, y) in the world frame scaled to unit camera z (the ray parameter is the depth):
  // R · (rx, ry, 1) as Eigen evaluates it, column by column, (R₀ rx + R₁ ry) + R₂ with the first two per frame,
  // component by component, a tile row's four lanes side by side. The frame's arrays are read through locals.
  const double* rx[3] = {f.ray_x[0].data() + t.x0, f.ray_x[1].data() + t.x0, f.ray_x[2].data() + t.x0};
  const double r2[3] = {f.R(0, 2), f.R(1, 2), f.R(2, 2)};
  double* d[3] = {t.dx, t.dy, t.dz};
  for (int r = 0; r < kTileSide; ++r) {
    const int y = t.y0 + r;
    for (int c = 0; c < kTileSide; ++c) t.valid[r * kTileSide + c] = t.x0 + c < W && y < H ? -1 : 0;
    for (int k = 0; k < 3; ++k) {
      const double ry = f.ray_y[k][y];
      for (int c = 0; c < kTileSide; ++c) d[k][r * kTileSide + c] = (rx[k][c] + ry) + r2[k];
    }
  }
  // The packet four lanes at a time, written as vectors (Embree reads it as vectors); static_cast<float> of a
  // double and _mm_cvtpd_ps round alike (to nearest).
  RTCRayHit16& rh = t.rh;
  const __m128 ox = _mm_set1_ps(static_cast<float>(f.origin.x())), oy = _mm_set1_ps(static_cast<float>(f.origin.y())),
               oz = _mm_set1_ps(static_cast<float>(f.origin.z()));
  const __m128 zero = _mm_setzero_ps(), inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  const __m128i all = _mm_set1_epi32(-1), none = _mm_setzero_si128();
  auto to_float = [](double a, double b, double c, double d) {
    return _mm_movelh_ps(_mm_cvtpd_ps(_mm_setr_pd(a, b)), _mm_cvtpd_ps(_mm_setr_pd(c, d)));
  };
  auto store_i = [](unsigned* to, __m128i v) { _mm_store_si128(reinterpret_cast<__m128i*>(to), v); };
  for (int i = 0; i < kLanes; i += 4) {
    _mm_store_ps(rh.ray.dir_x + i, to_float(t.dx[i], t.dx[i + 1], t.dx[i + 2], t.dx[i + 3]));
    _mm_store_ps(rh.ray.dir_y + i, to_float(t.dy[i], t.dy[i + 1], t.dy[i + 2], t.dy[i + 3]));
    _mm_store_ps(rh.ray.dir_z + i, to_float(t.dz[i], t.dz[i + 1], t.dz[i + 2], t.dz[i + 3]));
    if (band) continue;  // the z-buffer's hits need the float directions alone (view_angle_lanes reads them)
    _mm_store_ps(rh.ray.org_x + i, ox), _mm_store_ps(rh.ray.org_y + i, oy), _mm_store_ps(rh.ray.org_z + i, oz);
    _mm_store_ps(rh.ray.tnear + i, zero), _mm_store_ps(rh.ray.tfar + i, inf), _mm_store_ps(rh.ray.time + i, zero);
    store_i(rh.ray.mask + i, all), store_i(rh.ray.id + i, _mm_setr_epi32(i, i + 1, i + 2, i + 3));
    store_i(rh.ray.flags + i, none);
    store_i(rh.hit.geomID + i, all), store_i(rh.hit.primID + i, all), store_i(rh.hit.instID[0] + i, all);
  }
  if (band) {
    if constexpr (kAvx2)
      raster_hits_avx2(f, *band, t);
    else
      raster_hits(f, *band, t);
  } else {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(t.valid, f.rtc_scene, &ctx, &rh);
    for (int i = 0; i < kLanes; ++i) {
      if (!t.valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
      RayHit& h = t.hit[i];
      h.object = static_cast<int>(rh.hit.geomID[i]);
      h.triangle = static_cast<int>(rh.hit.primID[i]);
      h.t = rh.ray.tfar[i];
      h.u = rh.hit.u[i];
      h.v = rh.hit.v[i];
    }
    refine_triangle_depths(f, t);
  }
  if (!f.capsule_rects.empty())
    for (int i = 0; i < kLanes; ++i)
      if (t.valid[i]) intersect_capsules(f.scene, f.capsule_rects, t.x(i), t.y(i), f.origin, t.d(i), t.hit[i]);
}

/// What a tile needs of the frame to write its images, once per frame: the images asked for, the light, the
/// mask id of every object.
struct PixelWriter {
  const FrameSetup& f;
  RenderOutput& out;
  bool color, depth, mask, hits, normal, view;
  Eigen::Matrix3f Rt;  ///< world to camera rotation
  float ambient, diffuse;
  std::vector<std::uint8_t> mask_ids;  ///< mask_ids[k + 1]: instance id of object k (objects, then capsules)

  PixelWriter(const FrameSetup& frame, RenderOutput& output)
      : f(frame),
        out(output),
        color((frame.outputs & kRenderColor) != 0),
        depth((frame.outputs & kRenderDepth) != 0),
        mask((frame.outputs & kRenderMask) != 0),
        hits((frame.outputs & kRenderHits) != 0),
        normal((frame.outputs & kRenderNormal) != 0),
        view((frame.outputs & kRenderViewCos) != 0),
        Rt(frame.R.transpose().cast<float>()),
        ambient(static_cast<float>(frame.scene.light.ambient)),
        diffuse(static_cast<float>(frame.scene.light.diffuse)) {
    mask_ids.push_back(kMaskNone);
    for (const RenderObject& o : frame.scene.objects) mask_ids.push_back(o.instance_id);
    for (const Capsule& c : frame.scene.capsules) mask_ids.push_back(c.instance_id);
  }
};

/// A tile's surfaces. Lane by lane: the normals as surface_normal gives them and the albedos, each a 4-float row
/// written as one vector (so that reading four lanes back as vectors does not wait on scalar stores), and the texture
/// reads of textured lanes; then one array per component, four lanes to an SSE register: the unit normals.
struct TileSurface {
  alignas(16) float rx[kLanes], ry[kLanes], rz[kLanes];  ///< the normals as surface_normal gives them
  alignas(16) float albedo[kLanes][4];  ///< (B, G, R, ·)
  alignas(16) float nx[kLanes], ny[kLanes], nz[kLanes];
  float u[kLanes], v[kLanes];              ///< texture coordinates of the textured lanes
  const TextureView* texture[kLanes];      ///< the texture level a lane reads; nullptr: not textured
  alignas(16) float n_dot_d[kLanes], view_cos[kLanes];
};

/// Makes the packet's normals unit (into one array per component), four lanes at a time; a normal of zero (or NaN)
/// length becomes +z. Per lane the scalar n / √(x² + y² + z²) (sum in that order): the same IEEE operations.
CS_TILE_INLINE void normalise_lanes(TileSurface& s) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  auto select = [](__m128 m, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); };
  float *nx = s.nx, *ny = s.ny, *nz = s.nz;
  for (int i = 0; i < kLanes; i += 4) {
    const __m128 x = _mm_load_ps(s.rx + i), y = _mm_load_ps(s.ry + i), z = _mm_load_ps(s.rz + i);
    const __m128 len = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z)));
    const __m128 ok = _mm_cmpgt_ps(len, zero);
    _mm_storeu_ps(nx + i, select(ok, _mm_div_ps(x, len), zero));
    _mm_storeu_ps(ny + i, select(ok, _mm_div_ps(y, len), zero));
    _mm_storeu_ps(nz + i, select(ok, _mm_div_ps(z, len), one));
  }
}

/// n · d and cos θ = min(1, |n · d| / |d|) of every lane, four lanes at a time (SSE), for the unit normals n and
/// the lanes' ray directions d in float.
CS_TILE_INLINE void view_angle_lanes(const Tile& t, const float* nx, const float* ny, const float* nz, float* n_dot_d,
                      float* view_cos) {
  const float *dx = t.rh.ray.dir_x, *dy = t.rh.ray.dir_y, *dz = t.rh.ray.dir_z;  // the float directions
  const __m128 one = _mm_set1_ps(1.0f), sign = _mm_set1_ps(-0.0f);
  for (int i = 0; i < kLanes; i += 4) {
    const __m128 x = _mm_load_ps(dx + i), y = _mm_load_ps(dy + i), z = _mm_load_ps(dz + i);
    const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(nx + i), x), _mm_mul_ps(_mm_loadu_ps(ny + i), y)),
                                  _mm_mul_ps(_mm_loadu_ps(nz + i), z));
    const __m128 len = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z)));
    _mm_store_ps(n_dot_d + i, dot);
    _mm_store_ps(view_cos + i, _mm_min_ps(one, _mm_div_ps(_mm_andnot_ps(sign, dot), len)));
  }
}

/// Lanes [i, i + 4) of tile_surfaces one by one: surface_normal and surface_albedo.
CS_TILE_INLINE void lane_surfaces(const FrameSetup& f, const PixelWriter& write, const Tile& t, TileSurface& s, int i0) {
  // Looked up into locals first: the vector and pointer stores into `s` may alias anything (SSE types may alias), so
  // storing there between lookups would make every lookup read the vectors' and meshes' pointers again.
  Eigen::Vector3f normal[4];
  cv::Vec3f albedo[4];
  const TextureView* texture[4];
  float u[4], v[4];
  for (int k = 0; k < 4; ++k) {
    const RayHit& h = t.hit[i0 + k];
    normal[k] = h.object < 0 ? Eigen::Vector3f::UnitZ() : surface_normal(f, h, t.d(i0 + k));
    albedo[k] = cv::Vec3f(0, 0, 0);
    Eigen::Vector2f uv(0, 0);
    texture[k] = h.object >= 0 && write.color ? surface_albedo(f, h, albedo[k], uv) : nullptr;
    u[k] = uv.x(), v[k] = uv.y();
  }
  _mm_store_ps(s.rx + i0, _mm_setr_ps(normal[0].x(), normal[1].x(), normal[2].x(), normal[3].x()));
  _mm_store_ps(s.ry + i0, _mm_setr_ps(normal[0].y(), normal[1].y(), normal[2].y(), normal[3].y()));
  _mm_store_ps(s.rz + i0, _mm_setr_ps(normal[0].z(), normal[1].z(), normal[2].z(), normal[3].z()));
  for (int k = 0; k < 4; ++k) {
    _mm_store_ps(s.albedo[i0 + k], _mm_setr_ps(albedo[k][0], albedo[k][1], albedo[k][2], 0.0f));
    s.texture[i0 + k] = texture[k];
    s.u[i0 + k] = u[k], s.v[i0 + k] = v[k];
  }
}

/// The surface a lane that misses reads in surface_lanes4 (its values are not used).
alignas(64) const float kNoSurface[16] = {};

/// Lanes [i, i + 4) of tile_surfaces at once (SSE) where each misses or hits a mesh whose normals are smoothed and
/// whose albedo is its texture or its colour (ObjectShading::simple): per lane the float operations of
/// surface_normal and surface_albedo in their order. A hit's FaceSurface is four rows of four floats (the corners'
/// normals, then their uvs); the rows of four lanes are transposed into one vector per component.
CS_TILE_INLINE void surface_lanes4(const FrameSetup& f, const PixelWriter& write, const Tile& t, TileSurface& s,
                                   int i0) {
  static_assert(sizeof(FaceSurface) == 64 && sizeof(Eigen::Vector3f) == 12 && sizeof(Eigen::Vector2f) == 8,
                "a FaceSurface is 9 normal floats, 6 uv floats and one of padding");
  const RayHit* h = t.hit + i0;
  const float* p[4];
  for (int k = 0; k < 4; ++k)
    p[k] = h[k].object < 0 ? kNoSurface
                           : reinterpret_cast<const float*>(f.surfaces.data() + f.planes.base[h[k].object] + h[k].triangle);
  __m128 a[4][4];  // a[row][lane]
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) a[r][k] = _mm_load_ps(p[k] + 4 * r);
  _MM_TRANSPOSE4_PS(a[0][0], a[0][1], a[0][2], a[0][3]);  // n0x n0y n0z n1x
  _MM_TRANSPOSE4_PS(a[1][0], a[1][1], a[1][2], a[1][3]);  // n1y n1z n2x n2y
  _MM_TRANSPOSE4_PS(a[2][0], a[2][1], a[2][2], a[2][3]);  // n2z u0 v0 u1
  _MM_TRANSPOSE4_PS(a[3][0], a[3][1], a[3][2], a[3][3]);  // v1 u2 v2 ·
  // The barycentric weights: float(1 − u − v), float(u), float(v) of the double (u, v).
  const __m128d u01 = _mm_setr_pd(h[0].u, h[1].u), u23 = _mm_setr_pd(h[2].u, h[3].u);
  const __m128d v01 = _mm_setr_pd(h[0].v, h[1].v), v23 = _mm_setr_pd(h[2].v, h[3].v);
  const __m128d one = _mm_set1_pd(1.0);
  auto to_float = [](__m128d lo, __m128d hi) { return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi)); };
  const __m128 w0 = to_float(_mm_sub_pd(_mm_sub_pd(one, u01), v01), _mm_sub_pd(_mm_sub_pd(one, u23), v23));
  const __m128 w1 = to_float(u01, u23), w2 = to_float(v01, v23);
  // w0 · c0 + w1 · c1 + w2 · c2, Eigen's order: (w0 c0 + w1 c1) + w2 c2.
  auto blend = [&](__m128 c0, __m128 c1, __m128 c2) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, c0), _mm_mul_ps(w1, c1)), _mm_mul_ps(w2, c2));
  };
  const __m128 hit = _mm_castsi128_ps(
      _mm_cmpgt_epi32(_mm_setr_epi32(h[0].object, h[1].object, h[2].object, h[3].object), _mm_set1_epi32(-1)));
  auto select = [](__m128 m, __m128 x, __m128 y) { return _mm_or_ps(_mm_and_ps(m, x), _mm_andnot_ps(m, y)); };
  const __m128 zero = _mm_setzero_ps();
  _mm_store_ps(s.rx + i0, select(hit, blend(a[0][0], a[0][3], a[1][2]), zero));
  _mm_store_ps(s.ry + i0, select(hit, blend(a[0][1], a[1][0], a[1][3]), zero));
  _mm_store_ps(s.rz + i0, select(hit, blend(a[0][2], a[1][1], a[2][0]), _mm_set1_ps(1.0f)));  // a miss: +z
  if (!write.color) return;
  _mm_store_ps(s.u + i0, blend(a[2][1], a[2][3], a[3][1]));
  _mm_store_ps(s.v + i0, blend(a[2][2], a[3][0], a[3][2]));
  for (int k = 0; k < 4; ++k) {
    const int o = h[k].object;
    const TextureView* tex = nullptr;
    __m128 albedo = zero;
    if (o >= 0) {
      const ObjectShading& sh = f.shading[o];
      if (sh.textured)
        tex = h[k].t >= sh.half_from_depth ? &sh.half_view : &sh.full_view;
      else
        albedo = _mm_setr_ps(sh.color[0], sh.color[1], sh.color[2], 0.0f);
    }
    s.texture[i0 + k] = tex;
    _mm_store_ps(s.albedo[i0 + k], albedo);
  }
}

/// The wide texels at p and q as floats side by side (p's B, G, R, · then q's), for CPUs with AVX2.
__attribute__((target("avx2"))) inline __m256 texel_pair_ps(const std::uint8_t* p, const std::uint8_t* q) {
  std::int32_t a, b;
  std::memcpy(&a, p, sizeof a);
  std::memcpy(&b, q, sizeof b);
  return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_insert_epi32(_mm_cvtsi32_si128(a), b, 1)));
}

/// a in the low four floats, b in the high four (AVX).
__attribute__((target("avx2"))) inline __m256 pair_ps(float a, float b) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_set1_ps(a)), _mm_set1_ps(b), 1);
}

/// The textured lanes' albedos by blend_texels, two lanes in one AVX register where both read wide texels: per lane
/// and channel the same float operations in the same order, so the same bits.
__attribute__((target("avx2"))) void blend_lanes_avx2(const TexelQuad* quad, TileSurface& s) {
  const __m256 one = _mm256_set1_ps(1.0f);
  for (int i = 0; i < kLanes; i += 2) {
    const TexelQuad &p = quad[i], &q = quad[i + 1];
    if (!(s.texture[i] && s.texture[i + 1] && p.wide && q.wide)) {
      for (int k = i; k < i + 2; ++k)
        if (s.texture[k]) _mm_store_ps(s.albedo[k], blend_texels(quad[k]));
      continue;
    }
    const __m256 ax = pair_ps(p.ax, q.ax), ay = pair_ps(p.ay, q.ay);
    const __m256 bx = _mm256_sub_ps(one, ax), by = _mm256_sub_ps(one, ay);
    const __m256 top = _mm256_add_ps(_mm256_mul_ps(bx, texel_pair_ps(p.r0 + p.b0, q.r0 + q.b0)),
                                     _mm256_mul_ps(ax, texel_pair_ps(p.r0 + p.b1, q.r0 + q.b1)));
    const __m256 bottom = _mm256_add_ps(_mm256_mul_ps(bx, texel_pair_ps(p.r1 + p.b0, q.r1 + q.b0)),
                                        _mm256_mul_ps(ax, texel_pair_ps(p.r1 + p.b1, q.r1 + q.b1)));
    const __m256 albedo = _mm256_add_ps(_mm256_mul_ps(by, top), _mm256_mul_ps(ay, bottom));
    _mm_store_ps(s.albedo[i], _mm256_castps256_ps128(albedo));
    _mm_store_ps(s.albedo[i + 1], _mm256_extractf128_ps(albedo, 1));
  }
}

/// Normals and albedos of the lanes (lanes that miss: +z and black), four lanes at a time where surface_lanes4 takes
/// them. Textured lanes read their texels in stages, four lanes at a time: all texel quads first, then the blends, so
/// that the texel reads of different lanes (cache misses on large textures) are in flight together.
template <bool kAvx2>
CS_TILE_INLINE void tile_surfaces(const FrameSetup& f, const PixelWriter& write, const Tile& t, TileSurface& s) {
  const int n_objects = static_cast<int>(f.scene.objects.size());
  for (int i = 0; i < kLanes; i += 4) {
    bool simple = f.smooth_normals;
    for (int k = 0; k < 4 && simple; ++k) {
      const int o = t.hit[i + k].object;
      simple = o < 0 || (o < n_objects && f.shading[o].simple);
    }
    if (simple)
      surface_lanes4(f, write, t, s, i);
    else
      lane_surfaces(f, write, t, s, i);
  }
  if (!write.color) return;
  TexelQuad quad[kLanes];
  for (int i = 0; i < kLanes; i += 4)
    if (s.texture[i] || s.texture[i + 1] || s.texture[i + 2] || s.texture[i + 3])
      texel_quads4(s.texture + i, s.u + i, s.v + i, quad + i);
  if constexpr (kAvx2) {
    blend_lanes_avx2(quad, s);
  } else {
    for (int i = 0; i < kLanes; ++i)
      if (s.texture[i]) _mm_store_ps(s.albedo[i], blend_texels(quad[i]));
  }
}

/// Turns the lanes' unit normals to face the camera (n · d > 0: n = −n; an exact sign flip) and shades them:
/// colour = saturate(albedo · (ambient + diffuse · max(0, n · l))), four lanes at a time (SSE2) with the float
/// operations of the scalar formula in its order (Eigen's Vector3f dot: n_x l_x + (n_y l_y + n_z l_z)), rounded
/// and saturated as cv::saturate_cast does. `bgr[c][i]`: channel c of lane i.
CS_TILE_INLINE void shade_lanes(const PixelWriter& w, TileSurface& s, std::uint8_t (*bgr)[kLanes]) {
  const __m128 zero = _mm_setzero_ps(), sign = _mm_set1_ps(-0.0f);
  const __m128 lx = _mm_set1_ps(w.f.to_light.x()), ly = _mm_set1_ps(w.f.to_light.y()),
               lz = _mm_set1_ps(w.f.to_light.z());
  const __m128 ambient = _mm_set1_ps(w.ambient), diffuse = _mm_set1_ps(w.diffuse);
  for (int i = 0; i < kLanes; i += 4) {
    const __m128 flip = _mm_and_ps(_mm_cmpgt_ps(_mm_load_ps(s.n_dot_d + i), zero), sign);
    const __m128 nx = _mm_xor_ps(_mm_load_ps(s.nx + i), flip), ny = _mm_xor_ps(_mm_load_ps(s.ny + i), flip),
                 nz = _mm_xor_ps(_mm_load_ps(s.nz + i), flip);
    _mm_store_ps(s.nx + i, nx), _mm_store_ps(s.ny + i, ny), _mm_store_ps(s.nz + i, nz);
    if (!w.color) continue;
    const __m128 dot = _mm_add_ps(_mm_mul_ps(nx, lx), _mm_add_ps(_mm_mul_ps(ny, ly), _mm_mul_ps(nz, lz)));
    const __m128 shade = _mm_add_ps(ambient, _mm_mul_ps(diffuse, _mm_max_ps(dot, zero)));
    __m128 albedo[4] = {_mm_load_ps(s.albedo[i]), _mm_load_ps(s.albedo[i + 1]), _mm_load_ps(s.albedo[i + 2]),
                        _mm_load_ps(s.albedo[i + 3])};
    _MM_TRANSPOSE4_PS(albedo[0], albedo[1], albedo[2], albedo[3]);  // rows (B, G, R, ·) to B, G, R of four lanes
    for (int c = 0; c < 3; ++c) {
      const __m128i v = _mm_cvtps_epi32(_mm_mul_ps(albedo[c], shade));
      const __m128i v16 = _mm_packs_epi32(v, v);
      const int bytes = _mm_cvtsi128_si32(_mm_packus_epi16(v16, v16));
      std::memcpy(bgr[c] + i, &bytes, sizeof bytes);
    }
  }
}

/// The first pixel of row y of every image a render writes (nullptr: not asked for). Held in locals while a tile
/// row is written, so that its byte stores (which may alias anything) do not make every store re-read cv::Mat headers.
struct ImageRows {
  cv::Vec3b* color = nullptr;
  float* depth = nullptr;
  std::uint8_t* mask = nullptr;
  float* view = nullptr;
  cv::Vec3f* normal = nullptr;
  int *object = nullptr, *triangle = nullptr;
  cv::Vec2f* barycentric = nullptr;

  ImageRows(const PixelWriter& w, int y) {
    RenderOutput& out = w.out;
    if (w.color) color = out.color.ptr<cv::Vec3b>(y);
    if (w.depth) depth = out.depth_m.ptr<float>(y);
    if (w.mask) mask = out.mask.ptr<std::uint8_t>(y);
    if (w.view) view = out.view_cos.ptr<float>(y);
    if (w.normal) normal = out.normal_camera.ptr<cv::Vec3f>(y);
    if (w.hits) {
      object = out.object.ptr<int>(y);
      triangle = out.triangle.ptr<int>(y);
      barycentric = out.barycentric.ptr<cv::Vec2f>(y);
    }
  }
};

/// The tile's images, row by row of the tile; lanes that miss get 0 (the sky's colour, no object). A whole tile row
/// writes its colour, depth, mask and viewing angle four pixels at a time (SSE2), the same values as pixel by pixel:
/// static_cast<float> of a double and _mm_cvtpd_ps round alike.
CS_TILE_INLINE void write_tile(const PixelWriter& w, const Tile& t, const TileSurface& s,
                               const std::uint8_t (*bgr)[kLanes]) {
  const int x_end = std::min(kTileSide, w.f.camera.width - t.x0);
  const int y_end = std::min(kTileSide, w.f.camera.height - t.y0);
  const cv::Vec3b sky = w.f.scene.sky_color;
  const std::uint8_t* mask_ids = w.mask_ids.data();  // a local: the byte stores below could alias the vector's
  const __m128i sky4 = _mm_set1_epi32(sky[0] | sky[1] << 8 | sky[2] << 16);
  for (int r = 0; r < y_end; ++r) {
    const ImageRows rows(w, t.y0 + r);
    const int i0 = r * kTileSide;
    const RayHit* h = t.hit + i0;
    int c0 = 0;  // the first pixel written one by one
    if (x_end == kTileSide) {
      static_assert(kTileSide == 4, "a tile row is one SSE register of floats");
      c0 = kTileSide;
      const int x = t.x0;
      const __m128i hit = _mm_cmpgt_epi32(_mm_setr_epi32(h[0].object, h[1].object, h[2].object, h[3].object),
                                          _mm_set1_epi32(-1));
      if (rows.color) {
        // Lane k's (B, G, R, 0) in bytes 4k .. 4k + 3, the sky where it misses; stored 4 bytes a pixel from the left,
        // each overwriting the one before's 4th byte, the last pixel 3 bytes.
        std::int32_t b, g, rr;
        std::memcpy(&b, bgr[0] + i0, 4), std::memcpy(&g, bgr[1] + i0, 4), std::memcpy(&rr, bgr[2] + i0, 4);
        const __m128i bg = _mm_unpacklo_epi8(_mm_cvtsi32_si128(b), _mm_cvtsi32_si128(g));
        const __m128i r0 = _mm_unpacklo_epi8(_mm_cvtsi32_si128(rr), _mm_setzero_si128());
        const __m128i px = select_epi32(hit, _mm_unpacklo_epi16(bg, r0), sky4);
        alignas(16) std::uint8_t bytes[16];
        _mm_store_si128(reinterpret_cast<__m128i*>(bytes), px);
        std::uint8_t* out = reinterpret_cast<std::uint8_t*>(rows.color + x);
        std::memcpy(out, bytes, 4), std::memcpy(out + 3, bytes + 4, 4), std::memcpy(out + 6, bytes + 8, 4);
        std::memcpy(out + 9, bytes + 12, 3);
      }
      if (rows.depth) {
        const __m128 z = _mm_movelh_ps(_mm_cvtpd_ps(_mm_setr_pd(h[0].t, h[1].t)), _mm_cvtpd_ps(_mm_setr_pd(h[2].t, h[3].t)));
        _mm_storeu_ps(rows.depth + x, _mm_and_ps(_mm_castsi128_ps(hit), z));
      }
      if (rows.mask) {
        const std::uint8_t m[4] = {mask_ids[h[0].object + 1], mask_ids[h[1].object + 1], mask_ids[h[2].object + 1],
                                   mask_ids[h[3].object + 1]};
        std::memcpy(rows.mask + x, m, 4);
      }
      if (rows.view) _mm_storeu_ps(rows.view + x, _mm_and_ps(_mm_castsi128_ps(hit), _mm_load_ps(s.view_cos + i0)));
    }
    for (int c = 0; c < x_end; ++c) {
      const int i = i0 + c, x = t.x0 + c;
      const bool hit = h[c].object >= 0;
      if (c >= c0) {
        if (rows.color) rows.color[x] = hit ? cv::Vec3b(bgr[0][i], bgr[1][i], bgr[2][i]) : sky;
        if (rows.depth) rows.depth[x] = hit ? static_cast<float>(h[c].t) : 0.0f;
        if (rows.mask) rows.mask[x] = mask_ids[h[c].object + 1];
        if (rows.view) rows.view[x] = hit ? s.view_cos[i] : 0.0f;
      }
      if (rows.normal) {
        const Eigen::Vector3f n_cam = hit ? Eigen::Vector3f(w.Rt * Eigen::Vector3f(s.nx[i], s.ny[i], s.nz[i]))
                                          : Eigen::Vector3f::Zero();
        rows.normal[x] = cv::Vec3f(n_cam.x(), n_cam.y(), n_cam.z());
      }
      if (rows.object) {  // a lane that misses holds object −1, triangle −1, (u, v) = (0, 0)
        rows.object[x] = h[c].object;
        rows.triangle[x] = h[c].triangle;
        rows.barycentric[x] = cv::Vec2f(static_cast<float>(h[c].u), static_cast<float>(h[c].v));
      }
    }
  }
}

template <bool kAvx2>
CS_TILE_INLINE void render_tile(const FrameSetup& f, const PixelWriter& write, const detail::RasterBand* band, int x0,
                                int y0) {
  Tile t;
  t.x0 = x0;
  t.y0 = y0;
  cast_tile<kAvx2>(f, band, t);
  TileSurface s;
  std::uint8_t bgr[3][kLanes];
  if (write.color || write.normal || write.view) {  // else no image reads the surfaces
    tile_surfaces<kAvx2>(f, write, t, s);
    normalise_lanes(s);
    view_angle_lanes(t, s.nx, s.ny, s.nz, s.n_dot_d, s.view_cos);
    shade_lanes(write, s, bgr);
  }
  write_tile(write, t, s, bgr);
}

/// render_tile compiled for AVX2 (see CS_TILE_INLINE) and for the baseline (SSE2).
__attribute__((target("avx2"))) void render_tile_avx2(const FrameSetup& f, const PixelWriter& write,
                                                      const detail::RasterBand* band, int x0, int y0) {
  render_tile<true>(f, write, band, x0, y0);
}
void render_tile_sse2(const FrameSetup& f, const PixelWriter& write, const detail::RasterBand* band, int x0, int y0) {
  render_tile<false>(f, write, band, x0, y0);
}

/// Runs `range(i0, i1)` over contiguous ranges that together cover [0, n), one range per thread (threads never
/// share cache lines).
template <class RangeFn>
void for_each_range(int n, int threads, const RangeFn& range) {
  const int n_threads = std::max(1, std::min(threads, n));
  if (n_threads == 1) {
    range(0, n);
    return;
  }
  std::vector<std::thread> workers;
  for (int t = 0; t < n_threads; ++t)
    workers.emplace_back([&, t]() { range(n * t / n_threads, n * (t + 1) / n_threads); });
  for (auto& w : workers) w.join();
}

}  // namespace

RenderOutput Renderer::render(const RenderScene& scene, const core::Camera& camera,
                              const Eigen::Isometry3d& T_world_camera, RenderOutputSet outputs) const {
  validate_scene(scene, camera);
  if ((outputs & kRenderAll) == 0 || (outputs & ~kRenderAll) != 0)
    throw Error("render", "the output set must name at least one image and only known ones, got " +
                              std::to_string(outputs));
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  // The z-buffer when rasterising (its buffers back to the pool however the render ends), else Embree's BVH.
  struct RasterLease {
    RasterPool& pool;
    std::unique_ptr<detail::PrimaryRaster> raster;
    ~RasterLease() { pool.give(std::move(raster)); }
  } lease{impl_->rasters, nullptr};
  if (options_.primary == PrimaryVisibility::kRasterise) {
    lease.raster = impl_->rasters.take();
    if (!lease.raster->setup(scene, camera, T_camera_world)) impl_->rasters.give(std::move(lease.raster));
  }
  const std::shared_ptr<const EmbreeScene> rtc_scene =
      lease.raster ? nullptr : impl_->scenes.scene_of(impl_->device, scene);
  Eigen::Vector3d to_light = scene.light.to_light_world;
  to_light = to_light.norm() > 0 ? Eigen::Vector3d(to_light.normalized()) : Eigen::Vector3d::UnitZ();
  FrameSetup f{scene,
               camera,
               rtc_scene ? rtc_scene->get() : nullptr,
               object_shading(scene,
                              options_.smooth_normals && (outputs & (kRenderColor | kRenderNormal | kRenderViewCos)) != 0,
                              (outputs & kRenderColor) != 0, camera, impl_->half_textures),
               {},
               T_world_camera.linear(),
               T_world_camera.translation(),
               to_light.cast<float>(),
               options_.smooth_normals,
               outputs,
               {},
               {},
               {},
               lease.raster.get(),
               {}};
  for (int x = 0; x < camera.width + kTileSide; ++x) {
    const Eigen::Vector3d r = f.R.col(0) * ((std::min(x, camera.width - 1) - camera.cx) / camera.fx);
    for (int c = 0; c < 3; ++c) f.ray_x[c].push_back(r[c]);
  }
  for (int y = 0; y < camera.height + kTileSide; ++y) {
    const Eigen::Vector3d r = f.R.col(1) * ((std::min(y, camera.height - 1) - camera.cy) / camera.fy);
    for (int c = 0; c < 3; ++c) f.ray_y[c].push_back(r[c]);
  }
  f.planes = face_planes(scene, f.origin, f.raster != nullptr);
  if ((outputs & (kRenderColor | kRenderNormal | kRenderViewCos)) != 0) f.surfaces = face_surfaces(scene, f.shading, f.planes);
  for (const Capsule& c : scene.capsules) f.capsule_rects.push_back(capsule_screen_rect(c, camera, T_camera_world));
  RenderOutput out = allocate_output(camera, T_world_camera, impl_->pool, outputs);
  const int tiles_x = (camera.width + kTileSide - 1) / kTileSide;
  const int tiles_y = (camera.height + kTileSide - 1) / kTileSide;
  const PixelWriter write(f, out);
  // Bands of tile rows, each rasterised (into its thread's scratch z-buffer) just before its tiles are shaded.
  static_assert(detail::PrimaryRaster::kBandRows % kTileSide == 0, "a band holds whole tile rows");
  constexpr int kBandTiles = detail::PrimaryRaster::kBandRows / kTileSide;
  const detail::PrimaryRaster* raster = lease.raster.get();
  const int n_bands = (tiles_y + kBandTiles - 1) / kBandTiles;
  const bool avx2 = detail::use_avx2();
  for_each_range(n_bands, options_.threads, [&](int b0, int b1) {
    detail::RasterBand band;
    for (int b = b0; b < b1; ++b) {
      if (raster) raster->rasterise_band(b, band);
      for (int ty = b * kBandTiles; ty < std::min(tiles_y, (b + 1) * kBandTiles); ++ty)
        for (int tx = 0; tx < tiles_x; ++tx)
          (avx2 ? render_tile_avx2 : render_tile_sse2)(f, write, raster ? &band : nullptr, tx * kTileSide, ty * kTileSide);
    }
  });
  return out;
}

std::optional<Eigen::Vector3d> surface_point_world(const RenderScene& scene, const RenderOutput& out, int x,
                                                   int y) {
  if (x < 0 || y < 0 || x >= out.object.cols || y >= out.object.rows) return std::nullopt;
  const int obj = out.object.at<int>(y, x);
  if (obj < 0) return std::nullopt;
  if (obj < static_cast<int>(scene.objects.size())) {
    const core::Mesh& m = scene.objects[obj].mesh;
    const int tri = out.triangle.at<int>(y, x);
    if (tri < 0 || tri >= static_cast<int>(m.faces.size())) return std::nullopt;
    const auto& f = m.faces[tri];
    const cv::Vec2f b = out.barycentric.at<cv::Vec2f>(y, x);
    return (1.0 - b[0] - b[1]) * m.vertices[f[0]].cast<double>() + double(b[0]) * m.vertices[f[1]].cast<double>() +
           double(b[1]) * m.vertices[f[2]].cast<double>();
  }
  const double z = out.depth_m.at<float>(y, x);
  return out.T_world_camera * out.camera.back_project(x, y, z);
}

cv::Mat height_image(const RenderOutput& out) {
  cv::Mat h(out.depth_m.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < h.rows; ++y)
    for (int x = 0; x < h.cols; ++x) {
      const float z = out.depth_m.at<float>(y, x);
      if (z <= 0) continue;
      const Eigen::Vector3d p = out.T_world_camera * out.camera.back_project(x, y, z);
      h.at<float>(y, x) = static_cast<float>(std::max(0.0, p.z()));
    }
  return h;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_world) {
  const Eigen::Vector3d fwd = target - eye;
  if (fwd.norm() <= 0) throw Error("look_at", "eye and target coincide");
  const Eigen::Vector3d z = fwd.normalized();
  const Eigen::Vector3d up_perp = up_world - up_world.dot(z) * z;
  if (up_perp.norm() < 1e-9) throw Error("look_at", "view direction is parallel to the up vector");
  const Eigen::Vector3d y = -up_perp.normalized();  // image y points down
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Eigen::Isometry3d overhead_pose(double x_m, double y_m, double height_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = Eigen::Vector3d(1, 0, 0);
  T.linear().col(1) = Eigen::Vector3d(0, -1, 0);
  T.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T.translation() = Eigen::Vector3d(x_m, y_m, height_m);
  return T;
}

core::Mesh make_plane_mesh(double size_x_m, double size_y_m, int nx, int ny, const Eigen::Isometry3d& T_world_plane) {
  if (nx < 1 || ny < 1) throw Error("make_plane_mesh", "needs at least one cell per side");
  core::Mesh m;
  const Eigen::Vector3d n = T_world_plane.linear() * Eigen::Vector3d::UnitZ();
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double u = double(i) / nx, v = double(j) / ny;
      const Eigen::Vector3d p = T_world_plane * Eigen::Vector3d((u - 0.5) * size_x_m, (0.5 - v) * size_y_m, 0.0);
      m.vertices.push_back(p.cast<float>());
      m.uvs.emplace_back(static_cast<float>(u), static_cast<float>(v));
      m.normals.push_back(n.cast<float>());
    }
  auto idx = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int tl = idx(i, j), tr = idx(i + 1, j), bl = idx(i, j + 1), br = idx(i + 1, j + 1);
      m.faces.push_back({tl, bl, br});
      m.faces.push_back({tl, br, tr});
    }
  return m;
}

RenderObject make_table(double size_x_m, double size_y_m, std::uint64_t seed) {
  RenderObject o;
  o.mesh = make_plane_mesh(size_x_m, size_y_m, 1, 1);
  o.kind = SurfaceKind::kTable;
  o.instance_id = kMaskTable;
  // Wood grain: stripes along x whose phase wanders, light fibre noise. 1 texel ≈ 4 mm.
  core::Rng rng(seed);
  const int tw = std::max(16, static_cast<int>(size_x_m / 0.004)), th = std::max(16, static_cast<int>(size_y_m / 0.004));
  o.texture.create(th, tw, CV_8UC3);
  const double base_b = rng.uniform(55, 85), base_g = rng.uniform(100, 130), base_r = rng.uniform(150, 185);
  const double freq = rng.uniform(0.25, 0.4), wobble = rng.uniform(2.0, 6.0), phase = rng.uniform(0, 6.283);
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) {
      const double g = 0.5 + 0.5 * std::sin(freq * y + wobble * std::sin(0.013 * x + phase) + 0.3 * std::sin(0.11 * x));
      const double k = 0.82 + 0.18 * g + rng.uniform(-0.03, 0.03);
      o.texture.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<std::uint8_t>(base_b * k), cv::saturate_cast<std::uint8_t>(base_g * k),
                    cv::saturate_cast<std::uint8_t>(base_r * k));
    }
  return o;
}

RenderObject make_backdrop(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& normal_world, double size_m,
                           const cv::Vec3b& color) {
  if (normal_world.norm() <= 0) throw Error("make_backdrop", "normal must be non-zero");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal_world.normalized()).toRotationMatrix();
  T.translation() = centre_world;
  RenderObject o;
  o.mesh = make_plane_mesh(size_m, size_m, 1, 1, T);
  o.mesh.uvs.clear();
  o.color = color;
  o.kind = SurfaceKind::kBackground;
  o.instance_id = kMaskBackground;
  return o;
}

std::vector<Capsule> make_hand(const Eigen::Vector3d& grasp_world, const Eigen::Vector3d& arm_direction_world) {
  if (arm_direction_world.norm() <= 0) throw Error("make_hand", "arm direction must be non-zero");
  const Eigen::Vector3d dir = arm_direction_world.normalized();
  constexpr double kHandRadiusM = 0.03, kHandLengthM = 0.09, kForearmRadiusM = 0.035, kForearmLengthM = 0.26;
  Capsule hand;
  hand.radius_m = kHandRadiusM;
  hand.a = grasp_world + kHandRadiusM * dir;  // the hand's surface touches the grasped point
  hand.b = hand.a + kHandLengthM * dir;
  Capsule forearm;
  forearm.radius_m = kForearmRadiusM;
  forearm.a = hand.b + 0.02 * dir;
  forearm.b = forearm.a + kForearmLengthM * dir;
  forearm.color = cv::Vec3b(110, 140, 195);
  return {hand, forearm};
}

}  // namespace clothsense::simulation
