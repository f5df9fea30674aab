// Seeded scenes on the cloth world (drop, flat, fold over edge, fold in half, place, pile, hang, hold) and pull.

#include "clothsense/simulation/scenes.hpp"

#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::simulation {

std::optional<std::string> SceneOptions::validate() const {
  if (auto e = cloth.validate()) return "cloth: " + *e;
  if (!(drop_height_m >= 0 && drop_height_m < 3)) return "drop_height_m must be in [0, 3) m";
  if (!(place_speed_m_s > 0)) return "place_speed_m_s must be > 0";
  if (!(grasp_radius_m > 0)) return "grasp_radius_m must be > 0";
  if (!(basket_radius_m > 0 && basket_radius_m < 3)) return "basket_radius_m must be in (0, 3) m";
  if (!(basket_height_m > 0 && basket_height_m < 3)) return "basket_height_m must be in (0, 3) m";
  if (!(settle.max_time_s > 0)) return "settle.max_time_s must be > 0";
  if (!(hang_settle_damping_per_s < 1e3)) return "hang_settle_damping_per_s must be < 1000 /s";
  return std::nullopt;
}

const std::vector<std::string>& scene_names() {
  static const std::vector<std::string> names{"drop", "flat", "fold", "fold_half", "place", "pile", "hang", "hold"};
  return names;
}

std::array<Eigen::Vector3d, 2> HandPose::segment() const {
  const Eigen::Vector3d o = T_world_hand.translation();
  return {o, o + length_m * T_world_hand.linear().col(0)};
}

namespace {

void check(const SceneOptions& o, const char* where) {
  if (auto e = o.validate()) throw Error(where, "invalid SceneOptions: " + *e);
}

Eigen::Isometry3d rot_z_at(double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = t;
  return T;
}

float lowest_z(const ClothWorld& w, int gi) {
  float m = std::numeric_limits<float>::infinity();
  for (const auto& p : w.garment_positions(gi)) m = std::min(m, p.z());
  return m;
}

float highest_z_all(const ClothWorld& w) {
  float m = 0;
  for (int gi = 0; gi < w.garment_count(); ++gi)
    for (const auto& p : w.garment_positions(gi)) m = std::max(m, p.z());
  return m;
}

/// Adds `g` lying flat (rotated by a random angle) high above `xy`, grasps a random particle and
/// lets it hang still for `hang_s`. Returns the grasp; `particle` receives the held particle.
GraspId hang_from_random_particle(ClothWorld& w, const Garment& g, const Eigen::Vector2d& xy, double z, core::Rng& rng,
                                  double hang_s, int* particle, double grasp_radius) {
  const int p = rng.uniform_int(0, static_cast<int>(g.particle_count()) - 1);
  const double yaw = rng.uniform(0, 2 * M_PI);
  // Place so that particle p is at (xy, z).
  Eigen::Isometry3d T = rot_z_at(yaw, Eigen::Vector3d::Zero());
  const Eigen::Vector3d rp = T * g.rest_positions[static_cast<std::size_t>(p)].cast<double>();
  T.translation() = Eigen::Vector3d(xy.x(), xy.y(), z) - rp;
  const int gi = w.add_garment(g, T);
  (void)grasp_radius;
  // Hold the chosen particle (and its seam partner, which a real gripper pinches with it).
  std::vector<int> held{p};
  for (const auto& [a, b] : g.seams) {
    if (a == p) held.push_back(b);
    if (b == p) held.push_back(a);
  }
  const GraspId id = w.grasp_particles(gi, held, Eigen::Vector3d(xy.x(), xy.y(), z));
  w.simulate(hang_s);
  if (particle) *particle = p;
  return id;
}

}  // namespace

Scene drop_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "drop_scene");
  core::Rng rng(seed);
  Scene s{"drop", ClothWorld(o.cloth, o.table), {}, 0, true};
  const Eigen::Vector2d xy(rng.uniform(-0.08, 0.08), rng.uniform(-0.06, 0.06));
  const double size = std::max(garment.width_m, garment.height_m);
  int p = -1;
  // [Diss §3.3.2.2] "dropped on the table in a crumpled position from ... random grasp points".
  const GraspId id = hang_from_random_particle(s.world, garment, xy, o.drop_height_m + size + 0.1, rng, 1.0, &p,
                                               o.grasp_radius_m);
  // Lower (or raise) so the lowest point is drop_height_m above the table, then let go.
  const double lz = lowest_z(s.world, 0);
  const Eigen::Vector3d at = s.world.grasp_pose(id).translation();
  s.world.move_grasp(id, at + Eigen::Vector3d(0, 0, o.drop_height_m - lz), 0.5);
  core::report(o.progress, "drop: released", 1, 2);
  s.world.release(id);
  const SettleResult r = s.world.settle(o.settle);
  core::report(o.progress, "drop: settled", 2, 2);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"grasp_particle", p}, {"drop_height_m", o.drop_height_m}, {"x_m", xy.x()}, {"y_m", xy.y()}};
  return s;
}

double share_on_table(const ClothWorld& world, int g) {
  const std::vector<Eigen::Vector3f> x = world.garment_positions(g);
  long on = 0;
  for (const Eigen::Vector3f& q : x) on += world.table().contains_xy(q.x(), q.y()) && q.z() > -0.05f;
  return x.empty() ? 0.0 : static_cast<double>(on) / static_cast<double>(x.size());
}

