// Parametric garment patterns: outlines per category, particle grid, seams, texture atlas.

#include "clothsense/simulation/garment.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::simulation {

using core::Category;
using core::Characteristic;
using Vec2 = Eigen::Vector2f;

std::optional<std::string> GarmentOptions::validate() const {
  if (!(rest_spacing_m >= 0.003 && rest_spacing_m <= 0.1)) return "rest_spacing_m must be in [0.003, 0.1] m";
  if (!(texture_px_per_m >= 50 && texture_px_per_m <= 5000)) return "texture_px_per_m must be in [50, 5000]";
  if (max_texture_side_px < 64) return "max_texture_side_px must be >= 64";
  if (!(size_scale > 0.2 && size_scale < 5)) return "size_scale must be in (0.2, 5)";
  if (!(layer_separation_m >= 0 && layer_separation_m <= 0.1)) return "layer_separation_m must be in [0, 0.1] m";
  return std::nullopt;
}

void Garment::validate(const std::string& where) const {
  const std::size_t n = rest_positions.size();
  if (n == 0) throw Error(where, "garment has no particles");
  if (pattern_xy.size() != n || panel.size() != n || grid_ij.size() != n || uvs.size() != n)
    throw Error(where, "per-particle arrays disagree in length (" + std::to_string(n) + " particles)");
  for (const auto& f : faces)
    for (int k : f)
      if (k < 0 || static_cast<std::size_t>(k) >= n) throw Error(where, "face index out of range");
  for (const auto& [a, b] : seams)
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= n || static_cast<std::size_t>(b) >= n)
      throw Error(where, "seam index out of range");
  if (texture.empty() || texture.type() != CV_8UC3) throw Error(where, "texture must be a non-empty CV_8UC3 image");
}

std::string color_class_name(ColorClass c) {
  switch (c) {
    case ColorClass::kWhite: return "white";
    case ColorClass::kDark: return "dark";
    case ColorClass::kColored: return "colored";
  }
  return "colored";
}

std::string pattern_kind_name(PatternKind p) {
  switch (p) {
    case PatternKind::kSolid: return "solid";
    case PatternKind::kStriped: return "striped";
    case PatternKind::kPlaid: return "plaid";
    case PatternKind::kPatterned: return "patterned";
    case PatternKind::kDenim: return "denim";
  }
  return "solid";
}

core::Characteristics applicable_characteristics(Category c) {
  using C = Characteristic;
  core::Characteristics s;
  auto on = [&](std::initializer_list<C> list) {
    for (C k : list) core::set(s, k);
  };
  on({C::kDarkColored, C::kColored, C::kWhiteColored, C::kStriped, C::kPatterns});
  switch (c) {
    case Category::kShortSleeveShirt:
      on({C::kCollar, C::kFrontPockets, C::kTopButtons, C::kGraphicPictures, C::kGraphicTexts, C::kVNeck, C::kPlaid,
          C::kRoundNeck, C::kBicepHem, C::kShoulderHem});
      break;
    case Category::kLongSleeveShirt:
      on({C::kCollar, C::kFrontPockets, C::kTopButtons, C::kGraphicPictures, C::kGraphicTexts, C::kVNeck, C::kPlaid,
          C::kRoundNeck, C::kDenim, C::kWristHem});
      break;
    case Category::kPants:
      on({C::kFrontPockets, C::kBackPockets, C::kSidePockets, C::kElasticBand, C::kFrontZipper, C::kTopButtons,
          C::kBeltLoops, C::kTopBrackets, C::kDenim, C::kPlaid, C::kAnkleHem, C::kShinHem, C::kInseam});
      break;
    case Category::kShorts:
      on({C::kFrontPockets, C::kBackPockets, C::kSidePockets, C::kElasticBand, C::kFrontZipper, C::kTopButtons,
          C::kBeltLoops, C::kTopBrackets, C::kDenim, C::kPlaid, C::kThighHem, C::kInseam, C::kGraphicTexts});
      break;
    case Category::kDress:
      on({C::kFrontZipper, C::kGraphicPictures, C::kVNeck, C::kRoundNeck, C::kPlaid, C::kShoulderHem, C::kBicepHem,
          C::kThighHem, C::kShinHem, C::kAnkleHem, C::kFrontPockets});
      break;
    case Category::kSocks:
      on({C::kElasticBand, C::kGraphicPictures});
      break;
    case Category::kCloth:
      on({C::kPlaid, C::kGraphicPictures});
      break;
    case Category::kJacket:
      on({C::kCollar, C::kFrontPockets, C::kSidePockets, C::kElasticBand, C::kFrontZipper, C::kTopButtons,
          C::kGraphicPictures, C::kGraphicTexts, C::kDenim, C::kPlaid, C::kWristHem});
      break;
    case Category::kUnderwear:
      on({C::kElasticBand, C::kGraphicTexts, C::kThighHem});
      break;
  }
  return s;
}

