// Primary visibility by rasterisation (see primary_raster.hpp).

#include "primary_raster.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>

#include "simd_paths.hpp"

namespace clothsense::simulation::detail {

namespace {

/// ⌊v⌋ and ⌈v⌉ of a double as ints, v held to ±2²⁴ first (bounds far outside any image stay far outside it); without
/// SSE4.1 std::floor and std::ceil are library calls.
inline int floor_int(double v) {
  v = std::min(std::max(v, -16777216.0), 16777216.0);
  const int i = static_cast<int>(v);  // truncation
  return i - (v < i);
}
inline int ceil_int(double v) {
  v = std::min(std::max(v, -16777216.0), 16777216.0);
  const int i = static_cast<int>(v);
  return i + (v > i);
}

/// How far outside an edge [px] a pixel centre still counts as on it (a ray cast's rounding is ~1e-5 px).
constexpr float kEdgeSlackPx = 1e-3f;
constexpr double kBoxSlackPx = 2e-3;  ///< the bounding box's widening: more than the edges' (≤ √2 · kEdgeSlackPx)

/// Triangles whose bounding box is wider than this many pixels have each row's columns bounded by their edges first.
constexpr int kSpanFromWidthPx = 24;

/// What the pixels of one triangle's rows share (rasterise_band sets it up): corner columns, edge slacks, 1 / z's
/// slope in x and its bounds, the face id.
struct TriangleConsts {
  float x0, x1, x2, near0, near1, near2, iz_step, iz_lo, iz_hi;
  std::int32_t id;
};

/// One row of a triangle: the pixels tested are columns xa (a multiple of 4) to xb, whatever the group width; the
/// corners' rows minus the row's (dy), 1 / z at column 0 of the row, and the row's buffers.
struct TriangleRow {
  float dy0, dy1, dy2, iz_row;
  int xa, xb;
  float* depth;
  std::int32_t* face;
};

/// Nearer is larger 1 / z. Surfaces within a relative 2⁻¹⁸ of each other (4 µm at 1 m: coincident layers, to float
/// precision) are a tie, which the later triangle wins.
constexpr float kTie = 1.0f - 1.0f / 262144.0f;

/// One row's pixels four at a time (SSE2). The edge tests: see rasterise_band.
inline __attribute__((always_inline)) void row_groups_sse2(const TriangleConsts& k, const TriangleRow& r) {
  const __m128 lane = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f), tie = _mm_set1_ps(kTie);
  const __m128 vx0 = _mm_set1_ps(k.x0), vx1 = _mm_set1_ps(k.x1), vx2 = _mm_set1_ps(k.x2);
  const __m128 near0 = _mm_set1_ps(k.near0), near1 = _mm_set1_ps(k.near1), near2 = _mm_set1_ps(k.near2);
  const __m128 iz_step = _mm_set1_ps(k.iz_step), iz_lo = _mm_set1_ps(k.iz_lo), iz_hi = _mm_set1_ps(k.iz_hi);
  const __m128i id = _mm_set1_epi32(k.id);
  const __m128 dy0 = _mm_set1_ps(r.dy0), dy1 = _mm_set1_ps(r.dy1), dy2 = _mm_set1_ps(r.dy2);
  const __m128 last = _mm_set1_ps(static_cast<float>(r.xb)), iz_row = _mm_set1_ps(r.iz_row);
  for (int x = r.xa; x <= r.xb; x += 4) {  // xa: a multiple of 4
    const __m128 px = _mm_add_ps(_mm_set1_ps(static_cast<float>(x)), lane);
    const __m128 dx0 = _mm_sub_ps(vx0, px), dx1 = _mm_sub_ps(vx1, px), dx2 = _mm_sub_ps(vx2, px);
    const __m128 w0 = _mm_sub_ps(_mm_mul_ps(dx1, dy2), _mm_mul_ps(dy1, dx2));  // E(p1, p2, p)
    const __m128 w1 = _mm_sub_ps(_mm_mul_ps(dx2, dy0), _mm_mul_ps(dy2, dx0));  // E(p2, p0, p)
    const __m128 w2 = _mm_sub_ps(_mm_mul_ps(dx0, dy1), _mm_mul_ps(dy0, dx1));  // E(p0, p1, p)
    const __m128 inside = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(w0, near0), _mm_cmpge_ps(w1, near1)),
                                     _mm_and_ps(_mm_cmpge_ps(w2, near2), _mm_cmple_ps(px, last)));
    __m128 iz = _mm_add_ps(_mm_mul_ps(iz_step, px), iz_row);
    iz = _mm_min_ps(_mm_max_ps(iz, iz_lo), iz_hi);
    const __m128 old = _mm_load_ps(r.depth + x);
    const __m128 take = _mm_and_ps(inside, _mm_cmpge_ps(iz, _mm_mul_ps(old, tie)));
    _mm_store_ps(r.depth + x, _mm_or_ps(_mm_and_ps(take, iz), _mm_andnot_ps(take, old)));
    const __m128i take_i = _mm_castps_si128(take);
    __m128i* face_px = reinterpret_cast<__m128i*>(r.face + x);
    const __m128i old_face = _mm_load_si128(face_px);
    _mm_store_si128(face_px, _mm_or_si128(_mm_and_si128(take_i, id), _mm_andnot_si128(take_i, old_face)));
  }
}