Scene drop_onto_table_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  Scene scene = drop_scene(garment, seed, o);
  for (int attempt = 1; attempt < 8 && share_on_table(scene.world, 0) < 0.5; ++attempt) {
    scene = drop_scene(garment, core::derive_seed(seed, 1000 + static_cast<std::uint64_t>(attempt)), o);
    scene.parameters["drop_attempt"] = attempt;
  }
  return scene;
}

namespace {

/// A seeded placement of a garment laid on the table, near its middle: a turn about the vertical within ±0.4 rad
/// and a shift within 5 cm either way (the first draws of every such scene's random stream).
struct TablePlacement {
  double yaw;
  Eigen::Vector3d t;
};
TablePlacement table_placement(core::Rng& rng) {
  const double yaw = rng.uniform(-0.4, 0.4);
  const Eigen::Vector3d t(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0);
  return {yaw, t};
}

}  // namespace

Scene flat_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "flat_scene");
  core::Rng rng(seed);
  Scene s{"flat", ClothWorld(o.cloth, o.table), {}, 0, true};
  const auto [yaw, t] = table_placement(rng);
  s.world.add_garment(garment, rot_z_at(yaw, t));
  const SettleResult r = s.world.settle(o.settle);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"yaw_rad", yaw}, {"x_m", t.x()}, {"y_m", t.y()}};
  return s;
}

Scene fold_over_edge_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "fold_over_edge_scene");
  core::Rng rng(seed);
  Scene s{"fold_over_edge", ClothWorld(o.cloth, o.table), {}, 0, true};
  const Table& tb = o.table;
  // [Diss §4.4.3] "sliding the article across the corner of the table and allowing it to fold on
  // top of itself": the garment lies flat with a seeded fraction beyond the (x_max, y_max) corner,
  // the overhang falls, then the gripper takes the hanging far edge, lifts it over the corner and
  // lays it back on the part that stayed on the table.
  const double yaw = rng.uniform(-0.3, 0.3) + M_PI / 4;   // diagonal toward the corner
  const double frac = rng.uniform(0.3, 0.45);
  const double half = 0.5 * std::max(garment.width_m, garment.height_m);
  const Eigen::Vector2d corner(tb.x_max, tb.y_max), diag(-std::sqrt(0.5), -std::sqrt(0.5));
  const Eigen::Vector2d centre = corner + diag * (half * (1 - 2 * frac));
  s.world.add_garment(garment, rot_z_at(yaw, Eigen::Vector3d(centre.x(), centre.y(), 0)));
  s.world.simulate(0.6);
  // Farthest particle from the table along the diagonal = the hanging edge.
  const auto pos = s.world.garment_positions(0);
  int far = 0;
  double best = -1e9;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const double d = -(diag.x() * pos[k].x() + diag.y() * pos[k].y()) - pos[k].z();
    if (d > best) {
      best = d;
      far = static_cast<int>(k);
    }
  }
  std::vector<int> held{far};
  for (const auto& [a, b] : garment.seams) {
    if (a == far) held.push_back(b);
    if (b == far) held.push_back(a);
  }
  const Eigen::Vector3d p0 = pos[static_cast<std::size_t>(far)].cast<double>();
  const GraspId id = s.world.grasp_particles(0, held, p0);
  const double over = 0.1 + 0.5 * frac;
  s.world.move_grasp(id, Eigen::Vector3d(corner.x() + 0.05 * diag.x(), corner.y() + 0.05 * diag.y(), 0.12), 0.4);
  const Eigen::Vector2d back = corner + diag * (2 * half * frac + over);
  s.world.move_grasp(id, Eigen::Vector3d(back.x(), back.y(), 0.06), 0.3);
  s.world.release(id);
  const SettleResult r = s.world.settle(o.settle);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"yaw_rad", yaw}, {"overhang_fraction", frac}, {"grasp_particle", far}};
  return s;
}

namespace {
/// The pattern x of the particle column nearest x = 0: fold_half_scene's fold line.
float fold_column_x(const Garment& garment) {
  float best = std::numeric_limits<float>::infinity();
  for (const auto& q : garment.pattern_xy)
    if (std::abs(q.x()) < std::abs(best)) best = q.x();
  return best;
}
}  // namespace

Scene fold_half_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "fold_half_scene");
  core::Rng rng(seed);
  Scene s{"fold_half", ClothWorld(o.cloth, o.table), {}, 0, true};
  const auto [yaw, t] = table_placement(rng);
  const Eigen::Isometry3f T = rot_z_at(yaw, t).cast<float>();
  // Folded in the garment's frame: the part of the pattern left of the fold line (the particle column nearest the
  // pattern's x = 0) as laid flat; the part right of it turned over the line through a half-circle crease of 3 cm
  // radius and laid back over the other part, flat, 6 cm above it; it falls onto it and settles. A tighter crease
  // would start far from rest: the skip-one bending constraints across it would be compressed from two spacings to
  // the layers' gap, and launch the crease. Two-layer garments keep their layers in order: the flap's front panel
  // (turned over) lies under its back panel.
  constexpr float kCreaseRadiusM = 0.03f;
  const float x0 = fold_column_x(garment);
  float z_low = std::numeric_limits<float>::infinity(), stack = 0;
  for (const auto& q : garment.rest_positions) z_low = std::min(z_low, q.z());
  for (const auto& q : garment.rest_positions) stack = std::max(stack, q.z() - z_low);
  std::vector<Eigen::Vector3f> x(garment.particle_count());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Eigen::Vector3f& q = garment.rest_positions[k];
    const float d = garment.pattern_xy[k].x() - x0, above = q.z() - z_low;
    const float z_top = z_low + 2 * stack + 2 * kCreaseRadiusM - above, r = 0.5f * (z_top - q.z());
    const float arc = static_cast<float>(M_PI) * r;
    Eigen::Vector3f local = q;
    if (d > 0 && d <= arc) {
      const float th = d / r;
      local.x() = x0 + r * std::sin(th);
      local.z() = q.z() + r - r * std::cos(th);
    } else if (d > arc) {
      local.x() = x0 - (d - arc);
      local.z() = z_top;
    }
    x[k] = T * local;
  }
  s.world.add_garment(garment, x);
  const SettleResult r_settle = s.world.settle(o.settle);
  s.settled = r_settle.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"yaw_rad", yaw}, {"x_m", t.x()}, {"y_m", t.y()}, {"fold_pattern_x_m", x0}};
  return s;
}