namespace {

/// A closed outline with a flag per edge (edge k joins p[k] and p[k+1]): open edges are not sewn.
struct Outline {
  std::vector<Vec2> p;
  std::vector<bool> open;
  void add(const Vec2& q, bool open_edge_after = false) {
    p.push_back(q);
    open.push_back(open_edge_after);
  }
};

bool inside(const Outline& o, const Vec2& q) {
  bool in = false;
  const std::size_t n = o.p.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = o.p[i];
    const Vec2& b = o.p[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

float segment_distance(const Vec2& q, const Vec2& a, const Vec2& b, Vec2* closest = nullptr) {
  const Vec2 ab = b - a;
  const float l2 = ab.squaredNorm();
  const float t = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.f, 1.f) : 0.f;
  const Vec2 c = a + t * ab;
  if (closest) *closest = c;
  return (q - c).norm();
}

/// Nearest outline edge of q: (distance, edge index).
std::pair<float, int> nearest_edge(const Outline& o, const Vec2& q, Vec2* closest = nullptr) {
  float best = std::numeric_limits<float>::infinity();
  int bi = -1;
  for (std::size_t k = 0; k < o.p.size(); ++k) {
    Vec2 c;
    const float d = segment_distance(q, o.p[k], o.p[(k + 1) % o.p.size()], &c);
    if (d < best) {
      best = d;
      bi = static_cast<int>(k);
      if (closest) *closest = c;
    }
  }
  return {best, bi};
}

/// Mirror the right half (x >= 0, listed from the bottom centre going counter-clockwise to the top
/// centre) into a full closed outline. `open_after[k]` marks edge k → k+1 of the right half.
Outline mirrored(const std::vector<Vec2>& right, const std::vector<bool>& open_after) {
  // right[0] and right[n-1] lie on the axis x = 0; edge k joins right[k] and right[k+1].
  Outline o;
  const std::size_t n = right.size();
  for (std::size_t k = 0; k + 1 < n; ++k) o.add(right[k], open_after[k]);
  o.add(right[n - 1], open_after[n - 2]);  // to mirror(right[n-2]): the mirror of edge n-2
  for (std::size_t k = n - 2; k >= 1; --k) o.add(Vec2(-right[k].x(), right[k].y()), open_after[k - 1]);
  return o;
}

struct Pattern {
  Outline front, back;
  bool single_layer = false;
};

// Quarter ellipse neckline points from (nw/2, top) down to (0, top - depth), right half.
void neck_right(std::vector<Vec2>& right, std::vector<bool>& open, float nw, float top, float depth, bool v) {
  const int steps = 6;
  for (int s = 0; s <= steps; ++s) {
    const float t = static_cast<float>(s) / steps;
    Vec2 q;
    if (v) q = Vec2(nw / 2 * (1 - t), top - depth * t);
    else {
      const float a = t * static_cast<float>(M_PI) / 2;
      q = Vec2(nw / 2 * std::cos(a), top - depth * std::sin(a));
    }
    right.push_back(q);
    open.push_back(true);
  }
}

}  // namespace

// ---- Outlines per category ----------------------------------------------------------------------

namespace {

struct Shape {
  Pattern pattern;
  std::map<std::string, double> sizes;  // for labels
  Vec2 neck_center{0, 0};               // front neck point (lowest)
  float shoulder_y = 0;
};

/// Shirt/jacket/dress upper body. body width W, length L; sleeve length sl (0 = sleeveless),
/// sleeve angle theta below horizontal, sleeve end width we, armhole a, neck width nw, front/back depth.
Shape top_shape(float W, float L, float sl, float theta, float we, float a, float nw, float nd_front, float nd_back,
                bool v_front, float hem_flare) {
  Shape sh;
  const float drop = 0.03f;  // shoulder slope
  const float top = L;
  auto build = [&](float nd, bool v) {
    std::vector<Vec2> r;
    std::vector<bool> op;
    r.push_back({0, 0});
    op.push_back(true);  // hem (open) from centre to the right corner
    r.push_back({W / 2 + hem_flare, 0});
    op.push_back(false);  // side seam
    const Vec2 P(W / 2, top - a);  // armpit
    const Vec2 S(W / 2 - (sl > 0 ? 0.0f : 0.04f), top - drop);  // shoulder point
    if (sl > 0) {
      const Vec2 d(std::cos(theta), -std::sin(theta));
      const Vec2 nrm(-std::sin(theta), -std::cos(theta));  // from the sleeve top line toward its underside
      const Vec2 E1 = S + sl * d;
      const Vec2 E2 = E1 + we * nrm;
      // Underside of the sleeve runs from the armpit to E2.
      r.push_back(P);
      op.push_back(false);
      r.push_back(E2);
      op.push_back(true);  // sleeve end is open
      r.push_back(E1);
      op.push_back(false);
      r.push_back(S);
      op.push_back(false);  // shoulder seam
    } else {
      // Sleeveless: armhole curve (open) from the armpit up to the shoulder strap.
      r.push_back(P);
      op.push_back(true);
      r.push_back({W / 2 - 0.05f, top - a * 0.5f});
      op.push_back(true);
      r.push_back(S);
      op.push_back(false);
    }
    neck_right(r, op, nw, top, nd, v);
    return mirrored(r, op);
  };
  sh.pattern.front = build(nd_front, v_front);
  sh.pattern.back = build(nd_back, false);
  sh.neck_center = {0, top - nd_front};
  sh.shoulder_y = top - drop;
  return sh;
}

/// Pants/shorts: waist width ww, hip width hw, length L, crotch depth c, hem width per leg hwl.
Shape bottom_shape(float ww, float hw, float L, float c, float hwl) {
  Shape sh;
  std::vector<Vec2> r;
  std::vector<bool> op;
  const float gap = std::max(0.01f, hw / 2 + 0.02f - hwl);  // centre gap between the legs at the hem, half
  r.push_back({0, L - c});  // crotch point
  op.push_back(false);      // inseam
  r.push_back({gap, 0});
  op.push_back(true);  // leg hem
  r.push_back({gap + hwl, 0});
  op.push_back(false);  // outer side seam
  r.push_back({hw / 2 + 0.02f, L - c * 0.9f});
  op.push_back(false);
  r.push_back({hw / 2, L - 0.12f});
  op.push_back(false);
  r.push_back({ww / 2, L});
  op.push_back(true);  // waist
  r.push_back({0, L});
  op.push_back(true);
  Outline o = mirrored(r, op);
  sh.pattern.front = o;
  sh.pattern.back = o;
  return sh;
}

}  // namespace

// ---- Build: grid, faces, seams ------------------------------------------------------------------

namespace {

struct Grid {
  float h;
  int i0, j0, ni, nj;
  Vec2 pos(int i, int j) const { return Vec2((i0 + i) * h, (j0 + j) * h); }
};

/// A triangle of panel p over grid points (i, j).
struct GridTri {
  int p;
  std::array<std::array<int, 2>, 3> c;
};

/// The particle index of grid point (i, j) on panel p; -1 = no particle.
struct GridIndex {
  const Grid& gr;
  std::vector<int> index;
  explicit GridIndex(const Grid& g) : gr(g), index(static_cast<std::size_t>(g.ni * g.nj * 2), -1) {}
  int& operator()(int i, int j, int p) { return index[static_cast<std::size_t>((p * gr.nj + j) * gr.ni + i)]; }
};

/// Triangles of the grid cells inside one panel's outline: full cells split along a checkerboard diagonal (no
/// directional bias), cells with three corners inside give one triangle; a triangle is kept if its centroid is inside.
void triangulate_panel(const Outline& o, const Grid& gr, int p, std::vector<GridTri>& tris) {
  std::vector<char> in(static_cast<std::size_t>(gr.ni * gr.nj));
  for (int j = 0; j < gr.nj; ++j)
    for (int i = 0; i < gr.ni; ++i) in[static_cast<std::size_t>(j * gr.ni + i)] = inside(o, gr.pos(i, j));
  auto I = [&](int i, int j) { return in[static_cast<std::size_t>(j * gr.ni + i)] != 0; };
  auto centroid_in = [&](const std::array<int, 2>& u, const std::array<int, 2>& v, const std::array<int, 2>& w) {
    return inside(o, (gr.pos(u[0], u[1]) + gr.pos(v[0], v[1]) + gr.pos(w[0], w[1])) / 3.f);
  };
  for (int j = 0; j + 1 < gr.nj; ++j)
    for (int i = 0; i + 1 < gr.ni; ++i) {
      const std::array<int, 2> a{i, j}, b{i + 1, j}, c{i + 1, j + 1}, d{i, j + 1};
      const bool ia = I(i, j), ib = I(i + 1, j), ic = I(i + 1, j + 1), id = I(i, j + 1);
      const int count = ia + ib + ic + id;
      if (count == 4) {
        if (((i + j) & 1) == 0) {
          if (centroid_in(a, b, c)) tris.push_back({p, {a, b, c}});
          if (centroid_in(a, c, d)) tris.push_back({p, {a, c, d}});
        } else {
          if (centroid_in(a, b, d)) tris.push_back({p, {a, b, d}});
          if (centroid_in(b, c, d)) tris.push_back({p, {b, c, d}});
        }
      } else if (count == 3) {
        std::vector<std::array<int, 2>> q;
        for (const auto& v : {a, b, c, d})
          if (I(v[0], v[1])) q.push_back(v);
        if (centroid_in(q[0], q[1], q[2])) tris.push_back({p, {q[0], q[1], q[2]}});
      }
    }
}

/// Particles = grid points used by a triangle, numbered front first, row by row; the faces over them.
void number_particles(Garment& g, const Grid& gr, int panels, const std::vector<GridTri>& tris, GridIndex& idx) {
  for (const auto& t : tris)
    for (const auto& v : t.c) idx(v[0], v[1], t.p) = 0;
  for (int p = 0; p < panels; ++p)
    for (int j = 0; j < gr.nj; ++j)
      for (int i = 0; i < gr.ni; ++i) {
        int& k = idx(i, j, p);
        if (k < 0) continue;
        k = static_cast<int>(g.pattern_xy.size());
        g.pattern_xy.push_back(gr.pos(i, j));
        g.panel.push_back(p == 0 ? Panel::kFront : Panel::kBack);
        g.grid_ij.push_back({gr.i0 + i, gr.j0 + j});
      }
  for (const auto& t : tris) {
    std::array<int, 3> f{idx(t.c[0][0], t.c[0][1], t.p), idx(t.c[1][0], t.c[1][1], t.p), idx(t.c[2][0], t.c[2][1], t.p)};
    if (t.p == 1) std::swap(f[1], f[2]);  // back faces point down (outward)
    g.faces.push_back(f);
  }
}

/// Seams: a front boundary particle (on an edge used by one triangle) whose nearest outline edge is a sewn one,
/// joined to the back particle at the same grid point if that one is a boundary particle too.
void sew_seams(Garment& g, const Pattern& pat, const Grid& gr, GridIndex& idx) {
  std::map<std::pair<int, int>, int> edge_count;
  for (const auto& f : g.faces)
    for (int e = 0; e < 3; ++e) ++edge_count[{std::min(f[e], f[(e + 1) % 3]), std::max(f[e], f[(e + 1) % 3])}];
  std::vector<char> boundary(g.pattern_xy.size(), 0);
  for (const auto& [e, c] : edge_count)
    if (c == 1) boundary[static_cast<std::size_t>(e.first)] = boundary[static_cast<std::size_t>(e.second)] = 1;
  if (pat.single_layer) return;
  for (int j = 0; j < gr.nj; ++j)
    for (int i = 0; i < gr.ni; ++i) {
      const int f = idx(i, j, 0), b = idx(i, j, 1);
      if (f < 0 || b < 0 || !boundary[static_cast<std::size_t>(f)] || !boundary[static_cast<std::size_t>(b)]) continue;
      const auto [df, ef] = nearest_edge(pat.front, gr.pos(i, j));
      const auto [db, eb] = nearest_edge(pat.back, gr.pos(i, j));
      if (pat.front.open[static_cast<std::size_t>(ef)] || pat.back.open[static_cast<std::size_t>(eb)]) continue;
      if (df > 1.5f * gr.h || db > 1.5f * gr.h) continue;
      g.seams.emplace_back(f, b);
    }
}

void build_particles(Garment& g, const Pattern& pat, float h, float table_offset, float layer_sep) {
  // Bounding box of both outlines.
  Vec2 lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const Outline* o : {&pat.front, &pat.back})
    for (const auto& q : o->p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  const Vec2 centre = 0.5f * (lo + hi);
  Grid gr{h, static_cast<int>(std::floor(lo.x() / h)) - 1, static_cast<int>(std::floor(lo.y() / h)) - 1, 0, 0};
  gr.ni = static_cast<int>(std::ceil(hi.x() / h)) + 2 - gr.i0;
  gr.nj = static_cast<int>(std::ceil(hi.y() / h)) + 2 - gr.j0;

  const int panels = pat.single_layer ? 1 : 2;
  GridIndex idx(gr);
  std::vector<GridTri> tris;
  for (int p = 0; p < panels; ++p) triangulate_panel(p == 0 ? pat.front : pat.back, gr, p, tris);
  number_particles(g, gr, panels, tris, idx);
  sew_seams(g, pat, gr, idx);
  // Canonical flat pose: back panel on the table, front one layer (the collision distance) above;
  // the seams are stitches of that length.
  const std::size_t n = g.pattern_xy.size();
  g.rest_positions.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 q = g.pattern_xy[k] - centre;
    float z = table_offset;
    if (!pat.single_layer) z += g.panel[k] == Panel::kFront ? layer_sep : 0.f;
    g.rest_positions[k] = Eigen::Vector3f(q.x(), q.y(), z);
  }
  // Pattern coordinates stay centred too.
  for (auto& q : g.pattern_xy) q -= centre;
  g.front_outline = pat.front.p;
  g.back_outline = pat.back.p;
  for (auto& q : g.front_outline) q -= centre;
  for (auto& q : g.back_outline) q -= centre;
  g.width_m = hi.x() - lo.x();
  g.height_m = hi.y() - lo.y();
}

}  // namespace