/// row_groups_sse2 eight pixels at a time, for CPUs with AVX2: per pixel the same IEEE operations in the same order
/// (the function is compiled for AVX2 alone, without FMA, so no multiply-add is fused), hence the same bits. A group
/// starts at a multiple of 8 and leaves out the columns before xa, which the 4-wide groups do not test either (the
/// edge slack can hold a pixel just outside the bounding box of a sliver).
__attribute__((target("avx2"))) void row_groups_avx2(const TriangleConsts& k, const TriangleRow& r) {
  const __m256 lane = _mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f), tie = _mm256_set1_ps(kTie);
  const __m256 vx0 = _mm256_set1_ps(k.x0), vx1 = _mm256_set1_ps(k.x1), vx2 = _mm256_set1_ps(k.x2);
  const __m256 near0 = _mm256_set1_ps(k.near0), near1 = _mm256_set1_ps(k.near1), near2 = _mm256_set1_ps(k.near2);
  const __m256 iz_step = _mm256_set1_ps(k.iz_step), iz_lo = _mm256_set1_ps(k.iz_lo), iz_hi = _mm256_set1_ps(k.iz_hi);
  const __m256 id = _mm256_castsi256_ps(_mm256_set1_epi32(k.id));
  const __m256 dy0 = _mm256_set1_ps(r.dy0), dy1 = _mm256_set1_ps(r.dy1), dy2 = _mm256_set1_ps(r.dy2);
  const __m256 last = _mm256_set1_ps(static_cast<float>(r.xb)), iz_row = _mm256_set1_ps(r.iz_row);
  const __m256 first = _mm256_set1_ps(static_cast<float>(r.xa));
  for (int x = r.xa & ~7; x <= r.xb; x += 8) {
    const __m256 px = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), lane);
    const __m256 dx0 = _mm256_sub_ps(vx0, px), dx1 = _mm256_sub_ps(vx1, px), dx2 = _mm256_sub_ps(vx2, px);
    const __m256 w0 = _mm256_sub_ps(_mm256_mul_ps(dx1, dy2), _mm256_mul_ps(dy1, dx2));
    const __m256 w1 = _mm256_sub_ps(_mm256_mul_ps(dx2, dy0), _mm256_mul_ps(dy2, dx0));
    const __m256 w2 = _mm256_sub_ps(_mm256_mul_ps(dx0, dy1), _mm256_mul_ps(dy0, dx1));
    const __m256 inside =
        _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(w0, near0, _CMP_GE_OS), _mm256_cmp_ps(w1, near1, _CMP_GE_OS)),
                      _mm256_and_ps(_mm256_cmp_ps(w2, near2, _CMP_GE_OS),
                                    _mm256_and_ps(_mm256_cmp_ps(px, last, _CMP_LE_OS),
                                                  _mm256_cmp_ps(px, first, _CMP_GE_OS))));
    __m256 iz = _mm256_add_ps(_mm256_mul_ps(iz_step, px), iz_row);
    iz = _mm256_min_ps(_mm256_max_ps(iz, iz_lo), iz_hi);
    const __m256 old = _mm256_loadu_ps(r.depth + x);
    const __m256 take = _mm256_and_ps(inside, _mm256_cmp_ps(iz, _mm256_mul_ps(old, tie), _CMP_GE_OS));
    _mm256_storeu_ps(r.depth + x, _mm256_blendv_ps(old, iz, take));
    float* face_px = reinterpret_cast<float*>(r.face + x);
    _mm256_storeu_ps(face_px, _mm256_blendv_ps(_mm256_loadu_ps(face_px), id, take));
  }
}