namespace {

/// `x` folded over the table line through `a` with unit normal `n`: the particles on n's side (signed distance
/// d > 0) turned over the line through a half-circle crease of `radius_m` and laid on top of the stack, as
/// fold_half_scene folds (each layer on its own radius, so every layer keeps its length and the turned-over layers
/// lie in reverse order).
std::vector<Eigen::Vector3f> fold_over_line(const std::vector<Eigen::Vector3f>& x, const Eigen::Vector2f& a,
                                            const Eigen::Vector2f& n, float radius_m) {
  float z_low = std::numeric_limits<float>::infinity(), stack = 0;
  for (const auto& q : x) z_low = std::min(z_low, q.z());
  for (const auto& q : x) stack = std::max(stack, q.z() - z_low);
  std::vector<Eigen::Vector3f> out(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Eigen::Vector3f& q = x[k];
    const Eigen::Vector2f xy = q.head<2>();
    const float d = (xy - a).dot(n), above = q.z() - z_low;
    const float z_top = z_low + 2 * stack + 2 * radius_m - above, r = 0.5f * (z_top - q.z());
    const float arc = static_cast<float>(M_PI) * r;
    Eigen::Vector3f p = q;
    if (d > 0 && d <= arc) {
      const float th = d / r;
      p.head<2>() = xy - d * n + r * std::sin(th) * n;
      p.z() = q.z() + r - r * std::cos(th);
    } else if (d > arc) {
      p.head<2>() = xy - d * n - (d - arc) * n;
      p.z() = z_top;
    }
    out[k] = p;
  }
  return out;
}

Eigen::Vector2f centroid_xy(const std::vector<Eigen::Vector3f>& x) {
  Eigen::Vector2f c = Eigen::Vector2f::Zero();
  for (const auto& q : x) c += q.head<2>();
  return x.empty() ? c : Eigen::Vector2f(c / static_cast<float>(x.size()));
}

}  // namespace

Scene fold_twice_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "fold_twice_scene");
  core::Rng rng(seed);
  Scene s{"fold_twice", ClothWorld(o.cloth, o.table), {}, 0, true};
  const auto [yaw, t] = table_placement(rng);
  const Eigen::Isometry3f T = rot_z_at(yaw, t).cast<float>();
  const float radius = static_cast<float>(std::max(0.01, garment.rest_spacing_m));
  std::vector<Eigen::Vector3f> x(garment.particle_count());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = T * garment.rest_positions[k];
  // The pattern's axes in the table frame.
  const Eigen::Vector2f ax = (T.linear() * Eigen::Vector3f::UnitX()).head<2>(), ay = (T.linear() * Eigen::Vector3f::UnitY()).head<2>();
  auto turned = [](const Eigen::Vector2f& v, double a) {
    const float c = static_cast<float>(std::cos(a)), sn = static_cast<float>(std::sin(a));
    return Eigen::Vector2f(c * v.x() - sn * v.y(), sn * v.x() + c * v.y());
  };
  // Fold 1: across the pattern's x axis (the left half over the right, or back), near the middle.
  const double off1 = rng.uniform(-0.15, 0.15) * garment.width_m, tilt1 = rng.uniform(-0.2, 0.2);
  const float side1 = rng.bernoulli(0.5) ? 1.0f : -1.0f;
  const Eigen::Vector2f n1 = side1 * turned(ax, tilt1);
  const Eigen::Vector2f a1 = centroid_xy(x) + static_cast<float>(off1) * n1;
  s.world.add_garment(garment, fold_over_line(x, a1, n1, radius));
  s.settled = s.world.settle(o.settle).settled;
  // Fold 2: across the first (the pattern's y axis), through the folded cloth's centroid.
  const double off2 = rng.uniform(-0.15, 0.15) * garment.height_m, tilt2 = rng.uniform(-0.2, 0.2);
  const float side2 = rng.bernoulli(0.5) ? 1.0f : -1.0f;
  const Eigen::Vector2f n2 = side2 * turned(ay, tilt2);
  const std::vector<Eigen::Vector3f> x1 = s.world.garment_positions(0);
  const Eigen::Vector2f a2 = centroid_xy(x1) + static_cast<float>(off2) * n2;
  s.world.set_garment_positions(0, fold_over_line(x1, a2, n2, radius));
  s.settled = s.world.settle(o.settle).settled && s.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"yaw_rad", yaw},       {"x_m", t.x()},          {"y_m", t.y()},
                  {"fold1_offset_m", off1}, {"fold1_tilt_rad", tilt1}, {"fold2_offset_m", off2},
                  {"fold2_tilt_rad", tilt2}, {"crease_radius_m", radius}};
  return s;
}