// ---- More outlines ------------------------------------------------------------------------------

namespace {

Shape sock_shape(float w, float H, float fl, float fw) {
  Shape sh;
  Outline o;
  o.add({0, H});
  o.add({0, fw * 0.55f});
  for (int s = 1; s <= 4; ++s) {  // heel arc
    const float a = static_cast<float>(M_PI) * (1.0f + 0.5f * s / 4.0f);
    o.add({fw * 0.45f + fw * 0.45f * std::cos(a), fw * 0.55f + fw * 0.55f * std::sin(a)});
  }
  o.add({fl - fw / 2, 0});
  for (int s = 1; s <= 5; ++s) {  // toe arc
    const float a = static_cast<float>(M_PI) * (-0.5f + s / 6.0f);
    o.add({fl - fw / 2 + fw / 2 * std::cos(a), fw / 2 + fw / 2 * std::sin(a)});
  }
  o.add({fl - fw / 2, fw});
  o.add({w, fw});
  o.add({w, H}, true);  // top opening
  sh.pattern.front = o;
  sh.pattern.back = o;
  return sh;
}

Shape cloth_shape(float W, float H) {
  Shape sh;
  Outline o;
  o.add({-W / 2, -H / 2}, true);
  o.add({W / 2, -H / 2}, true);
  o.add({W / 2, H / 2}, true);
  o.add({-W / 2, H / 2}, true);
  sh.pattern.front = o;
  sh.pattern.back = o;
  sh.pattern.single_layer = true;  // a towel is one layer of fabric
  return sh;
}

Shape briefs_shape(float ww, float H, float cw, float side) {
  std::vector<Vec2> r;
  std::vector<bool> op;
  r.push_back({0, 0});
  op.push_back(false);  // crotch seam
  r.push_back({cw / 2, 0});
  op.push_back(true);  // leg opening
  for (int s = 1; s <= 4; ++s) {
    const float t = s / 4.0f;
    r.push_back({cw / 2 + (ww / 2 - cw / 2) * (1 - std::cos(t * static_cast<float>(M_PI) / 2)),
                 (H - side) * std::sin(t * static_cast<float>(M_PI) / 2)});
    op.push_back(s < 4);
  }
  r.push_back({ww / 2, H});
  op.push_back(true);  // waist
  r.push_back({0, H});
  op.push_back(true);
  Shape sh;
  sh.pattern.front = mirrored(r, op);
  sh.pattern.back = sh.pattern.front;
  return sh;
}

// ---- Appearance ---------------------------------------------------------------------------------

cv::Scalar hsv_to_bgr(double h_deg, double s, double v) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h_deg / 2, s * 255, v * 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

cv::Scalar color_of_class(ColorClass cc, core::Rng& rng) {
  switch (cc) {
    case ColorClass::kWhite: {
      const double v = rng.uniform(0.9, 1.0);
      return hsv_to_bgr(rng.uniform(0, 360), rng.uniform(0, 0.06), v);
    }
    case ColorClass::kDark: return hsv_to_bgr(rng.uniform(0, 360), rng.uniform(0, 0.5), rng.uniform(0.06, 0.2));
    case ColorClass::kColored: break;
  }
  return hsv_to_bgr(rng.uniform(0, 360), rng.uniform(0.45, 0.95), rng.uniform(0.45, 0.95));
}

cv::Scalar contrast_color(const cv::Scalar& base, core::Rng& rng) {
  const double lum = 0.114 * base[0] + 0.587 * base[1] + 0.299 * base[2];
  if (lum > 140) return hsv_to_bgr(rng.uniform(0, 360), rng.uniform(0.5, 1.0), rng.uniform(0.2, 0.6));
  return hsv_to_bgr(rng.uniform(0, 360), rng.uniform(0.2, 0.8), rng.uniform(0.75, 1.0));
}

cv::Scalar shade(const cv::Scalar& c, double f) {
  return cv::Scalar(std::clamp(c[0] * f, 0.0, 255.0), std::clamp(c[1] * f, 0.0, 255.0), std::clamp(c[2] * f, 0.0, 255.0));
}

const char* const kWords[] = {"LAUNDRY", "CLOTH", "SENSE", "HELLO", "SPORT", "TEAM 23", "OCEAN", "RUN", "LOVE",
                              "CITY", "ROBOT", "2026", "WILD", "PEACE", "GO!"};

/// Draws in pattern coordinates onto a panel image (x right, y up → pixel column, row).
struct Canvas {
  cv::Mat img;
  float ppm;
  Vec2 lo, hi;
  cv::Point px(const Vec2& q) const {
    return {static_cast<int>(std::lround((q.x() - lo.x()) * ppm)), static_cast<int>(std::lround((hi.y() - q.y()) * ppm))};
  }
  int len(float m) const { return std::max(1, static_cast<int>(std::lround(m * ppm))); }
  std::vector<cv::Point> poly(const std::vector<Vec2>& pts) const {
    std::vector<cv::Point> out;
    for (const auto& q : pts) out.push_back(px(q));
    return out;
  }
  void rect(const Vec2& a, const Vec2& b, const cv::Scalar& c, int thick = -1) const {
    cv::rectangle(img, px(a), px(b), c, thick, cv::LINE_AA);
  }
  void line(const Vec2& a, const Vec2& b, const cv::Scalar& c, float width_m) const {
    cv::line(img, px(a), px(b), c, len(width_m), cv::LINE_AA);
  }
  /// Dashed stitch line.
  void stitch(const Vec2& a, const Vec2& b, const cv::Scalar& c) const {
    const float L = (b - a).norm();
    const int n = std::max(1, static_cast<int>(L / 0.012f));
    for (int k = 0; k < n; ++k) {
      const Vec2 p0 = a + (b - a) * (k / static_cast<float>(n));
      const Vec2 p1 = a + (b - a) * ((k + 0.6f) / static_cast<float>(n));
      line(p0, p1, c, 0.0025f);
    }
  }
};

void draw_fabric(Canvas& cv_, const GarmentAppearance& ap, const cv::Scalar& base, const cv::Scalar& accent, core::Rng& rng) {
  cv::Mat& img = cv_.img;
  img.setTo(base);
  switch (ap.pattern) {
    case PatternKind::kSolid: break;
    case PatternKind::kStriped: {
      const float period = static_cast<float>(rng.uniform(0.015, 0.06));
      const float width = period * static_cast<float>(rng.uniform(0.3, 0.6));
      const bool vertical = rng.bernoulli(0.25);
      const int n = cv_.len(vertical ? cv_.hi.x() - cv_.lo.x() : cv_.hi.y() - cv_.lo.y());
      for (float s = 0; s < n; s += period * cv_.ppm) {
        const int w = cv_.len(width);
        if (vertical) cv::rectangle(img, {static_cast<int>(s), 0}, {static_cast<int>(s) + w, img.rows}, accent, -1);
        else cv::rectangle(img, {0, static_cast<int>(s)}, {img.cols, static_cast<int>(s) + w}, accent, -1);
      }
      break;
    }
    case PatternKind::kPlaid: {
      const float period = static_cast<float>(rng.uniform(0.04, 0.1));
      const cv::Scalar second = contrast_color(accent, rng);
      cv::Mat layer = img.clone();
      for (float s = 0; s < std::max(img.cols, img.rows); s += period * cv_.ppm) {
        const int w = cv_.len(period * 0.35f), w2 = cv_.len(period * 0.08f);
        cv::rectangle(layer, {static_cast<int>(s), 0}, {static_cast<int>(s) + w, img.rows}, accent, -1);
        cv::rectangle(layer, {0, static_cast<int>(s)}, {img.cols, static_cast<int>(s) + w}, accent, -1);
        const int o = static_cast<int>(s) + cv_.len(period * 0.65f);
        cv::rectangle(layer, {o, 0}, {o + w2, img.rows}, second, -1);
        cv::rectangle(layer, {0, o}, {img.cols, o + w2}, second, -1);
      }
      cv::addWeighted(img, 0.45, layer, 0.55, 0, img);
      break;
    }
    case PatternKind::kPatterned: {
      const float period = static_cast<float>(rng.uniform(0.03, 0.07));
      const int motif = rng.uniform_int(0, 2);
      const int r = cv_.len(period * 0.22f);
      int row = 0;
      for (float y = 0; y < img.rows; y += period * cv_.ppm, ++row)
        for (float x = (row % 2) * period * cv_.ppm * 0.5f; x < img.cols; x += period * cv_.ppm) {
          const cv::Point c(static_cast<int>(x), static_cast<int>(y));
          if (motif == 0) cv::circle(img, c, r, accent, -1, cv::LINE_AA);
          else if (motif == 1) {
            std::vector<cv::Point> tri{c + cv::Point(0, -r), c + cv::Point(r, r), c + cv::Point(-r, r)};
            cv::fillConvexPoly(img, tri, accent, cv::LINE_AA);
          } else {
            cv::line(img, c + cv::Point(-r, -r), c + cv::Point(r, r), accent, std::max(1, r / 2), cv::LINE_AA);
            cv::line(img, c + cv::Point(-r, r), c + cv::Point(r, -r), accent, std::max(1, r / 2), cv::LINE_AA);
          }
        }
      break;
    }
    case PatternKind::kDenim: {
      // Twill: fine diagonal lines of lighter and darker threads plus per-pixel noise.
      const int step = std::max(2, cv_.len(0.003f));
      for (int k = -img.rows; k < img.cols; k += step)
        cv::line(img, {k, img.rows}, {k + img.rows, 0}, shade(base, 1.25), 1, cv::LINE_AA);
      cv::Mat noise(img.size(), CV_8UC3);
      for (int y = 0; y < noise.rows; ++y)
        for (int x = 0; x < noise.cols; ++x) {
          const auto v = static_cast<unsigned char>(rng.uniform_int(0, 24));
          noise.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
        }
      cv::add(img, noise, img);
      break;
    }
  }
}

}  // namespace