/// What rasterise_faces reads of a PrimaryRaster: the projected vertices, the corners of every face and the faces of
/// one band [begin, end).
struct BandFaces {
  const float *sx, *sy, *inv_z;
  const std::int32_t* corners;
  const std::int32_t *begin, *end;
  int width;
};

// Each edge test is E(a, b, p) = (a_x − p_x)(b_y − p_y) − (a_y − p_y)(b_x − p_x), twice the signed area of (a, b, p),
// four or eight pixels p at once (row_groups_sse2; row_groups_avx2 where the CPU has AVX2), with the corners ordered
// so that inside is E ≥ −slack. E(b, a, p) is exactly −E(a, b, p) in
// floating point (the same two products subtracted the other way), so a pixel on an edge shared by two triangles is
// inside at least one of them: the test leaves no cracks in a mesh.
template <bool kAvx2>
inline __attribute__((always_inline)) void rasterise_faces(const BandFaces& bf, int y0, int y1, RasterBand& out) {
  const float *sx_ = bf.sx, *sy_ = bf.sy, *inv_z_ = bf.inv_z;
  const std::int32_t* corners_ = bf.corners;
  const int width_ = bf.width, stride = out.stride;
  float* const depth = out.depth.data();  // locals: the vector stores below may alias out's members
  std::int32_t* const faces = out.face.data();
  for (const std::int32_t* face = bf.begin; face != bf.end; ++face) {
    const std::int32_t f = *face;
    std::int32_t i0 = corners_[3 * f], i1 = corners_[3 * f + 1], i2 = corners_[3 * f + 2];
    const float ymin = std::min({sy_[i0], sy_[i1], sy_[i2]}), ymax = std::max({sy_[i0], sy_[i1], sy_[i2]});
    const int row_lo = std::max(y0, ceil_int(ymin - kBoxSlackPx)), row_hi = std::min(y1 - 1, floor_int(ymax + kBoxSlackPx));
    if (row_lo > row_hi) continue;
    const int col_lo = std::max(0, ceil_int(std::min({sx_[i0], sx_[i1], sx_[i2]}) - kBoxSlackPx));
    const int col_hi = std::min(width_ - 1, floor_int(std::max({sx_[i0], sx_[i1], sx_[i2]}) + kBoxSlackPx));
    if (col_lo > col_hi) continue;
    // Twice the signed area, E(p0, p1, p2) in double; a clockwise triangle swaps p1 and p2 (exactly negating E).
    double area = (double(sx_[i0]) - sx_[i2]) * (double(sy_[i1]) - sy_[i2]) -
                  (double(sy_[i0]) - sy_[i2]) * (double(sx_[i1]) - sx_[i2]);
    if (!(std::abs(area) > 0)) continue;
    if (area < 0) std::swap(i1, i2), area = -area;
    const float x0 = sx_[i0], x1 = sx_[i1], x2 = sx_[i2], ya0 = sy_[i0], ya1 = sy_[i1], ya2 = sy_[i2];
    const float iz0 = inv_z_[i0], iz1 = inv_z_[i1], iz2 = inv_z_[i2];
    // 1 / z is affine in the image: (E₀ / z₀ + E₁ / z₁ + E₂ / z₂) / area = a·x + b·y + c, held to the corners' range
    // against rounding; E_k is linear with slope (a_y − b_y) in x and (b_x − a_x) in y.
    const double per_area = 1.0 / area;
    const double iz_dx = (iz0 * (double(ya1) - ya2) + iz1 * (double(ya2) - ya0) + iz2 * (double(ya0) - ya1)) * per_area;
    const double iz_dy = (iz0 * (double(x2) - x1) + iz1 * (double(x0) - x2) + iz2 * (double(x1) - x0)) * per_area;
    const double iz_c = iz0 - iz_dx * x0 - iz_dy * ya0;
    TriangleConsts tri;
    tri.iz_lo = std::min({iz0, iz1, iz2}), tri.iz_hi = std::max({iz0, iz1, iz2});
    tri.iz_step = static_cast<float>(iz_dx);
    tri.x0 = x0, tri.x1 = x1, tri.x2 = x2;
    tri.id = f;
    // Pixels within kEdgeSlackPx of an edge count as inside it (E / |b − a| is the distance, |b − a| ≤ the L1 length):
    // a ray cast decides such pixels in its own rounding, and a silhouette pixel on the edge is kept as it keeps it.
    tri.near0 = -kEdgeSlackPx * (std::abs(x1 - x2) + std::abs(ya1 - ya2));
    tri.near1 = -kEdgeSlackPx * (std::abs(x2 - x0) + std::abs(ya2 - ya0));
    tri.near2 = -kEdgeSlackPx * (std::abs(x0 - x1) + std::abs(ya0 - ya1));
    const bool spans = col_hi - col_lo > kSpanFromWidthPx;
    const float ex[3][2] = {{x1, x2}, {x2, x0}, {x0, x1}}, ey[3][2] = {{ya1, ya2}, {ya2, ya0}, {ya0, ya1}};
    for (int y = row_lo; y <= row_hi; ++y) {
      const float py = static_cast<float>(y);
      int xa = col_lo, xb = col_hi;
      if (spans) {
        // The columns where each edge test can hold: E is linear in x with slope a_y − b_y; the span is widened by
        // two pixels on either side (the exact float test decides every pixel in it). Nearly horizontal edges bound
        // nothing (their crossing is ill-conditioned; the bounding box and the test still hold).
        for (int e = 0; e < 3; ++e) {
          const double ax = ex[e][0], bx = ex[e][1], ay = ey[e][0], by = ey[e][1];
          const double slope = ay - by;
          if (std::abs(slope) < 1e-3) continue;
          const double cross = -(ax * (by - y) - (ay - y) * bx) / slope;  // E = 0 there
          const double c = std::min(std::max(cross, -1e6), 1e6);
          if (slope > 0)
            xa = std::max(xa, static_cast<int>(c) - 2);
          else
            xb = std::min(xb, static_cast<int>(c) + 2);
        }
        if (xa > xb) continue;
      }
      // Groups start at multiples of their width: a group's load then meets earlier stores to the same bytes only,
      // never part of one (which would stall store forwarding between neighbouring triangles).
      TriangleRow r;
      r.xa = xa & ~3;
      r.xb = xb;
      r.dy0 = ya0 - py, r.dy1 = ya1 - py, r.dy2 = ya2 - py;
      r.iz_row = static_cast<float>(iz_c + iz_dy * y);
      r.depth = depth + static_cast<std::size_t>(y - y0) * stride;
      r.face = faces + static_cast<std::size_t>(y - y0) * stride;
      if constexpr (kAvx2)
        row_groups_avx2(tri, r);
      else
        row_groups_sse2(tri, r);
    }
  }
}