Scene crumple_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "crumple_scene");
  core::Rng rng(seed);
  Scene s{"crumple", ClothWorld(o.cloth, o.table), {}, 0, true};
  const auto [yaw, t] = table_placement(rng);
  s.world.add_garment(garment, rot_z_at(yaw, t));
  s.world.settle(o.settle);
  // Four random particles (and their seam partners) are taken one by one to one point above the cloth's middle, as
  // a hand gathers cloth, and let go together: the bunch falls and settles.
  constexpr int kGathered = 4;
  const std::vector<Eigen::Vector3f> x = s.world.garment_positions(0);
  const Eigen::Vector2f c = centroid_xy(x);
  // The gathering point is high enough for the bunch to hang clear of the table (a tent let go falls back flat).
  const double size = std::max(garment.width_m, garment.height_m);
  const Eigen::Vector3d gather(c.x() + rng.uniform(-0.03, 0.03), c.y() + rng.uniform(-0.03, 0.03),
                               0.6 * size + rng.uniform(0.05, 0.15));
  std::vector<GraspId> ids;
  std::vector<int> all_held;
  for (int m = 0; m < kGathered; ++m) {
    const int p = rng.uniform_int(0, static_cast<int>(x.size()) - 1);
    std::vector<int> held{p};
    for (const auto& [a, b] : garment.seams) {
      if (a == p) held.push_back(b);
      if (b == p) held.push_back(a);
    }
    const Eigen::Vector3f at = s.world.garment_positions(0)[static_cast<std::size_t>(p)];
    all_held.insert(all_held.end(), held.begin(), held.end());
    ids.push_back(s.world.grasp_particles(0, held, at.cast<double>()));
    s.world.move_grasp(ids.back(), Eigen::Vector3d(at.x(), at.y(), gather.z()), 0.4);
    s.world.move_grasp(ids.back(), gather + Eigen::Vector3d(0.01 * m, 0, 0), 0.4);
    s.parameters["particle" + std::to_string(m)] = p;
  }
  s.world.simulate(0.5);
  // The bunch, now held as one, is lowered onto the table and let go there (let go high, a coarse cloth falls open).
  for (GraspId id : ids) s.world.release(id);
  std::sort(all_held.begin(), all_held.end());
  all_held.erase(std::unique(all_held.begin(), all_held.end()), all_held.end());
  const GraspId bunch = s.world.grasp_particles(0, all_held, gather);
  s.world.move_grasp(bunch, Eigen::Vector3d(gather.x(), gather.y(), 0.03), o.place_speed_m_s * 4);
  s.world.release(bunch);
  s.settled = s.world.settle(o.settle).settled;
  s.simulated_s = s.world.time_s();
  s.parameters["yaw_rad"] = yaw;
  s.parameters["x_m"] = t.x();
  s.parameters["y_m"] = t.y();
  s.parameters["gather_height_m"] = gather.z();
  return s;
}

LayerGap fold_layer_gap(const ClothWorld& world, int gi, double crease_margin_m) {
  const Garment& g = world.garment(gi);
  const std::vector<Eigen::Vector3f> x = world.garment_positions(gi);
  const float h = static_cast<float>(g.rest_spacing_m);
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& q : g.pattern_xy) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const float x0 = fold_column_x(g);
  std::vector<std::array<int, 3>> lower;  // the faces left of the fold column
  for (const auto& f : g.faces)
    if (g.pattern_xy[static_cast<std::size_t>(f[0])].x() < x0 && g.pattern_xy[static_cast<std::size_t>(f[1])].x() < x0 &&
        g.pattern_xy[static_cast<std::size_t>(f[2])].x() < x0)
      lower.push_back(f);
  std::vector<double> gaps;
  for (std::size_t k = 0; k < g.particle_count(); ++k) {
    const Eigen::Vector2f q = g.pattern_xy[k];
    if (q.x() < x0 + static_cast<float>(crease_margin_m) || q.x() > hi.x() - h || q.y() < lo.y() + h || q.y() > hi.y() - h) continue;
    const Eigen::Vector3f& p = x[k];
    // The highest surface point of the lower half under p (a crumpled lower half may lie under it twice); a
    // particle that went through the lower half reads a negative gap.
    double best = -1e9;
    for (const auto& f : lower) {
      const Eigen::Vector3f &a = x[static_cast<std::size_t>(f[0])], &b = x[static_cast<std::size_t>(f[1])],
                            &c = x[static_cast<std::size_t>(f[2])];
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (std::abs(det) < 1e-12) continue;
      const double l1 = ((p.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (p.y() - a.y())) / det;
      const double l2 = ((b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y())) / det;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      const double z = a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z());
      best = std::max(best, z);
    }
    if (best > -1e9) gaps.push_back(p.z() - best);
  }
  LayerGap out;
  out.samples = static_cast<int>(gaps.size());
  if (gaps.empty()) return out;
  std::sort(gaps.begin(), gaps.end());
  auto at = [&](double f) { return gaps[std::min(gaps.size() - 1, static_cast<std::size_t>(f * static_cast<double>(gaps.size() - 1) + 0.5))]; };
  out.median_m = at(0.5);
  out.p95_m = at(0.95);
  out.min_m = gaps.front();
  return out;
}