// ---- make_garment -------------------------------------------------------------------------------

namespace {

using C = Characteristic;

struct Features {
  // Geometry needed to place the drawn characteristics (un-centred pattern coordinates).
  float W = 0, L = 0, nw = 0, nd = 0, sl = 0, theta = 0, we = 0, a = 0;  // tops
  float ww = 0, hw = 0, c = 0, hwl = 0;                                   // bottoms
  Vec2 sleeve_end_r[2];  // right sleeve end points (E2, E1)
};

/// Draws sizes (scaled by GarmentOptions::size_scale) and events from the garment's one random stream.
struct Sampler {
  core::Rng& rng;
  float k;  ///< size scale
  float U(double lo, double hi) const { return static_cast<float>(rng.uniform(lo, hi)) * k; }
  float U(const std::pair<double, double>& range) const { return U(range.first, range.second); }
};

/// P(pattern) by kind; solid is the rest.
struct PatternOdds {
  double striped, plaid, patterns, denim;
};

PatternKind pick_pattern(core::Rng& rng, const PatternOdds& p) {
  const double u = rng.uniform();
  if (u < p.denim) return PatternKind::kDenim;
  if (u < p.denim + p.striped) return PatternKind::kStriped;
  if (u < p.denim + p.striped + p.plaid) return PatternKind::kPlaid;
  if (u < p.denim + p.striped + p.plaid + p.patterns) return PatternKind::kPatterned;
  return PatternKind::kSolid;
}

/// A probability that is never drawn: the detail does not exist for the category, and no random number is used.
constexpr double kNoDraw = -1;
using Range = std::pair<double, double>;

/// One top category (shirts, jacket, dress): its size ranges [m] and the odds of its details. The odds are chosen so
/// that the generated population carries [Diss Table 3.2]'s characteristics in plausible shares.
struct TopSpec {
  Category category;
  Range W, L, armhole, neck_width, sleeve_length;
  Range flare;                  ///< hem flare [m]; kNoDraw in .first = none
  double sleeveless;            ///< tank tops and sleeveless dresses
  double collar;                ///< kNoDraw: never
  double v_neck;                ///< without a collar
  double graphics, text;        ///< text kNoDraw: never
  double top_buttons;           ///< with a collar; kNoDraw: never
  double plaid_collar, plaid;   ///< P(plaid) with and without a collar
  double patterns, denim;       ///< P(patterned), P(denim); striped is 0.15 for every top
  double zipper, side_pockets;  ///< kNoDraw: never
  double front_pockets_collar, front_pockets;
  double elastic_band;          ///< kNoDraw: never
};

// clang-format off
constexpr TopSpec kTopSpecs[] = {
  //                             W            L            armhole      neck width   sleeve length
  {Category::kShortSleeveShirt, {0.44, 0.58}, {0.6, 0.78}, {0.19, 0.24}, {0.15, 0.2}, {0.15, 0.24}, {0.0, 0.02},
  // sleeveless collar   v_neck graphics text  buttons  plaid(c) plaid patterns denim zipper   side     front(c) front elastic
     0.15,      0.3,     0.18,  0.4,     0.15, 0.85,    0.2,     0.05, 0.12,    0.0,  kNoDraw, kNoDraw, 0.45,    0.12, kNoDraw},
  {Category::kLongSleeveShirt,  {0.44, 0.58}, {0.6, 0.78}, {0.19, 0.24}, {0.15, 0.2}, {0.55, 0.65}, {0.0, 0.02},
     kNoDraw,   0.45,    0.18,  0.2,     0.1,  0.85,    0.2,     0.05, 0.12,    0.05, kNoDraw, kNoDraw, 0.45,    0.12, kNoDraw},
  {Category::kJacket,           {0.52, 0.66}, {0.62, 0.78}, {0.24, 0.28}, {0.17, 0.21}, {0.58, 0.68}, {kNoDraw, 0},
     kNoDraw,   0.7,     kNoDraw, 0.2,   0.1,  kNoDraw, 0.2,     0.05, 0.12,    0.15, 0.8,     0.7,     0.4,     0.4,  0.3},
  {Category::kDress,            {0.36, 0.46}, {0.8, 1.15}, {0.19, 0.24}, {0.15, 0.2}, {0.1, 0.16},  {0.08, 0.25},
     0.6,       kNoDraw, 0.35,  0.1,     kNoDraw, 0.85, 0.2,     0.05, 0.3,     0.0,  0.1,     kNoDraw, 0.1,     0.1,  kNoDraw},
};
// clang-format on

const TopSpec& top_spec(Category c) {
  for (const TopSpec& s : kTopSpecs)
    if (s.category == c) return s;
  throw Error("make_garment", "not a top category");
}

bool draw_event(core::Rng& rng, double p) { return p != kNoDraw && rng.bernoulli(p); }

/// What the category's design step decides: the outline, the placement geometry and the characteristics.
struct Design {
  Shape shape;
  Features ft;
  core::Characteristics ch;
  bool collar = false, v_neck = false, round_neck = false, graphics = false, text = false;
};

/// The neck of a top: a collar, a V or a round neck, and its depth [m].
void design_neck(Design& d, const TopSpec& s, const Sampler& S) {
  const bool jacket = s.category == Category::kJacket;
  d.collar = draw_event(S.rng, s.collar);
  if (jacket) {
    d.ft.nd = S.U(0.05, 0.08);
  } else if (d.collar) {
    d.ft.nd = S.U(0.06, 0.09);
  } else {
    d.v_neck = S.rng.bernoulli(s.v_neck);
    d.round_neck = !d.v_neck;
    d.ft.nd = d.v_neck ? S.U(0.14, 0.22) : S.U(0.06, 0.11);
  }
}

/// The characteristics of a top after its outline: hems, print, pattern, fastenings and pockets.
void design_top_details(Design& d, const TopSpec& s, bool sleeveless, Sampler& S, GarmentAppearance& ap) {
  const bool jacket = s.category == Category::kJacket, dress = s.category == Category::kDress;
  const bool long_sleeve = s.category == Category::kLongSleeveShirt || jacket;
  core::Characteristics& ch = d.ch;
  core::set(ch, C::kCollar, d.collar);
  core::set(ch, C::kVNeck, d.v_neck);
  core::set(ch, C::kRoundNeck, d.round_neck);
  if (s.category == Category::kShortSleeveShirt) core::set(ch, sleeveless ? C::kShoulderHem : C::kBicepHem);
  if (long_sleeve) core::set(ch, C::kWristHem);
  if (dress) {
    core::set(ch, sleeveless ? C::kShoulderHem : C::kBicepHem);
    // Skirt hem region by length: thigh (short), shin (midi), ankle (maxi).
    core::set(ch, d.ft.L < 0.9f * S.k ? C::kThighHem : (d.ft.L < 1.05f * S.k ? C::kShinHem : C::kAnkleHem));
  }
  d.graphics = S.rng.bernoulli(s.graphics);
  d.text = draw_event(S.rng, s.text);
  ap.pattern = pick_pattern(S.rng, {0.15, d.collar ? s.plaid_collar : s.plaid, s.patterns, s.denim});
  if (d.collar) core::set(ch, C::kTopButtons, draw_event(S.rng, s.top_buttons));
  if (s.zipper != kNoDraw) {
    const bool zip = S.rng.bernoulli(s.zipper);
    core::set(ch, C::kFrontZipper, zip);
    if (jacket) core::set(ch, C::kTopButtons, !zip);
  }
  if (s.side_pockets != kNoDraw) core::set(ch, C::kSidePockets, S.rng.bernoulli(s.side_pockets));
  core::set(ch, C::kFrontPockets, S.rng.bernoulli(d.collar ? s.front_pockets_collar : s.front_pockets));
  if (s.elastic_band != kNoDraw) core::set(ch, C::kElasticBand, S.rng.bernoulli(s.elastic_band));
}

/// Shirts, jacket and dress.
Design design_top(Category category, Sampler& S, GarmentAppearance& ap) {
  const TopSpec& s = top_spec(category);
  const bool long_sleeve = category == Category::kLongSleeveShirt || category == Category::kJacket;
  Design d;
  Features& ft = d.ft;
  ft.W = S.U(s.W);
  ft.L = S.U(s.L);
  ft.a = S.U(s.armhole);
  ft.nw = S.U(s.neck_width);
  const bool sleeveless = draw_event(S.rng, s.sleeveless);
  if (long_sleeve) {
    ft.sl = S.U(s.sleeve_length);
    ft.theta = static_cast<float>(S.rng.uniform(0.75, 1.05));
    ft.we = S.U(0.09, 0.12);
  } else if (!sleeveless) {
    ft.sl = S.U(s.sleeve_length);
    ft.theta = static_cast<float>(S.rng.uniform(0.35, 0.6));
    ft.we = S.U(0.14, 0.19);
  }
  design_neck(d, s, S);
  const float flare = s.flare.first == kNoDraw ? 0.0f : S.U(s.flare);
  d.shape = top_shape(ft.W, ft.L, ft.sl, ft.theta, ft.we, ft.a, ft.nw, ft.nd, S.U(0.015, 0.03), d.v_neck, flare);
  design_top_details(d, s, sleeveless, S, ap);
  d.shape.sizes = {{"body_width_m", ft.W}, {"length_m", ft.L}, {"sleeve_length_m", ft.sl}, {"neck_depth_m", ft.nd}};
  return d;
}

/// Pants and shorts: jeans, chinos/slacks or sweat/sport style.
Design design_bottom(Category category, Sampler& S, GarmentAppearance& ap) {
  const bool pants = category == Category::kPants;
  Design d;
  Features& ft = d.ft;
  core::Characteristics& ch = d.ch;
  ft.ww = S.U(0.34, 0.44);
  ft.hw = ft.ww + S.U(0.02, 0.07);
  ft.c = S.U(0.24, 0.3);
  bool shin = pants && S.rng.bernoulli(0.15);
  ft.L = pants ? (shin ? S.U(0.7, 0.82) : S.U(0.92, 1.1)) : S.U(0.38, 0.55);
  ft.hwl = pants ? S.U(0.16, 0.22) : S.U(0.24, 0.3);
  ft.hwl = std::min(ft.hwl, ft.hw / 2 + 0.01f);
  d.shape = bottom_shape(ft.ww, ft.hw, ft.L, ft.c, ft.hwl);
  core::set(ch, C::kInseam);
  core::set(ch, pants ? (shin ? C::kShinHem : C::kAnkleHem) : C::kThighHem);
  const double u = S.rng.uniform();
  const int style = u < 0.4 ? 0 : (u < 0.7 ? 1 : 2);  // 0 jeans, 1 chinos/slacks, 2 sweat/sport
  if (style == 0) ap.pattern = PatternKind::kDenim;
  else ap.pattern = pick_pattern(S.rng, {0.05, 0.08, 0.07, 0.0});
  if (style == 0 && ap.color_class == ColorClass::kWhite && S.rng.bernoulli(0.7)) ap.color_class = ColorClass::kColored;
  if (style <= 1) {
    core::set(ch, C::kBeltLoops);
    core::set(ch, C::kFrontZipper);
    core::set(ch, C::kFrontPockets);
    core::set(ch, C::kBackPockets, S.rng.bernoulli(0.85));
    core::set(ch, C::kTopButtons, style == 0 || S.rng.bernoulli(0.5));
    core::set(ch, C::kTopBrackets, !core::has(ch, C::kTopButtons) || S.rng.bernoulli(0.15));
    core::set(ch, C::kSidePockets, S.rng.bernoulli(style == 1 ? 0.3 : 0.1));
  } else {
    core::set(ch, C::kElasticBand);
    core::set(ch, C::kSidePockets, S.rng.bernoulli(0.4));
    core::set(ch, C::kBackPockets, S.rng.bernoulli(0.2));
    d.text = !pants && S.rng.bernoulli(0.2);
  }
  d.shape.sizes = {{"waist_width_m", ft.ww}, {"length_m", ft.L}, {"crotch_depth_m", ft.c}, {"hem_width_m", ft.hwl}};
  return d;
}

Design design_socks(Sampler& S, GarmentAppearance& ap) {
  Design d;
  const float w = S.U(0.08, 0.105);
  const float H = S.U(0.16, 0.36);
  const float fl = S.U(0.2, 0.27);
  d.shape = sock_shape(w, H, fl, w * 0.95f);
  core::set(d.ch, C::kElasticBand);
  ap.pattern = pick_pattern(S.rng, {0.25, 0.0, 0.2, 0.0});
  d.ft.W = w;
  d.ft.L = H;
  d.shape.sizes = {{"leg_width_m", w}, {"leg_length_m", H}, {"foot_length_m", fl}};
  return d;
}

/// A towel or a washcloth (35 %).
Design design_cloth(Sampler& S, GarmentAppearance& ap) {
  Design d;
  const bool wash = S.rng.bernoulli(0.35);
  const float W = wash ? S.U(0.25, 0.35) : S.U(0.5, 0.9), H = wash ? S.U(0.25, 0.35) : S.U(0.3, 0.55);
  d.shape = cloth_shape(W, H);
  ap.pattern = pick_pattern(S.rng, {0.25, 0.12, 0.2, 0.0});
  d.graphics = S.rng.bernoulli(0.05);
  d.ft.W = W;
  d.ft.L = H;
  d.shape.sizes = {{"width_m", W}, {"height_m", H}};
  return d;
}

/// Boxers (40 %) or briefs.
Design design_underwear(Sampler& S, GarmentAppearance& ap) {
  Design d;
  Features& ft = d.ft;
  const bool boxers = S.rng.bernoulli(0.4);
  if (boxers) {
    ft.ww = S.U(0.3, 0.38);
    ft.hw = ft.ww + S.U(0.02, 0.05);
    ft.c = S.U(0.2, 0.24);
    ft.L = ft.c + S.U(0.08, 0.14);
    ft.hwl = std::min(S.U(0.22, 0.27), ft.hw / 2 + 0.01f);
    d.shape = bottom_shape(ft.ww, ft.hw, ft.L, ft.c, ft.hwl);
    core::set(d.ch, C::kThighHem);
  } else {
    ft.ww = S.U(0.28, 0.36);
    ft.L = S.U(0.2, 0.28);
    d.shape = briefs_shape(ft.ww, ft.L, S.U(0.07, 0.1), S.U(0.05, 0.09));
  }
  core::set(d.ch, C::kElasticBand);
  d.text = S.rng.bernoulli(0.25);  // brand text on the waistband
  ap.pattern = pick_pattern(S.rng, {0.1, boxers ? 0.1 : 0.0, 0.2, 0.0});
  d.shape.sizes = {{"waist_width_m", ft.ww}, {"length_m", ft.L}, {"boxers", boxers ? 1.0 : 0.0}};
  return d;
}

Design design_garment(Category category, Sampler& S, GarmentAppearance& ap) {
  switch (category) {
    case Category::kShortSleeveShirt:
    case Category::kLongSleeveShirt:
    case Category::kJacket:
    case Category::kDress: return design_top(category, S, ap);
    case Category::kPants:
    case Category::kShorts: return design_bottom(category, S, ap);
    case Category::kSocks: return design_socks(S, ap);
    case Category::kCloth: return design_cloth(S, ap);
    case Category::kUnderwear: return design_underwear(S, ap);
  }
  throw Error("make_garment", "unknown category");
}

/// The characteristics of colour and pattern, masked by what the category can carry; the appearance re-derived from
/// what survived the mask.
void finish_characteristics(Design& d, Category category, GarmentAppearance& ap) {
  core::Characteristics& ch = d.ch;
  core::set(ch, C::kGraphicPictures, d.graphics);
  core::set(ch, C::kGraphicTexts, d.text);
  core::set(ch, C::kDarkColored, ap.color_class == ColorClass::kDark);
  core::set(ch, C::kColored, ap.color_class == ColorClass::kColored);
  core::set(ch, C::kWhiteColored, ap.color_class == ColorClass::kWhite);
  core::set(ch, C::kDenim, ap.pattern == PatternKind::kDenim);
  core::set(ch, C::kPlaid, ap.pattern == PatternKind::kPlaid);
  core::set(ch, C::kStriped, ap.pattern == PatternKind::kStriped);
  core::set(ch, C::kPatterns, ap.pattern == PatternKind::kPatterned);
  ch &= applicable_characteristics(category);
  if (!core::has(ch, C::kDenim) && ap.pattern == PatternKind::kDenim) ap.pattern = PatternKind::kSolid;
  if (!core::has(ch, C::kPlaid) && ap.pattern == PatternKind::kPlaid) ap.pattern = PatternKind::kSolid;
  d.graphics = core::has(ch, C::kGraphicPictures);
  d.text = core::has(ch, C::kGraphicTexts);
}

void draw_hem(const Canvas& cv_, const Vec2& a, const Vec2& b, const Vec2& inward, const cv::Scalar& c) {
  // A hem: fold line and a stitch line parallel to the opening, 1.5 and 2.5 cm inside it.
  cv_.line(a + 0.012f * inward, b + 0.012f * inward, shade(c, 0.8), 0.002f);
  cv_.stitch(a + 0.022f * inward, b + 0.022f * inward, c);
}

/// The colours of one garment's texture.
struct Palette {
  cv::Scalar base, accent, thread, trim;
  cv::Scalar metal{170, 180, 185};
};

/// The front and back panel images, in pattern coordinates over the outlines' bounding box.
struct Panels {
  Canvas front, back;
  cv::Size size;
};

Panels make_panels(const Shape& shape, const GarmentOptions& options) {
  Vec2 lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const Outline* o : {&shape.pattern.front, &shape.pattern.back})
    for (const auto& q : o->p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  float ppm = static_cast<float>(options.texture_px_per_m);
  const float Wm = hi.x() - lo.x(), Hm = hi.y() - lo.y();
  ppm = std::min({ppm, options.max_texture_side_px / (2 * Wm), options.max_texture_side_px / Hm});
  const cv::Size panel_size(std::max(8, static_cast<int>(std::ceil(Wm * ppm))), std::max(8, static_cast<int>(std::ceil(Hm * ppm))));
  return {Canvas{cv::Mat(panel_size, CV_8UC3), ppm, lo, hi}, Canvas{cv::Mat(panel_size, CV_8UC3), ppm, lo, hi}, panel_size};
}

/// The base colour (denim has its own), the accent, and the same fabric drawn on both panels.
Palette paint_fabric(Panels& p, GarmentAppearance& ap, core::Rng& rng) {
  Palette pal;
  pal.base = color_of_class(ap.color_class, rng);
  if (ap.pattern == PatternKind::kDenim) {
    pal.base = ap.color_class == ColorClass::kDark ? cv::Scalar(rng.uniform(40, 60), rng.uniform(25, 35), rng.uniform(15, 25))
               : ap.color_class == ColorClass::kWhite ? cv::Scalar(240, 238, 235)
                                                      : cv::Scalar(rng.uniform(120, 170), rng.uniform(70, 100), rng.uniform(30, 60));
  }
  const cv::Scalar& base = pal.base;
  pal.accent = contrast_color(base, rng);
  ap.base_bgr = {static_cast<unsigned char>(base[0]), static_cast<unsigned char>(base[1]), static_cast<unsigned char>(base[2])};
  {
    core::Rng fabric_rng = rng.split();
    core::Rng fabric_rng2 = fabric_rng;  // same fabric on both panels
    draw_fabric(p.front, ap, base, pal.accent, fabric_rng);
    draw_fabric(p.back, ap, base, pal.accent, fabric_rng2);
  }
  pal.thread = shade(base, ap.color_class == ColorClass::kDark ? 2.2 : 0.7);
  pal.trim = contrast_color(base, rng);
  return pal;
}

/// Hems at the openings of a top, sleeve hems and cuffs.
void draw_top_hems(Panels& p, const Features& ft, const Palette& pal, const core::Characteristics& ch) {
  const float top = ft.L;
  draw_hem(p.front, {-ft.W / 2, 0}, {ft.W / 2, 0}, {0, 1}, pal.thread);
  draw_hem(p.back, {-ft.W / 2, 0}, {ft.W / 2, 0}, {0, 1}, pal.thread);
  if (ft.sl <= 0) return;
  const Vec2 S(ft.W / 2, top - 0.03f), d(std::cos(ft.theta), -std::sin(ft.theta)), nrm(-std::sin(ft.theta), -std::cos(ft.theta));
  const Vec2 E1 = S + ft.sl * d, E2 = E1 + ft.we * nrm;
  for (Canvas* c : {&p.front, &p.back})
    for (float sx : {1.f, -1.f}) {
      const Vec2 a(sx * E1.x(), E1.y()), b(sx * E2.x(), E2.y());
      draw_hem(*c, a, b, Vec2(-sx * d.x(), -d.y()), pal.thread);
      if (core::has(ch, C::kWristHem)) {  // cuff band
        const Vec2 in(-sx * d.x(), -d.y());
        c->line(a + 0.05f * in, b + 0.05f * in, shade(pal.base, 0.75), 0.004f);
      }
    }
}

/// Neck: binding around the neckline (round or V), collar flaps for collared tops.
void draw_top_neck(Panels& p, const Design& d, Category category, const Palette& pal) {
  const Features& ft = d.ft;
  const float top = ft.L;
  const auto& fo = d.shape.pattern.front.p;
  std::vector<Vec2> neck_pts;
  for (std::size_t q = 0; q < fo.size(); ++q)
    if (d.shape.pattern.front.open[q] && fo[q].y() > top - ft.nd - 1e-4f && fo[q].y() <= top + 1e-4f &&
        std::abs(fo[q].x()) <= ft.nw / 2 + 1e-4f)
      neck_pts.push_back(fo[q]);
  std::sort(neck_pts.begin(), neck_pts.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x(); });
  if (neck_pts.size() >= 2 && !d.collar) {
    std::vector<cv::Point> pl = p.front.poly(neck_pts);
    cv::polylines(p.front.img, pl, false, shade(pal.base, 0.7), p.front.len(0.012f), cv::LINE_AA);
  }
  if (!d.collar) return;
  const cv::Scalar cc = category == Category::kJacket ? shade(pal.base, 0.8) : shade(pal.base, 1.1);
  const float cw = 0.06f;
  // Two collar points lying on the front around the neck, and the collar band on the back.
  for (float sx : {1.f, -1.f}) {
    std::vector<Vec2> flap{{sx * ft.nw / 2, top}, {sx * (ft.nw / 2 + 0.03f), top - 0.01f},
                           {sx * 0.015f, top - ft.nd - cw}, {sx * 0.004f, top - ft.nd}};
    std::vector<cv::Point> pl = p.front.poly(flap);
    cv::fillConvexPoly(p.front.img, pl, cc, cv::LINE_AA);
    cv::polylines(p.front.img, pl, true, shade(cc, 0.6), p.front.len(0.002f), cv::LINE_AA);
  }
  p.back.rect({-ft.nw / 2 - 0.02f, top - 0.005f}, {ft.nw / 2 + 0.02f, top - 0.045f}, cc);
  p.back.line({-ft.nw / 2 - 0.02f, top - 0.045f}, {ft.nw / 2 + 0.02f, top - 0.045f}, shade(cc, 0.6), 0.002f);
}