/// rasterise_faces with each row's groups inlined (the row's values stay in registers), for AVX2 and for SSE2.
__attribute__((target("avx2"))) void rasterise_faces_avx2(const BandFaces& bf, int y0, int y1, RasterBand& out) {
  rasterise_faces<true>(bf, y0, y1, out);
}
void rasterise_faces_sse2(const BandFaces& bf, int y0, int y1, RasterBand& out) {
  rasterise_faces<false>(bf, y0, y1, out);
}

}  // namespace

bool PrimaryRaster::setup(const RenderScene& scene, const core::Camera& camera,
                          const Eigen::Isometry3d& T_camera_world) {
  std::size_t n_vertices = 0, n_faces = 0;
  for (const RenderObject& o : scene.objects) n_vertices += o.mesh.vertices.size(), n_faces += o.mesh.faces.size();
  sx_.resize(n_vertices), sy_.resize(n_vertices), inv_z_.resize(n_vertices);
  corners_.resize(3 * n_faces);
  const Eigen::Matrix3d R = T_camera_world.linear();
  const Eigen::Vector3d t = T_camera_world.translation();
  std::size_t v_base = 0, f_out = 0;
  for (const RenderObject& o : scene.objects) {
    const core::Mesh& m = o.mesh;
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Eigen::Vector3d p = R * m.vertices[v].cast<double>() + t;
      if (!(p.z() >= kMinDepthM)) return false;
      // The pinhole projection: pixel (x, y) is the ray R·((x − cx) / fx, (y − cy) / fy, 1).
      sx_[v_base + v] = static_cast<float>(camera.fx * p.x() / p.z() + camera.cx);
      sy_[v_base + v] = static_cast<float>(camera.fy * p.y() / p.z() + camera.cy);
      inv_z_[v_base + v] = static_cast<float>(1.0 / p.z());
    }
    for (const auto& f : m.faces)
      for (int c = 0; c < 3; ++c) corners_[f_out++] = static_cast<std::int32_t>(v_base + f[c]);
    v_base += m.vertices.size();
  }
  width_ = camera.width;
  height_ = camera.height;
  // Faces into bands by their rows: a counting pass, then the faces in scene order (CSR).
  const int n_bands = bands();
  band_start_.assign(static_cast<std::size_t>(n_bands) + 1, 0);
  std::vector<std::int32_t> first_band(n_faces), last_band(n_faces);
  for (std::size_t f = 0; f < n_faces; ++f) {
    const std::int32_t* c = &corners_[3 * f];
    const float ymin = std::min({sy_[c[0]], sy_[c[1]], sy_[c[2]]}), ymax = std::max({sy_[c[0]], sy_[c[1]], sy_[c[2]]});
    const int row_lo = std::max(0, ceil_int(ymin - kBoxSlackPx)), row_hi = std::min(height_ - 1, floor_int(ymax + kBoxSlackPx));
    first_band[f] = row_lo / kBandRows, last_band[f] = row_hi / kBandRows;
    if (row_lo > row_hi) first_band[f] = 1, last_band[f] = 0;  // no row
    for (int b = first_band[f]; b <= last_band[f]; ++b) ++band_start_[b + 1];
  }
  for (int b = 0; b < n_bands; ++b) band_start_[b + 1] += band_start_[b];
  band_faces_.resize(band_start_[n_bands]);
  std::vector<std::size_t> fill(band_start_.begin(), band_start_.end() - 1);
  for (std::size_t f = 0; f < n_faces; ++f)
    for (int b = first_band[f]; b <= last_band[f]; ++b) band_faces_[fill[b]++] = static_cast<std::int32_t>(f);
  return true;
}


void PrimaryRaster::rasterise_band(int b, RasterBand& out) const {
  const int y0 = b * kBandRows, y1 = std::min(height_, y0 + kBandRows);
  out.y0 = y0;
  out.stride = (width_ + 7) / 8 * 8 + 8;  // a group of 4 or 8 pixels that starts inside a row ends inside its padding
  const std::size_t n_px = static_cast<std::size_t>(out.stride) * kBandRows;
  out.depth.assign(n_px, 0.0f);
  out.face.assign(n_px, -1);
  const BandFaces bf{sx_.data(), sy_.data(), inv_z_.data(), corners_.data(), band_faces_.data() + band_start_[b],
                     band_faces_.data() + band_start_[b + 1], width_};
  if (use_avx2())
    rasterise_faces_avx2(bf, y0, y1, out);
  else
    rasterise_faces_sse2(bf, y0, y1, out);
}

}  // namespace clothsense::simulation::detail