Scene place_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o) {
  check(o, "place_scene");
  core::Rng rng(seed);
  Scene s{"place", ClothWorld(o.cloth, o.table), {}, 0, true};
  const Eigen::Vector2d xy(rng.uniform(-0.08, 0.08), rng.uniform(-0.06, 0.06));
  const double size = std::max(garment.width_m, garment.height_m);
  int p = -1;
  const GraspId id = hang_from_random_particle(s.world, garment, xy, o.drop_height_m + size + 0.1, rng, 1.0, &p,
                                               o.grasp_radius_m);
  // [Diss §4.4.3] "slowly placed on the table from the same position as the dropped cloth":
  // lowered at place_speed_m_s until the gripper is just above the table, then released.
  const Eigen::Vector3d at = s.world.grasp_pose(id).translation();
  const double lz = lowest_z(s.world, 0);
  s.world.move_grasp(id, at + Eigen::Vector3d(0, 0, o.drop_height_m - lz), 0.5);
  const Eigen::Vector3d down(at.x() + rng.uniform(-0.05, 0.05), at.y() + rng.uniform(-0.05, 0.05), 0.02);
  s.world.move_grasp(id, down, o.place_speed_m_s);
  s.world.release(id);
  const SettleResult r = s.world.settle(o.settle);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"grasp_particle", p}, {"place_speed_m_s", o.place_speed_m_s}};
  return s;
}

namespace {

/// Hung from one random particle above `xy` and let fall from `drop_height_m` above the pile's top.
int drop_onto(ClothWorld& w, const Garment& g, const Eigen::Vector2d& xy, double top, double drop_height_m,
              core::Rng& rng, const SceneOptions& o) {
  const double size = std::max(g.width_m, g.height_m);
  int p = -1;
  const GraspId id = hang_from_random_particle(w, g, xy, top + drop_height_m + size + 0.1, rng, 0.6, &p,
                                               o.grasp_radius_m);
  const int gi = w.garment_count() - 1;
  const Eigen::Vector3d at = w.grasp_pose(id).translation();
  w.move_grasp(id, at + Eigen::Vector3d(0, 0, top + drop_height_m - lowest_z(w, gi)), 0.8);
  w.release(id);
  return p;
}

}  // namespace

/// How far above the heap in the basket each garment's lowest point is let go [m].
constexpr double kBasketDropM = 0.1;

Scene pile_scene(const std::vector<Garment>& garments, std::uint64_t seed, const SceneOptions& o) {
  check(o, "pile_scene");
  if (garments.empty()) throw Error("pile_scene", "no garments");
  core::Rng rng(seed);
  Scene s{"pile", ClothWorld(o.cloth, o.table), {}, 0, true};
  SettleOptions between = o.settle;
  between.max_time_s = std::min(1.0, o.settle.max_time_s);
  const bool heap = o.pile_style == PileStyle::kHeap;
  // A heap is emptied from a basket standing on one spot; a spread pile's garments fall anywhere within
  // 7 cm × 5 cm of the table's centre.
  if (heap) {
    Basket basket;
    basket.x_m = rng.uniform(-0.05, 0.05);
    basket.y_m = rng.uniform(-0.04, 0.04);
    basket.radius_m = o.basket_radius_m;
    basket.height_m = o.basket_height_m;
    s.world.set_basket(basket);
  }
  for (std::size_t k = 0; k < garments.size(); ++k) {
    const double top = highest_z_all(s.world);
    int p = -1;
    if (heap) {
      const Basket& b = *s.world.basket();
      const Eigen::Vector2d xy(b.x_m + rng.uniform(-0.02, 0.02), b.y_m + rng.uniform(-0.02, 0.02));
      p = drop_onto(s.world, garments[k], xy, top, kBasketDropM, rng, o);
    } else {
      const Eigen::Vector2d xy(rng.uniform(-0.07, 0.07), rng.uniform(-0.05, 0.05));
      p = drop_onto(s.world, garments[k], xy, top, o.drop_height_m, rng, o);
    }
    s.world.settle(k + 1 == garments.size() ? o.settle : between);
    s.parameters["grasp_particle_" + std::to_string(k)] = p;
    core::report(o.progress, "pile: garment dropped", k + 1, garments.size());
  }
  if (heap) {  // the basket is lifted off and the heap inside it slumps onto the table
    s.world.set_basket(std::nullopt);
    s.world.settle(o.settle);
  }
  s.simulated_s = s.world.time_s();
  s.settled = s.world.kinetic_energy_per_particle() < o.settle.kinetic_energy_per_particle_j;
  s.parameters["count"] = static_cast<double>(garments.size());
  s.parameters["heaped"] = heap ? 1 : 0;
  return s;
}

namespace {

/// Marks in `cells` (nx × ny, origin x0/y0, side `cell`) every cell whose centre lies under a triangle of the mesh
/// seen from above.
void mark_footprint(const std::vector<Eigen::Vector3f>& v, const std::vector<std::array<int, 3>>& faces, double x0,
                    double y0, double cell, int nx, int ny, std::vector<std::uint8_t>& cells) {
  auto cross = [](double ux, double uy, double vx, double vy) { return ux * vy - uy * vx; };
  for (const auto& f : faces) {
    const Eigen::Vector3f &a = v[static_cast<std::size_t>(f[0])], &b = v[static_cast<std::size_t>(f[1])],
                          &c = v[static_cast<std::size_t>(f[2])];
    const double lo_x = std::min({a.x(), b.x(), c.x()}), hi_x = std::max({a.x(), b.x(), c.x()});
    const double lo_y = std::min({a.y(), b.y(), c.y()}), hi_y = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, static_cast<int>(std::ceil((lo_x - x0) / cell - 0.5)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::floor((hi_x - x0) / cell - 0.5)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((lo_y - y0) / cell - 0.5)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::floor((hi_y - y0) / cell - 0.5)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double px = x0 + (i + 0.5) * cell, py = y0 + (j + 0.5) * cell;
        const double d1 = cross(b.x() - a.x(), b.y() - a.y(), px - a.x(), py - a.y());
        const double d2 = cross(c.x() - b.x(), c.y() - b.y(), px - b.x(), py - b.y());
        const double d3 = cross(a.x() - c.x(), a.y() - c.y(), px - c.x(), py - c.y());
        const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
        if (!(neg && pos)) cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)] = 1;
      }
  }
}