/// Buttons and a zipper down the front of a top.
void draw_top_fastenings(Panels& p, const Features& ft, Category category, const Palette& pal, const core::Characteristics& ch) {
  const float top = ft.L;
  const cv::Scalar& base = pal.base;
  if (core::has(ch, C::kTopButtons)) {
    const float y0 = top - ft.nd - 0.01f;
    const int nb = category == Category::kLongSleeveShirt ? 6 : 3;
    const float span = category == Category::kLongSleeveShirt ? ft.L - ft.nd - 0.08f : 0.14f;
    p.front.line({0.012f, y0}, {0.012f, y0 - span}, shade(base, 0.75), 0.002f);
    p.front.line({-0.012f, y0}, {-0.012f, y0 - span}, shade(base, 0.75), 0.002f);
    for (int b = 0; b < nb; ++b) {
      const Vec2 q(0, y0 - 0.02f - span * b / std::max(1, nb));
      cv::circle(p.front.img, p.front.px(q), p.front.len(0.0065f), shade(base, 0.55), -1, cv::LINE_AA);
      cv::circle(p.front.img, p.front.px(q), p.front.len(0.0065f), shade(base, 0.35), p.front.len(0.0012f), cv::LINE_AA);
    }
  }
  if (core::has(ch, C::kFrontZipper)) {
    const float y0 = top - ft.nd, y1 = category == Category::kDress ? y0 - 0.3f : 0.01f;
    p.front.line({0, y0}, {0, y1}, shade(base, 0.5), 0.01f);
    for (float y = y0; y > y1; y -= 0.004f) p.front.line({-0.004f, y}, {0.004f, y}, pal.metal, 0.0015f);
    p.front.rect({-0.008f, y0 - 0.005f}, {0.008f, y0 - 0.03f}, pal.metal);  // slider
  }
}