/// A grid of `cell`-sided cells over the xy extent of `v`.
struct CellGrid {
  double x0 = 0, y0 = 0, cell = 0;
  int nx = 0, ny = 0;
  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};
CellGrid grid_around(const std::vector<Eigen::Vector3f>& v, double cell) {
  double x1 = -1e9, y1 = -1e9;
  CellGrid g{1e9, 1e9, cell, 0, 0};
  for (const auto& p : v) g.x0 = std::min(g.x0, double(p.x())), g.y0 = std::min(g.y0, double(p.y())),
                          x1 = std::max(x1, double(p.x())), y1 = std::max(y1, double(p.y()));
  g.nx = static_cast<int>(std::ceil((x1 - g.x0) / cell)) + 1;
  g.ny = static_cast<int>(std::ceil((y1 - g.y0) / cell)) + 1;
  return g;
}

/// The cells of `grid` under the mesh (v, faces) seen from above (1 = under it).
std::vector<std::uint8_t> footprint(const std::vector<Eigen::Vector3f>& v, const std::vector<std::array<int, 3>>& faces,
                                    const CellGrid& grid) {
  std::vector<std::uint8_t> cells(grid.size(), 0);
  mark_footprint(v, faces, grid.x0, grid.y0, grid.cell, grid.nx, grid.ny, cells);
  return cells;
}

}  // namespace

PileFootprint pile_footprint(const ClothWorld& world, double cell_m) {
  if (!(cell_m > 0)) throw Error("pile_footprint", "cell_m must be > 0");
  PileFootprint out;
  const double cell2 = cell_m * cell_m;
  std::vector<std::vector<Eigen::Vector3f>> x;
  std::vector<Eigen::Vector3f> all;
  for (int g = 0; g < world.garment_count(); ++g) {
    const Garment& garment = world.garment(g);
    const auto flat = footprint(garment.rest_positions, garment.faces, grid_around(garment.rest_positions, cell_m));
    out.flat_m2 += static_cast<double>(std::count(flat.begin(), flat.end(), std::uint8_t{1})) * cell2;
    x.push_back(world.garment_positions(g));
    all.insert(all.end(), x.back().begin(), x.back().end());
  }
  if (all.empty()) return out;
  const CellGrid grid = grid_around(all, cell_m);  // around every garment as it lies
  std::vector<int> count(grid.size(), 0);
  for (int g = 0; g < world.garment_count(); ++g) {
    const auto cells = footprint(x[static_cast<std::size_t>(g)], world.garment(g).faces, grid);
    for (std::size_t k = 0; k < cells.size(); ++k) count[k] += cells[k];
  }
  long covered = 0;
  for (const int c : count) {
    covered += c > 0;
    out.max_stacked = std::max(out.max_stacked, c);
  }
  out.covered_m2 = static_cast<double>(covered) * cell2;
  return out;
}

HangResult hang_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o, double hang_height_m) {
  check(o, "hang_scene");
  if (!(hang_height_m > 0)) throw Error("hang_scene", "hang_height_m must be > 0");
  core::Rng rng(seed);
  HangResult res;
  Scene s{"hang", ClothWorld(o.cloth, o.table), {}, 0, true};
  // [Diss §3.3.1] "the arm lifts and swings to the side so that the article hangs freely without
  // touching the table or ground": the gripper is beside the table, hang_height_m above its top.
  const Eigen::Vector2d xy(o.table.x_max + 0.6, 0.0);
  int p = -1;
  hang_from_random_particle(s.world, garment, xy, hang_height_m, rng, 0.5, &p, o.grasp_radius_m);
  SettleOptions settle = o.settle;
  settle.damping_per_s = o.hang_settle_damping_per_s;
  SettleResult r = s.world.settle(settle);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters = {{"grasp_particle", p}, {"hang_height_m", hang_height_m}};
  res.first = s;
  res.first.name = "hang";
  // "using the robot to rotate 90 degrees about the vertical axis between images".
  // Departure (a limit of the model): the grasp holds one particle and its seam partner, a point that
  // transmits no torque, so turning the gripper alone leaves the hanging cloth as it was (the "side
  // view" came out identical to the frontal one). A real gripper pinches a patch that turns with it:
  // turn the whole garment rigidly about the vertical axis through the gripper, then let it settle.
  // (The gripper's own turn is not simulated: it moved nothing and cost a quarter of the hang's frames.)
  {
    const Eigen::Matrix3f Rz = Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()).toRotationMatrix();
    const Eigen::Vector3f pivot(static_cast<float>(xy.x()), static_cast<float>(xy.y()), 0.f);
    std::vector<Eigen::Vector3f> pos = s.world.garment_positions(0);
    for (auto& q : pos) q = pivot + Rz * (q - pivot);
    s.world.set_garment_positions(0, pos);
  }
  r = s.world.settle(settle);
  s.settled = r.settled;
  s.simulated_s = s.world.time_s();
  s.parameters["rotation_rad"] = M_PI / 2;
  s.name = "hang_rotated";
  res.rotated = std::move(s);
  res.grasp_particle = p;
  res.grasp_point_m = Eigen::Vector3d(xy.x(), xy.y(), hang_height_m);
  return res;
}

namespace {

/// Hand orientation: capsule axis (+x of the hand) points up and outward from the grasp point.
Eigen::Matrix3d hand_rotation(const Eigen::Matrix3d& R, double side) {
  const Eigen::Vector3d x = (R * Eigen::Vector3d(0.35 * side, 0, 1)).normalized();
  Eigen::Vector3d y = R * Eigen::Vector3d(0, 1, 0);
  y = (y - y.dot(x) * x).normalized();
  Eigen::Matrix3d M;
  M.col(0) = x;
  M.col(1) = y;
  M.col(2) = x.cross(y);
  return M;
}

}  // namespace

namespace {

/// Among the front panel's particles within two rows of the top, the leftmost and the rightmost.
std::array<int, 2> top_corner_particles(const Garment& garment) {
  float ymax = -1e9f;
  for (const auto& q : garment.pattern_xy) ymax = std::max(ymax, q.y());
  int left = -1, right = -1;
  for (std::size_t k = 0; k < garment.particle_count(); ++k) {
    if (garment.panel[k] != Panel::kFront || garment.pattern_xy[k].y() < ymax - 2.5f * garment.rest_spacing_m) continue;
    if (left < 0 || garment.pattern_xy[k].x() < garment.pattern_xy[static_cast<std::size_t>(left)].x()) left = static_cast<int>(k);
    if (right < 0 || garment.pattern_xy[k].x() > garment.pattern_xy[static_cast<std::size_t>(right)].x()) right = static_cast<int>(k);
  }
  return {left, right};
}

/// A particle and its seam partners (the grasp pinches both layers).
std::vector<int> with_seam_partners(const Garment& garment, int p) {
  std::vector<int> v{p};
  for (const auto& [a, b] : garment.seams) {
    if (a == p) v.push_back(b);
    if (b == p) v.push_back(a);
  }
  return v;
}

/// The two hands of a hold scene and the motion they make, phase by phase.
class HoldMotion {
 public:
  HoldMotion(Scene& s, const Garment& garment, int gi, std::array<int, 2> corners, const HoldOptions& hold)
      : s_(s), garment_(garment), gi_(gi), corners_(corners), hold_(hold) {
    hand_ = {s.world.grasp_particles(gi, with_seam_partners(garment, corners[0]), world_pos(corners[0])),
             s.world.grasp_particles(gi, with_seam_partners(garment, corners[1]), world_pos(corners[1]))};
    rest_ = {world_pos(corners[0]), world_pos(corners[1])};
  }

  /// After the garment has settled between the hands: the centre, the direction to the camera, the motion's sign.
  void start(core::Rng& rng) {
    mid_ = 0.5 * (rest_[0] + rest_[1]);
    to_cam_ = (hold_.camera_position_m - mid_).normalized();
    sign_ = rng.bernoulli(0.5) ? 1.0 : -1.0;
    pose_ = {s_.world.grasp_pose(hand_[0]), s_.world.grasp_pose(hand_[1])};
  }