/// Pockets and the ribbed waist band of a top.
void draw_top_pockets(Panels& p, const Features& ft, Category category, const Palette& pal, const core::Characteristics& ch) {
  const float top = ft.L;
  const cv::Scalar& base = pal.base;
  if (core::has(ch, C::kFrontPockets)) {
    if (category == Category::kJacket) {
      for (float sx : {1.f, -1.f}) p.front.rect({sx * 0.05f, top - 0.16f}, {sx * 0.17f, top - 0.28f}, shade(base, 0.85));
    } else {
      const Vec2 a(ft.W * 0.12f, top - ft.nd - 0.05f), b(ft.W * 0.34f, top - ft.nd - 0.19f);
      p.front.rect(a, b, shade(base, 0.9));
      p.front.rect(a, b, pal.thread, p.front.len(0.002f));
      p.front.line({a.x(), a.y() - 0.015f}, {b.x(), a.y() - 0.015f}, pal.thread, 0.0015f);
    }
  }
  if (core::has(ch, C::kSidePockets)) {
    for (float sx : {1.f, -1.f}) {
      const Vec2 a(sx * (ft.W / 2 - 0.05f), 0.24f), b(sx * (ft.W / 2 - 0.1f), 0.1f);
      p.front.line(a, b, shade(base, 0.5), 0.006f);
    }
  }
  if (core::has(ch, C::kElasticBand)) {  // ribbed waist band of a jacket
    p.front.rect({-ft.W / 2, 0}, {ft.W / 2, 0.05f}, shade(base, 0.8));
    p.back.rect({-ft.W / 2, 0}, {ft.W / 2, 0.05f}, shade(base, 0.8));
    for (float x = -ft.W / 2; x < ft.W / 2; x += 0.008f) {
      p.front.line({x, 0}, {x, 0.05f}, shade(base, 0.65), 0.0015f);
      p.back.line({x, 0}, {x, 0.05f}, shade(base, 0.65), 0.0015f);
    }
  }
}