  /// Frame f of frames_per_phase of `phase`: sets both hands' poses (translate, scale, rotate in and out of plane
  /// by a sine out and back), and in "regrasp" lets hand 1 go and take its corner again.
  void move(const std::string& phase, int f, int frames_per_phase) {
    const double u = static_cast<double>(f + 1) / frames_per_phase;  // 0..1 within the phase
    const double wave = std::sin(2 * M_PI * u);                      // out and back
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    if (phase == "translate") shift = Eigen::Vector3d(sign_ * hold_.translate_m * wave, 0, 0);
    else if (phase == "scale") shift = to_cam_ * (hold_.scale_m * wave);
    else if (phase == "in_plane") R = Eigen::AngleAxisd(sign_ * hold_.in_plane_rad * wave, to_cam_).toRotationMatrix();
    else if (phase == "out_of_plane")
      R = Eigen::AngleAxisd(sign_ * hold_.out_of_plane_rad * wave, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (std::size_t h = 0; h < 2; ++h) {
      pose_[h].linear() = R;
      pose_[h].translation() = mid_ + R * (rest_[h] - mid_) + shift;
    }
    if (phase == "regrasp") regrasp(f, frames_per_phase);
    for (std::size_t h = 0; h < 2; ++h)
      if (holding_[h]) s_.world.set_grasp_pose(hand_[h], pose_[h]);
  }

  HoldKeyframe keyframe(const std::string& phase) const {
    HoldKeyframe kf;
    kf.t_s = s_.world.time_s();
    kf.phase = phase;
    kf.positions = s_.world.garment_positions(gi_);
    for (std::size_t h = 0; h < 2; ++h) {
      kf.hands[h].T_world_hand.translation() = pose_[h].translation();
      kf.hands[h].T_world_hand.linear() = hand_rotation(pose_[h].linear(), h == 0 ? -1.0 : 1.0);
      kf.hands[h].holding = holding_[h];
    }
    return kf;
  }

  double sign() const { return sign_; }

 private:
  Eigen::Vector3d world_pos(int p) const {
    return s_.world.garment_positions(gi_)[static_cast<std::size_t>(p)].cast<double>();
  }

  // [Diss §5.5.5] "momentarily held by just one arm ... regrasped": hand 1 lets go in the first eighth, waits, moves
  // to where its corner now hangs, grasps it and carries it back.
  void regrasp(int f, int frames_per_phase) {
    const std::size_t h1 = 1;
    const int right = corners_[1];
    if (f == frames_per_phase / 8 && holding_[h1]) {
      s_.world.release(hand_[h1]);
      holding_[h1] = false;
    }
    const int fetch0 = frames_per_phase / 2, fetch1 = frames_per_phase * 5 / 8;
    if (f >= fetch0 && f < fetch1) {
      const double a = static_cast<double>(f - fetch0 + 1) / (fetch1 - fetch0);
      const Eigen::Vector3d target = world_pos(right);
      pose_[h1].translation() = (1 - a) * rest_[h1] + a * target;
    } else if (f >= fetch1) {
      if (!holding_[h1]) {
        hand_[h1] = s_.world.grasp_particles(gi_, with_seam_partners(garment_, right), world_pos(right));
        holding_[h1] = true;
        pose_[h1] = s_.world.grasp_pose(hand_[h1]);
      }
      const double a = static_cast<double>(f - fetch1 + 1) / (frames_per_phase - fetch1);
      const Eigen::Vector3d from = s_.world.grasp_pose(hand_[h1]).translation();
      pose_[h1].translation() = from + a * (rest_[h1] - from);
    } else if (!holding_[h1]) {
      pose_[h1].translation() = rest_[h1];
    }
  }

  Scene& s_;
  const Garment& garment_;
  int gi_;
  std::array<int, 2> corners_;
  const HoldOptions& hold_;
  std::array<GraspId, 2> hand_{};
  std::array<Eigen::Vector3d, 2> rest_;
  std::array<bool, 2> holding_{true, true};
  std::array<Eigen::Isometry3d, 2> pose_;
  Eigen::Vector3d mid_, to_cam_;
  double sign_ = 1;
};

}  // namespace

HoldResult hold_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& o, const HoldOptions& hold) {
  check(o, "hold_scene");
  if (!(hold.phase_s > 0 && hold.keyframe_dt_s > 0)) throw Error("hold_scene", "phase_s and keyframe_dt_s must be > 0");
  core::Rng rng(seed);
  HoldResult res;
  Scene& s = res.scene;
  s.name = "hold";
  s.world = ClothWorld(o.cloth, o.table);
  // Hang the garment in the vertical plane y = 0 facing the camera (front panel toward -y).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // (x,y,z) -> (x,-z,y)
  const double top_y = 0.5 * garment.height_m;
  T.translation() = Eigen::Vector3d(rng.uniform(-0.03, 0.03), 0, hold.hold_height_m - top_y);
  const int gi = s.world.add_garment(garment, T);
  res.corner_particles = top_corner_particles(garment);
  HoldMotion motion(s, garment, gi, res.corner_particles, hold);
  s.world.simulate(0.8);  // let it hang between the hands
  motion.start(rng);

  const double dt = s.world.options().frame_dt_s;
  const int frames_per_phase = std::max(1, static_cast<int>(std::lround(hold.phase_s / dt)));
  const int frames_per_key = std::max(1, static_cast<int>(std::lround(hold.keyframe_dt_s / dt)));
  const std::vector<std::string> phases{"translate", "scale", "in_plane", "out_of_plane", "regrasp"};
  const int total_frames = frames_per_phase * static_cast<int>(phases.size());
  int frame = 0;
  for (const std::string& phase : phases)
    for (int f = 0; f < frames_per_phase; ++f, ++frame) {
      motion.move(phase, f, frames_per_phase);
      s.world.step_frame();
      if (frame % frames_per_key == 0) res.keyframes.push_back(motion.keyframe(phase));
      core::report(o.progress, "hold: " + phase, static_cast<std::size_t>(frame + 1), static_cast<std::size_t>(total_frames));
    }
  s.simulated_s = s.world.time_s();
  s.parameters = {{"left_particle", res.corner_particles[0]}, {"right_particle", res.corner_particles[1]},
                  {"sign", motion.sign()}};
  return res;
}

PullResult pull(ClothWorld& world, const Eigen::Vector3d& grasp_point_m, const Eigen::Vector2d& direction, double distance_m,
                double lift_height_m, const PullOptions& o) {
  if (!(direction.norm() > 0)) throw Error("pull", "direction must be non-zero");
  if (!(distance_m >= 0 && lift_height_m >= 0)) throw Error("pull", "distance and lift height must be >= 0");
  PullResult res;
  const std::optional<GraspId> id = world.grasp(grasp_point_m, o.grasp_radius_m);
  if (!id) return res;
  res.grasped = true;
  res.grasped_particles = world.grasp_size(*id);
  const Eigen::Vector2d d = direction.normalized();
  const Eigen::Vector3d up = grasp_point_m + Eigen::Vector3d(0, 0, lift_height_m);
  world.move_grasp(*id, up, o.speed_m_s);
  const Eigen::Vector3d over = up + Eigen::Vector3d(d.x(), d.y(), 0) * distance_m;
  world.move_grasp(*id, over, o.speed_m_s);
  world.move_grasp(*id, Eigen::Vector3d(over.x(), over.y(), std::max(grasp_point_m.z(), 0.01)), o.speed_m_s);
  world.release(*id);
  res.settle = world.settle(o.settle);
  return res;
}

}  // namespace clothsense::simulation