/// Waist band, elastic and drawstring, leg hems, inseam and belt loops of pants, shorts and boxers.
void draw_bottom_band_and_hems(Panels& p, const Features& ft, const Palette& pal, const core::Characteristics& ch) {
  const float L = ft.L;
  const float gap = std::max(0.01f, ft.hw / 2 + 0.02f - ft.hwl);
  for (Canvas* c : {&p.front, &p.back}) {
    c->rect({-ft.ww / 2 - 0.01f, L}, {ft.ww / 2 + 0.01f, L - 0.04f}, shade(pal.base, 0.9));
    c->stitch({-ft.ww / 2, L - 0.04f}, {ft.ww / 2, L - 0.04f}, pal.thread);
  }
  if (core::has(ch, C::kElasticBand)) {
    for (Canvas* c : {&p.front, &p.back})
      for (float x = -ft.ww / 2; x < ft.ww / 2; x += 0.007f) c->line({x, L}, {x, L - 0.04f}, shade(pal.base, 0.7), 0.0015f);
    // Drawstring.
    p.front.line({-0.01f, L - 0.03f}, {-0.03f, L - 0.14f}, pal.trim, 0.004f);
    p.front.line({0.01f, L - 0.03f}, {0.03f, L - 0.13f}, pal.trim, 0.004f);
  }
  for (Canvas* c : {&p.front, &p.back})
    for (float sx : {1.f, -1.f}) {
      draw_hem(*c, {sx * gap, 0}, {sx * (gap + ft.hwl), 0}, {0, 1}, pal.thread);
      if (core::has(ch, C::kInseam)) c->stitch({sx * gap + sx * 0.01f, 0.0f}, {sx * 0.012f, L - ft.c - 0.01f}, pal.thread);
    }
  if (core::has(ch, C::kBeltLoops))
    for (Canvas* c : {&p.front, &p.back})
      for (float x : {-0.42f, -0.2f, 0.2f, 0.42f})
        c->rect({x * ft.ww - 0.006f, L + 0.002f}, {x * ft.ww + 0.006f, L - 0.05f}, shade(pal.base, 0.75));
}

/// Fly, button and bracket of pants and shorts.
void draw_bottom_fastenings(Panels& p, const Features& ft, const Palette& pal, const core::Characteristics& ch) {
  const float L = ft.L;
  if (core::has(ch, C::kFrontZipper)) {
    std::vector<Vec2> fly{{0, L - 0.04f}, {0.035f, L - 0.04f}, {0.035f, L - 0.17f}, {0, L - 0.2f}};
    std::vector<cv::Point> pl = p.front.poly(fly);
    cv::polylines(p.front.img, pl, false, pal.thread, p.front.len(0.003f), cv::LINE_AA);
    p.front.line({0.004f, L - 0.04f}, {0.004f, L - 0.19f}, shade(pal.base, 0.5), 0.003f);
  }
  if (core::has(ch, C::kTopButtons)) {
    cv::circle(p.front.img, p.front.px({0, L - 0.02f}), p.front.len(0.008f), pal.metal, -1, cv::LINE_AA);
    cv::circle(p.front.img, p.front.px({0, L - 0.02f}), p.front.len(0.008f), shade(pal.metal, 0.6), p.front.len(0.0015f),
               cv::LINE_AA);
  }
  if (core::has(ch, C::kTopBrackets)) p.front.rect({-0.012f, L - 0.01f}, {0.012f, L - 0.03f}, pal.metal);
}

/// Front, back and side pockets of pants and shorts.
void draw_bottom_pockets(Panels& p, const Features& ft, const Palette& pal, const core::Characteristics& ch) {
  const float L = ft.L;
  const float gap = std::max(0.01f, ft.hw / 2 + 0.02f - ft.hwl);
  if (core::has(ch, C::kFrontPockets))
    for (float sx : {1.f, -1.f}) {
      const Vec2 a(sx * ft.ww * 0.28f, L - 0.04f), b(sx * (ft.hw / 2 - 0.005f), L - 0.15f);
      p.front.line(a, {sx * ft.ww * 0.36f, L - 0.11f}, pal.thread, 0.003f);
      p.front.line({sx * ft.ww * 0.36f, L - 0.11f}, b, pal.thread, 0.003f);
    }
  if (core::has(ch, C::kBackPockets))
    for (float sx : {1.f, -1.f}) {
      const Vec2 a(sx * ft.ww * 0.12f, L - 0.08f), b(sx * ft.ww * 0.4f, L - 0.22f);
      p.back.rect(a, b, shade(pal.base, 0.85));
      p.back.rect(a, b, pal.thread, p.back.len(0.002f));
    }
  if (core::has(ch, C::kSidePockets))
    for (float sx : {1.f, -1.f}) {
      const float y = std::max(0.08f, L - ft.c - 0.05f);
      const Vec2 a(sx * (gap + ft.hwl - 0.02f), y), b(sx * (gap + ft.hwl - 0.14f), y - 0.15f);
      p.front.rect(a, b, shade(pal.base, 0.8));
      p.front.rect(a, b, pal.thread, p.front.len(0.002f));
      p.front.line({a.x(), a.y() - 0.03f}, {b.x(), a.y() - 0.03f}, pal.thread, 0.002f);
    }
}

std::string pick_word(core::Rng& rng) { return kWords[rng.uniform_int(0, static_cast<int>(std::size(kWords)) - 1)]; }

/// Pants, shorts and boxers: band, hems, fastenings, pockets, and the shorts' text.
void draw_bottom(Panels& p, const Design& d, const Palette& pal, GarmentAppearance& ap, core::Rng& rng) {
  draw_bottom_band_and_hems(p, d.ft, pal, d.ch);
  draw_bottom_fastenings(p, d.ft, pal, d.ch);
  draw_bottom_pockets(p, d.ft, pal, d.ch);
  if (!d.text) return;
  const std::string word = pick_word(rng);
  ap.graphic_text = word;
  const double fs = 0.03 * p.front.ppm / 22.0;
  cv::putText(p.front.img, word, p.front.px({-d.ft.ww * 0.3f - 0.02f, 0.06f}), cv::FONT_HERSHEY_DUPLEX, fs, pal.trim,
              std::max(1, p.front.len(0.003f)), cv::LINE_AA);
}

/// Briefs: the waistband in the trim colour with its brand text; boxers: the ribbed waistband.
void draw_underwear(Panels& p, const Design& d, bool boxers, const Palette& pal, GarmentAppearance& ap, core::Rng& rng) {
  const Features& ft = d.ft;
  if (boxers) {
    for (Canvas* c : {&p.front, &p.back})
      for (float x = -ft.ww / 2; x < ft.ww / 2; x += 0.007f) c->line({x, ft.L}, {x, ft.L - 0.04f}, shade(pal.base, 0.7), 0.0015f);
    return;
  }
  for (Canvas* c : {&p.front, &p.back}) {
    c->rect({-ft.ww / 2, ft.L}, {ft.ww / 2, ft.L - 0.035f}, pal.trim);
    for (float x = -ft.ww / 2; x < ft.ww / 2; x += 0.007f) c->line({x, ft.L}, {x, ft.L - 0.035f}, shade(pal.trim, 0.8), 0.0012f);
  }
  if (d.text) {
    const std::string word = pick_word(rng);
    ap.graphic_text = word;
    cv::putText(p.front.img, word, p.front.px({-ft.ww * 0.3f, ft.L - 0.028f}), cv::FONT_HERSHEY_SIMPLEX,
                0.02 * p.front.ppm / 22.0, pal.base, std::max(1, p.front.len(0.002f)), cv::LINE_AA);
  }
}

/// Ribbed elastic cuff at the opening, reinforced heel and toe.
void draw_socks(Panels& p, const Features& ft, const Palette& pal) {
  const float H = ft.L;
  for (Canvas* c : {&p.front, &p.back}) {
    c->rect({0, H}, {ft.W, H - 0.05f}, shade(pal.base, 0.85));
    for (float x = 0; x < ft.W; x += 0.006f) c->line({x, H}, {x, H - 0.05f}, shade(pal.base, 0.65), 0.0015f);
    cv::circle(c->img, c->px({0.0f, 0.0f}), c->len(0.05f), shade(pal.base, 0.8), -1, cv::LINE_AA);
  }
}

/// A graphic (disc, star or landscape) on the chest of a top.
void draw_top_graphic(Canvas& front, const Features& ft, Vec2 centre, const cv::Scalar& base, core::Rng& rng) {
  const float cx = centre.x(), cy = centre.y();
  const int kind = rng.uniform_int(0, 2);
  const float R = std::min(ft.W * 0.22f, 0.12f) * static_cast<float>(rng.uniform(0.6, 1.0));
  const cv::Scalar c1 = contrast_color(base, rng), c2 = contrast_color(c1, rng);
  if (kind == 0) {
    cv::circle(front.img, front.px({cx, cy}), front.len(R), c1, -1, cv::LINE_AA);
    cv::circle(front.img, front.px({cx, cy}), front.len(R * 0.55f), c2, -1, cv::LINE_AA);
  } else if (kind == 1) {
    std::vector<Vec2> star;
    for (int s = 0; s < 10; ++s) {
      const float a = static_cast<float>(M_PI) * (0.5f + s / 5.0f);
      const float rr = s % 2 ? R * 0.45f : R;
      star.push_back({cx + rr * std::cos(a), cy + rr * std::sin(a)});
    }
    std::vector<std::vector<cv::Point>> pl{front.poly(star)};
    cv::fillPoly(front.img, pl, c1, cv::LINE_AA);
  } else {
    front.rect({cx - R, cy - R * 0.7f}, {cx + R, cy + R * 0.7f}, c1);
    std::vector<Vec2> mtn{{cx - R, cy - R * 0.7f}, {cx - R * 0.2f, cy + R * 0.4f}, {cx + 0.3f * R, cy - 0.1f * R},
                          {cx + R * 0.6f, cy + R * 0.2f}, {cx + R, cy - R * 0.7f}};
    std::vector<std::vector<cv::Point>> pl{front.poly(mtn)};
    cv::fillPoly(front.img, pl, c2, cv::LINE_AA);
    cv::circle(front.img, front.px({cx + R * 0.55f, cy + R * 0.45f}), front.len(R * 0.15f), c2, -1, cv::LINE_AA);
  }
}

/// The chest print of a top: a graphic and/or a word below it.
void draw_top_print(Canvas& front, const Design& d, const cv::Scalar& base, GarmentAppearance& ap, core::Rng& rng) {
  const Features& ft = d.ft;
  const float cx = 0, cy = ft.L - ft.nd - (ft.L - ft.nd) * 0.35f;
  if (d.graphics) draw_top_graphic(front, ft, {cx, cy}, base, rng);
  if (!d.text) return;
  const std::string word = pick_word(rng);
  ap.graphic_text = word;
  const float target_w = std::min(ft.W * 0.6f, 0.3f);
  int base_line = 0;
  const cv::Size ts = cv::getTextSize(word, cv::FONT_HERSHEY_DUPLEX, 1.0, 2, &base_line);
  const double fs = target_w * front.ppm / std::max(1, ts.width);
  const float ty = d.graphics ? cy - std::min(ft.W * 0.22f, 0.12f) - 0.05f : cy;
  const cv::Point org = front.px({cx - target_w / 2, ty});
  cv::putText(front.img, word, org, cv::FONT_HERSHEY_DUPLEX, fs, contrast_color(base, rng),
              std::max(1, static_cast<int>(fs * 2)), cv::LINE_AA);
}

/// Towel border bands and an optional disc.
void draw_towel(Canvas& front, const Design& d, const Palette& pal) {
  const float W = d.ft.W, H = d.ft.L;
  front.rect({-W / 2 + 0.03f, -H / 2 + 0.05f}, {W / 2 - 0.03f, -H / 2 + 0.08f}, pal.trim);
  front.rect({-W / 2 + 0.03f, H / 2 - 0.05f}, {W / 2 - 0.03f, H / 2 - 0.08f}, pal.trim);
  if (d.graphics) cv::circle(front.img, front.px({0, 0}), front.len(std::min(W, H) * 0.2f), pal.trim, -1, cv::LINE_AA);
}

/// Draws every characteristic of the design onto the panels, in the order that keeps the random stream.
void draw_details(Panels& p, const Design& d, Category category, const Palette& pal, GarmentAppearance& ap, core::Rng& rng) {
  const bool is_top = category == Category::kShortSleeveShirt || category == Category::kLongSleeveShirt ||
                      category == Category::kJacket || category == Category::kDress;
  const bool boxers = category == Category::kUnderwear && d.shape.sizes.at("boxers") > 0;
  const bool is_bottom = category == Category::kPants || category == Category::kShorts || boxers;
  if (is_top) {
    draw_top_hems(p, d.ft, pal, d.ch);
    draw_top_neck(p, d, category, pal);
    draw_top_fastenings(p, d.ft, category, pal, d.ch);
    draw_top_pockets(p, d.ft, category, pal, d.ch);
  }
  if (is_bottom) draw_bottom(p, d, pal, ap, rng);
  if (category == Category::kUnderwear) draw_underwear(p, d, boxers, pal, ap, rng);
  if (category == Category::kSocks) draw_socks(p, d.ft, pal);
  if (is_top && (d.graphics || d.text)) draw_top_print(p.front, d, pal.base, ap, rng);
  if (category == Category::kCloth) draw_towel(p.front, d, pal);
}

/// The texture (front panel left, back panel mirrored right) and each particle's UV in it, v down.
void assign_texture(Garment& g, const Panels& p) {
  cv::Mat back_flipped;
  cv::flip(p.back.img, back_flipped, 1);  // back UVs are mirrored (the back seen from behind)
  cv::hconcat(p.front.img, back_flipped, g.texture);
  const Vec2 lo = p.front.lo, hi = p.front.hi;
  const float ppm = p.front.ppm;
  g.uvs.resize(g.pattern_xy.size());
  const Vec2 centre = 0.5f * (lo + hi);
  for (std::size_t q = 0; q < g.pattern_xy.size(); ++q) {
    const Vec2 pt = g.pattern_xy[q] + centre;
    const float u_local = (pt.x() - lo.x()) * ppm / p.size.width;
    const float v = (hi.y() - pt.y()) * ppm / p.size.height;
    const float u = g.panel[q] == Panel::kFront ? 0.5f * u_local : 0.5f + 0.5f * (1.f - u_local);
    g.uvs[q] = Vec2(std::clamp(u, 0.f, 1.f), std::clamp(v, 0.f, 1.f));
  }
}

}  // namespace

Garment make_garment(Category category, std::uint64_t seed, const GarmentOptions& options) {
  if (auto err = options.validate()) throw Error("make_garment", "invalid GarmentOptions: " + *err);
  core::Rng rng(seed);
  Garment g;
  g.category = category;
  g.seed = seed;
  g.rest_spacing_m = options.rest_spacing_m;
  Sampler S{rng, static_cast<float>(options.size_scale)};
  GarmentAppearance& ap = g.appearance;

  // Colour class: [Diss Table 3.2] counts dark 70, colored 94, white 38 → p = 0.35, 0.46, 0.19.
  const double cr = rng.uniform();
  ap.color_class = cr < 0.35 ? ColorClass::kDark : (cr < 0.81 ? ColorClass::kColored : ColorClass::kWhite);
  Design d = design_garment(category, S, ap);
  finish_characteristics(d, category, ap);
  g.characteristics = d.ch;
  ap.v_neck = d.v_neck;
  ap.neck_depth_m = d.ft.nd;

  const double h = options.rest_spacing_m;
  const float layer_sep = static_cast<float>(options.layer_separation_m > 0 ? options.layer_separation_m : 1.0 * h);
  build_particles(g, d.shape.pattern, static_cast<float>(h), 0.002f, layer_sep);

  Panels panels = make_panels(d.shape, options);
  const Palette pal = paint_fabric(panels, ap, rng);
  draw_details(panels, d, category, pal, ap, rng);
  assign_texture(g, panels);
  g.validate("make_garment");
  return g;
}

}  // namespace clothsense::simulation
