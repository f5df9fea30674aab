// XPBD particle cloth with table contact, friction, self-collision and grippers.
//
// [Macklin16] M. Macklin, M. Müller, N. Chentanez, "XPBD: Position-Based Simulation of Compliant
//   Constrained Dynamics", MIG 2016.
// [Macklin19] M. Macklin et al., "Small Steps in Physics Simulation", SCA 2019.
// [Macklin14] M. Macklin et al., "Unified Particle Physics for Real-Time Applications" (FleX), SIGGRAPH 2014.

#include "clothsense/simulation/cloth_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

std::optional<std::string> ClothOptions::validate() const {
  if (!(mass_per_area_kg_m2 > 0)) return "mass_per_area_kg_m2 must be > 0";
  if (stretch_compliance < 0 || shear_compliance < 0 || bend_compliance < 0 || seam_compliance < 0)
    return "compliances must be >= 0";
  if (!(gravity_m_s2 >= 0)) return "gravity_m_s2 must be >= 0";
  if (!(damping_per_s >= 0)) return "damping_per_s must be >= 0";
  if (!(frame_dt_s > 0 && frame_dt_s <= 0.1)) return "frame_dt_s must be in (0, 0.1]";
  if (substeps < 1 || substeps > 1000) return "substeps must be in [1, 1000]";
  if (collision_distance_m < 0) return "collision_distance_m must be >= 0";
  if (table_offset_m < 0) return "table_offset_m must be >= 0";
  if (static_friction < 0 || dynamic_friction < 0 || self_friction < 0) return "friction coefficients must be >= 0";
  if (dynamic_friction > static_friction) return "dynamic_friction must not exceed static_friction";
  if (!(max_speed_m_s > 0)) return "max_speed_m_s must be > 0";
  return std::nullopt;
}

ClothWorld::ClothWorld(const ClothOptions& options, const Table& table) : options_(options), table_(table) {
  if (auto err = options_.validate()) throw Error("ClothWorld", "invalid ClothOptions: " + *err);
  if (!(table_.x_max > table_.x_min && table_.y_max > table_.y_min && table_.height_m > 0))
    throw Error("ClothWorld", "table rectangle is empty or has no height");
  collision_distance_ = options_.collision_distance_m;
}

const Garment& ClothWorld::garment(int i) const {
  if (i < 0 || i >= garment_count())
    throw Error("ClothWorld", "garment index " + std::to_string(i) + " out of range (" +
                                  std::to_string(garment_count()) + " garments)");
  return garments_[static_cast<std::size_t>(i)];
}

int ClothWorld::add_garment(Garment g, const Eigen::Isometry3d& T_world_garment) {
  std::vector<Eigen::Vector3f> pos(g.rest_positions.size());
  const Eigen::Isometry3f T = T_world_garment.cast<float>();
  for (std::size_t k = 0; k < pos.size(); ++k) pos[k] = T * g.rest_positions[k];
  return add_garment(std::move(g), pos);
}

int ClothWorld::add_garment(Garment g, const std::vector<Eigen::Vector3f>& positions) {
  g.validate("ClothWorld::add_garment");
  if (positions.size() != g.rest_positions.size())
    throw Error("ClothWorld::add_garment", std::to_string(positions.size()) + " positions for a garment of " +
                                               std::to_string(g.rest_positions.size()) + " particles");
  const int gi = garment_count();
  const int off = static_cast<int>(x_.size());
  const double h = g.rest_spacing_m;
  if (garments_.empty() && options_.collision_distance_m <= 0) collision_distance_ = 1.0 * h;
  const float m = static_cast<float>(options_.mass_per_area_kg_m2 * h * h);

  const int n = static_cast<int>(positions.size());
  for (int k = 0; k < n; ++k) {
    x_.push_back(positions[static_cast<std::size_t>(k)]);
    v_.emplace_back(0.f, 0.f, 0.f);
    mass_.push_back(m);
    inv_mass_.push_back(1.f / m);
    held_by_.push_back(-1);
    garment_of_.push_back(gi);
  }
  x_prev_ = x_;
  x_frame_start_ = x_;

  // Constraints on the pattern grid: structural (stretch), diagonal (shear), skip-one (bending),
  // plus the seams. Rest lengths come from the 2-D pattern, not from the given pose.
  std::map<std::pair<std::pair<int, int>, int>, int> at;  // ((i, j), panel) -> local index
  for (int k = 0; k < n; ++k)
    at[{{g.grid_ij[k][0], g.grid_ij[k][1]}, static_cast<int>(g.panel[k])}] = k;
  auto find = [&](int i, int j, int p) -> int {
    auto it = at.find({{i, j}, p});
    return it == at.end() ? -1 : it->second;
  };
  auto add = [&](int a, int b, double compliance) {
    const float rest = (g.pattern_xy[a] - g.pattern_xy[b]).norm();
    constraints_.push_back({off + a, off + b, rest, static_cast<float>(compliance)});
  };
  // Only edges that lie inside the panel's triangulation are structural, so two particles on
  // either side of a slit (between pant legs) are never joined.
  std::map<std::pair<int, int>, int> edge_in_face;
  for (const auto& f : g.faces)
    for (int e = 0; e < 3; ++e) {
      int a = f[e], b = f[(e + 1) % 3];
      if (a > b) std::swap(a, b);
      edge_in_face[{a, b}] = 1;
    }
  auto in_mesh = [&](int a, int b) { return edge_in_face.count({std::min(a, b), std::max(a, b)}) > 0; };
  for (int k = 0; k < n; ++k) {
    const int i = g.grid_ij[k][0], j = g.grid_ij[k][1], p = static_cast<int>(g.panel[k]);
    const int r = find(i + 1, j, p), u = find(i, j + 1, p);
    if (r >= 0 && in_mesh(k, r)) add(k, r, options_.stretch_compliance);
    if (u >= 0 && in_mesh(k, u)) add(k, u, options_.stretch_compliance);
    const int d1 = find(i + 1, j + 1, p), d2 = find(i + 1, j - 1, p);
    if (d1 >= 0 && in_mesh(k, d1)) add(k, d1, options_.shear_compliance);
    if (d2 >= 0 && in_mesh(k, d2)) add(k, d2, options_.shear_compliance);
    const int r2 = find(i + 2, j, p), u2 = find(i, j + 2, p);
    if (r2 >= 0 && r >= 0 && in_mesh(k, r) && in_mesh(r, r2)) add(k, r2, options_.bend_compliance);
    if (u2 >= 0 && u >= 0 && in_mesh(k, u) && in_mesh(u, u2)) add(k, u2, options_.bend_compliance);
  }
  // Seams: short stitches one layer thickness long, so the canonical flat pose (front panel one
  // collision distance above the back) is at rest.
  for (const auto& [a, b] : g.seams) {
    constraints_.push_back({off + a, off + b, static_cast<float>(collision_distance_), static_cast<float>(options_.seam_compliance)});
    seam_pairs_.emplace_back(off + a, off + b);
  }

  garment_offset_.push_back(off);
  garments_.push_back(std::move(g));
  rebuild_neighbour_exclusion();
  return gi;
}

void ClothWorld::rebuild_neighbour_exclusion() {
  excluded_.assign(x_.size(), {});
  for (const auto& c : constraints_) {
    excluded_[static_cast<std::size_t>(c.a)].push_back(c.b);
    excluded_[static_cast<std::size_t>(c.b)].push_back(c.a);
  }
  // Seam partners share their neighbours: a particle next to a seam on the front is as close to
  // the seam's back particle as to the front one.
  std::vector<std::vector<int>> extra(x_.size());
  for (const auto& [a, b] : seam_pairs_) {
    for (int nb : excluded_[static_cast<std::size_t>(a)]) extra[static_cast<std::size_t>(b)].push_back(nb);
    for (int nb : excluded_[static_cast<std::size_t>(b)]) extra[static_cast<std::size_t>(a)].push_back(nb);
  }
  for (std::size_t i = 0; i < x_.size(); ++i) {
    auto& e = excluded_[i];
    e.insert(e.end(), extra[i].begin(), extra[i].end());
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
  }
}

std::vector<Eigen::Vector3f> ClothWorld::garment_positions(int i) const {
  const Garment& g = garment(i);
  const auto off = static_cast<std::ptrdiff_t>(garment_offset_[static_cast<std::size_t>(i)]);
  return {x_.begin() + off, x_.begin() + off + static_cast<std::ptrdiff_t>(g.particle_count())};
}

void ClothWorld::set_garment_positions(int i, const std::vector<Eigen::Vector3f>& positions) {
  const Garment& g = garment(i);
  if (positions.size() != g.particle_count())
    throw Error("ClothWorld::set_garment_positions", "size mismatch");
  const std::size_t off = static_cast<std::size_t>(garment_offset_[static_cast<std::size_t>(i)]);
  for (std::size_t k = 0; k < positions.size(); ++k) {
    x_[off + k] = positions[k];
    x_prev_[off + k] = positions[k];
    v_[off + k].setZero();
  }
}

core::Mesh ClothWorld::garment_mesh(int i) const {
  const Garment& g = garment(i);
  core::Mesh mesh;
  mesh.vertices = garment_positions(i);
  mesh.faces = g.faces;
  mesh.uvs = g.uvs;
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3f n = (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
    for (int k = 0; k < 3; ++k) mesh.normals[static_cast<std::size_t>(f[k])] += n;  // area-weighted
  }
  for (auto& n : mesh.normals) {
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1);
  }
  return mesh;
}

const cv::Mat& ClothWorld::garment_texture(int i) const { return garment(i).texture; }

// ---- Collision candidates (spatial hash) ------------------------------------------------------

namespace {
inline std::uint64_t cell_hash(int ix, int iy, int iz) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) * 73856093ULL) ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(iy)) * 19349663ULL) ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(iz)) * 83492791ULL);
}
}  // namespace

bool ClothWorld::candidates_stale() const {
  // Verlet list with a skin: the pairs within d + margin stay complete while no two particles
  // have approached by more than the margin since the list was built, which holds while
  // 2 max_i |Δx_i - mean Δx| <= margin (|Δx_i - Δx_j| <= |Δx_i - m| + |Δx_j - m| for any m;
  // a garment falling or carried as a whole needs no rebuild).
  if (!options_.self_collision) return false;
  if (x_at_candidates_.size() != x_.size()) return true;
  const std::size_t n = x_.size();
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += x_[i] - x_at_candidates_[i];
  mean /= static_cast<float>(n);
  float dev2 = 0;
  for (std::size_t i = 0; i < n; ++i) dev2 = std::max(dev2, (x_[i] - x_at_candidates_[i] - mean).squaredNorm());
  return 2.f * std::sqrt(dev2) > candidate_margin_;
}

void ClothWorld::find_collision_candidates() {
  candidates_.clear();
  x_at_candidates_ = x_;
  candidate_margin_ = static_cast<float>(collision_distance_);
  if (!options_.self_collision || x_.size() < 2) return;
  const std::size_t n = x_.size();
  // Search radius: the collision distance plus the skin (see candidates_stale).
  const float d = static_cast<float>(collision_distance_);
  const float r = d + candidate_margin_;
  const float r2 = r * r;
  const float inv = 1.f / r;
  std::size_t table_size = 1;
  while (table_size < 2 * n) table_size <<= 1;
  const std::uint64_t mask = table_size - 1;
  std::vector<int>& cell_start = hash_cell_start_;
  std::vector<int>& sorted = hash_sorted_;
  std::vector<std::uint32_t>& key = hash_key_;
  std::vector<std::array<int, 3>>& cell = hash_cell_;
  cell_start.assign(table_size + 1, 0);
  sorted.resize(n);
  key.resize(n);
  cell.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = {static_cast<int>(std::floor(x_[i].x() * inv)), static_cast<int>(std::floor(x_[i].y() * inv)),
               static_cast<int>(std::floor(x_[i].z() * inv))};
    key[i] = static_cast<std::uint32_t>(cell_hash(cell[i][0], cell[i][1], cell[i][2]) & mask);
    ++cell_start[key[i] + 1];
  }
  for (std::size_t k = 0; k < table_size; ++k) cell_start[k + 1] += cell_start[k];
  {
    std::vector<int>& fill = hash_fill_;
    fill.assign(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted[static_cast<std::size_t>(fill[key[i]]++)] = static_cast<int>(i);
  }
  // Pairs (i, j > i) within r that are not constraint neighbours. The order is fixed by the
  // particle order and the (deterministic) hash, so the same state gives the same list.
  // Sorted positions, so a bucket scan reads contiguous memory.
  std::vector<Eigen::Vector3f>& xs = hash_x_;
  xs.resize(n);
  for (std::size_t s = 0; s < n; ++s) xs[s] = x_[static_cast<std::size_t>(sorted[s])];
  std::vector<int>& found = hash_found_;
  std::vector<std::uint32_t> buckets;
  buckets.reserve(27);
  for (std::size_t i = 0; i < n; ++i) {
    found.clear();
    buckets.clear();
    const auto& ex = excluded_[i];
    const Eigen::Vector3f xi = x_[i];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          buckets.push_back(static_cast<std::uint32_t>(cell_hash(cell[i][0] + dx, cell[i][1] + dy, cell[i][2] + dz) & mask));
    std::sort(buckets.begin(), buckets.end());  // two cells may share a bucket: scan it once
    buckets.erase(std::unique(buckets.begin(), buckets.end()), buckets.end());
    for (const std::uint32_t b : buckets)
      for (int s = cell_start[b]; s < cell_start[b + 1]; ++s) {
        if ((xs[static_cast<std::size_t>(s)] - xi).squaredNorm() > r2) continue;
        const int j = sorted[static_cast<std::size_t>(s)];
        if (j > static_cast<int>(i)) found.push_back(j);
      }
    if (found.empty()) continue;
    std::sort(found.begin(), found.end());
    for (int j : found)
      if (!std::binary_search(ex.begin(), ex.end(), j)) candidates_.emplace_back(static_cast<int>(i), j);
  }
}

// ---- Time stepping ----------------------------------------------------------------------------

void ClothWorld::step_frame() {
  const int S = options_.substeps;
  const float h = static_cast<float>(options_.frame_dt_s / S);
  std::vector<Eigen::Isometry3d> start(grasps_.size());
  for (std::size_t k = 0; k < grasps_.size(); ++k) start[k] = grasps_[k].pose;
  for (int s = 0; s < S; ++s) {
    if (candidates_stale()) find_collision_candidates();
    // Grippers: interpolate pose from the frame start to the target.
    const double a = static_cast<double>(s + 1) / S;
    for (std::size_t k = 0; k < grasps_.size(); ++k) {
      Grasp& gr = grasps_[k];
      if (!gr.active) continue;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      const Eigen::Quaterniond q0(start[k].rotation()), q1(gr.target.rotation());
      T.linear() = q0.slerp(a, q1).toRotationMatrix();
      T.translation() = (1 - a) * start[k].translation() + a * gr.target.translation();
      gr.pose = T;
    }
    substep(h);
  }
  for (auto& gr : grasps_)
    if (gr.active) gr.pose = gr.target;
  time_s_ += options_.frame_dt_s;
}

void ClothWorld::substep(float h) {
  const std::size_t n = x_.size();
  const Eigen::Vector3f g(0.f, 0.f, -static_cast<float>(options_.gravity_m_s2));
  const float damp = std::exp(-static_cast<float>(options_.damping_per_s) * h);
  const float vmax = static_cast<float>(options_.max_speed_m_s);
  // Predict: v += h g; v *= exp(-c h); x_prev = x; x += h v  [Macklin16 Alg. 1]
  for (std::size_t i = 0; i < n; ++i) {
    x_prev_[i] = x_[i];
    if (inv_mass_[i] == 0.f) continue;
    Eigen::Vector3f v = (v_[i] + h * g) * damp;
    const float sp = v.norm();
    if (sp > vmax) v *= vmax / sp;
    x_[i] += h * v;
  }
  // Held particles follow their gripper.
  for (const auto& gr : grasps_) {
    if (!gr.active) continue;
    const Eigen::Isometry3f T = gr.pose.cast<float>();
    for (std::size_t k = 0; k < gr.particles.size(); ++k) x_[static_cast<std::size_t>(gr.particles[k])] = T * gr.local[k];
  }
  // Distance constraints, one XPBD pass per substep [Macklin19]:
  //   C = |x_a - x_b| - L,  α̃ = α / h²,  Δλ = -C / (w_a + w_b + α̃),  Δx_a = w_a Δλ n,  Δx_b = -w_b Δλ n
  // (λ restarts at 0 every substep, so Δλ needs no accumulated λ.)
  const float inv_h2 = 1.f / (h * h);
  for (const auto& c : constraints_) {
    const float wa = inv_mass_[static_cast<std::size_t>(c.a)], wb = inv_mass_[static_cast<std::size_t>(c.b)];
    const float w = wa + wb;
    if (w == 0.f) continue;
    Eigen::Vector3f& xa = x_[static_cast<std::size_t>(c.a)];
    Eigen::Vector3f& xb = x_[static_cast<std::size_t>(c.b)];
    const Eigen::Vector3f dvec = xa - xb;
    const float len = dvec.norm();
    if (len < 1e-9f) continue;
    const float C = len - c.rest;
    const float dl = -C / (w + c.compliance * inv_h2);
    const Eigen::Vector3f corr = (dl / len) * dvec;
    xa += wa * corr;
    xb -= wb * corr;
  }
  solve_contacts();
  for (std::size_t i = 0; i < n; ++i) apply_table(static_cast<int>(i), x_prev_[i]);
  const float inv_h = 1.f / h;
  for (std::size_t i = 0; i < n; ++i) v_[i] = (x_[i] - x_prev_[i]) * inv_h;
}

void ClothWorld::solve_contacts() {
  if (candidates_.empty()) return;
  const float d = static_cast<float>(collision_distance_);
  const float mu = static_cast<float>(options_.self_friction);
  for (const auto& [a, b] : candidates_) {
    const std::size_t i = static_cast<std::size_t>(a), j = static_cast<std::size_t>(b);
    const float wi = inv_mass_[i], wj = inv_mass_[j];
    const float w = wi + wj;
    if (w == 0.f) continue;
    const Eigen::Vector3f dvec = x_[i] - x_[j];
    const float d2 = dvec.squaredNorm();
    if (d2 >= d * d || d2 < 1e-14f) continue;
    const float len = std::sqrt(d2);
    const Eigen::Vector3f nrm = dvec / len;
    const float pen = d - len;
    // Non-penetration: C = |x_i - x_j| - d >= 0  [Macklin14 §5]
    x_[i] += (wi / w) * pen * nrm;
    x_[j] -= (wj / w) * pen * nrm;
    // Pre-stabilisation [Macklin14 §4.4]: the part of the push that only removes penetration
    // already present before this substep moves x_prev too, so it adds no velocity (otherwise
    // resolving old overlap launches particles, v = Δx / h with a tiny h).
    const float pen_old = std::min(pen, d - (x_prev_[i] - x_prev_[j]).norm());
    if (pen_old > 0.f) {
      x_prev_[i] += (wi / w) * pen_old * nrm;
      x_prev_[j] -= (wj / w) * pen_old * nrm;
    }
    // Friction on the relative tangential displacement of this substep, limited by μ · penetration
    // [Macklin14 Eq. 24-25].
    Eigen::Vector3f rel = (x_[i] - x_prev_[i]) - (x_[j] - x_prev_[j]);
    rel -= rel.dot(nrm) * nrm;
    const float rl = rel.norm();
    if (rl > 0.f) {
      const float k = std::min(1.f, mu * pen / rl);
      x_[i] -= (wi / w) * k * rel;
      x_[j] += (wj / w) * k * rel;
    }
  }
}

void ClothWorld::apply_table(int idx, const Eigen::Vector3f& xp) {
  const std::size_t i = static_cast<std::size_t>(idx);
  if (inv_mass_[i] == 0.f) return;
  Eigen::Vector3f& x = x_[i];
  const float r = static_cast<float>(options_.table_offset_m);
  const float floor_z = static_cast<float>(-table_.height_m) + r;
  float depth = 0.f;  // penetration resolved along +z (for friction)
  const bool over_xy = x.x() >= table_.x_min - r && x.x() <= table_.x_max + r && x.y() >= table_.y_min - r &&
                       x.y() <= table_.y_max + r;
  if (over_xy && x.z() < r && x.z() > -static_cast<float>(table_.height_m)) {
    const bool was_above = xp.z() >= r - 1e-4f ||
                           (xp.x() >= table_.x_min && xp.x() <= table_.x_max && xp.y() >= table_.y_min &&
                            xp.y() <= table_.y_max);
    if (was_above) {
      depth = r - x.z();
      x.z() = r;
    } else {
      // Came from the side (hanging below the top): push out through the nearest side face.
      const float dxm = x.x() - (static_cast<float>(table_.x_min) - r), dxp = static_cast<float>(table_.x_max) + r - x.x();
      const float dym = x.y() - (static_cast<float>(table_.y_min) - r), dyp = static_cast<float>(table_.y_max) + r - x.y();
      const float m = std::min(std::min(dxm, dxp), std::min(dym, dyp));
      if (m == dxm) x.x() -= dxm;
      else if (m == dxp) x.x() += dxp;
      else if (m == dym) x.y() -= dym;
      else x.y() += dyp;
      return;
    }
  } else if (x.z() < floor_z) {
    depth = floor_z - x.z();
    x.z() = floor_z;
  }
  if (depth > 0.f) {
    // Coulomb friction in position form [Macklin14 Eq. 24]: tangential displacement Δx_t of this
    // substep is removed if |Δx_t| < μ_s d, else reduced by μ_k d.
    Eigen::Vector2f t(x.x() - xp.x(), x.y() - xp.y());
    const float tl = t.norm();
    if (tl > 0.f) {
      const float k = tl < static_cast<float>(options_.static_friction) * depth
                          ? 1.f
                          : std::min(1.f, static_cast<float>(options_.dynamic_friction) * depth / tl);
      x.x() -= k * t.x();
      x.y() -= k * t.y();
    }
  }
}

void ClothWorld::simulate(double duration_s) {
  const int frames = static_cast<int>(std::ceil(duration_s / options_.frame_dt_s - 1e-9));
  for (int f = 0; f < frames; ++f) step_frame();
}

SettleResult ClothWorld::settle(const SettleOptions& s) {
  SettleResult res;
  const double t0 = time_s_;
  int calm = 0;
  while (time_s_ - t0 < s.max_time_s - 1e-9) {
    step_frame();
    res.kinetic_energy_per_particle_j = kinetic_energy_per_particle();
    calm = res.kinetic_energy_per_particle_j < s.kinetic_energy_per_particle_j ? calm + 1 : 0;
    if (calm >= s.calm_frames && time_s_ - t0 >= s.min_time_s) {
      res.settled = true;
      break;
    }
  }
  res.simulated_s = time_s_ - t0;
  return res;
}

double ClothWorld::kinetic_energy_per_particle() const {
  double e = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (inv_mass_[i] == 0.f) continue;
    e += 0.5 * mass_[i] * v_[i].squaredNorm();
    ++count;
  }
  return count ? e / static_cast<double>(count) : 0.0;
}

double ClothWorld::total_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < x_.size(); ++i)
    e += 0.5 * mass_[i] * v_[i].squaredNorm() + mass_[i] * options_.gravity_m_s2 * x_[i].z();
  return e;
}

// ---- Grippers -----------------------------------------------------------------------------------

std::optional<GraspId> ClothWorld::grasp(const Eigen::Vector3d& point_m, double radius_m) {
  if (!(radius_m > 0)) throw Error("ClothWorld::grasp", "radius must be > 0");
  const Eigen::Vector3f p = point_m.cast<float>();
  const float r2 = static_cast<float>(radius_m * radius_m);
  Grasp gr;
  gr.active = true;
  gr.pose = Eigen::Isometry3d::Identity();
  gr.pose.translation() = point_m;
  gr.target = gr.pose;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (held_by_[i] >= 0) continue;
    if ((x_[i] - p).squaredNorm() <= r2) {
      gr.particles.push_back(static_cast<int>(i));
      gr.local.push_back(x_[i] - p);
    }
  }
  if (gr.particles.empty()) return std::nullopt;
  return attach(std::move(gr));
}

GraspId ClothWorld::attach(Grasp gr) {
  const GraspId id = static_cast<GraspId>(grasps_.size());
  for (int i : gr.particles) {
    held_by_[static_cast<std::size_t>(i)] = id;
    inv_mass_[static_cast<std::size_t>(i)] = 0.f;
    v_[static_cast<std::size_t>(i)].setZero();
  }
  grasps_.push_back(std::move(gr));
  return id;
}

GraspId ClothWorld::grasp_particles(int gi, const std::vector<int>& particles, const Eigen::Vector3d& point_m) {
  const Garment& g = garment(gi);
  if (particles.empty()) throw Error("ClothWorld::grasp_particles", "no particles given");
  Grasp gr;
  gr.active = true;
  gr.pose = Eigen::Isometry3d::Identity();
  gr.pose.translation() = point_m;
  gr.target = gr.pose;
  const int off = garment_offset_[static_cast<std::size_t>(gi)];
  for (int k : particles) {
    if (k < 0 || k >= static_cast<int>(g.particle_count()))
      throw Error("ClothWorld::grasp_particles", "particle " + std::to_string(k) + " out of range");
    const int i = off + k;
    if (held_by_[static_cast<std::size_t>(i)] >= 0) continue;
    gr.particles.push_back(i);
    gr.local.push_back(x_[static_cast<std::size_t>(i)] - point_m.cast<float>());
  }
  return attach(std::move(gr));
}

static void check_grasp(GraspId id, std::size_t count, const char* where) {
  if (id < 0 || static_cast<std::size_t>(id) >= count)
    throw Error(where, "unknown grasp id " + std::to_string(id));
}

void ClothWorld::set_grasp_pose(GraspId id, const Eigen::Isometry3d& T) {
  check_grasp(id, grasps_.size(), "ClothWorld::set_grasp_pose");
  grasps_[static_cast<std::size_t>(id)].target = T;
}

Eigen::Isometry3d ClothWorld::grasp_pose(GraspId id) const {
  check_grasp(id, grasps_.size(), "ClothWorld::grasp_pose");
  return grasps_[static_cast<std::size_t>(id)].pose;
}

void ClothWorld::move_grasp(GraspId id, const Eigen::Vector3d& target_m, double speed_m_s) {
  check_grasp(id, grasps_.size(), "ClothWorld::move_grasp");
  if (!(speed_m_s > 0)) throw Error("ClothWorld::move_grasp", "speed must be > 0");
  const Eigen::Isometry3d start = grasps_[static_cast<std::size_t>(id)].pose;
  const double dist = (target_m - start.translation()).norm();
  const int frames = std::max(1, static_cast<int>(std::ceil(dist / (speed_m_s * options_.frame_dt_s))));
  for (int f = 1; f <= frames; ++f) {
    Eigen::Isometry3d T = start;
    const double a = static_cast<double>(f) / frames;
    T.translation() = (1 - a) * start.translation() + a * target_m;
    grasps_[static_cast<std::size_t>(id)].target = T;
    step_frame();
  }
}

void ClothWorld::rotate_grasp(GraspId id, double angle_rad, double w) {
  check_grasp(id, grasps_.size(), "ClothWorld::rotate_grasp");
  if (!(w > 0)) throw Error("ClothWorld::rotate_grasp", "angular speed must be > 0");
  const Eigen::Isometry3d start = grasps_[static_cast<std::size_t>(id)].pose;
  const int frames = std::max(1, static_cast<int>(std::ceil(std::abs(angle_rad) / (w * options_.frame_dt_s))));
  for (int f = 1; f <= frames; ++f) {
    Eigen::Isometry3d T = start;
    T.linear() = Eigen::AngleAxisd(angle_rad * f / frames, Eigen::Vector3d::UnitZ()).toRotationMatrix() * start.linear();
    grasps_[static_cast<std::size_t>(id)].target = T;
    step_frame();
  }
}

void ClothWorld::release(GraspId id) {
  check_grasp(id, grasps_.size(), "ClothWorld::release");
  Grasp& gr = grasps_[static_cast<std::size_t>(id)];
  if (!gr.active) return;
  for (int i : gr.particles) {
    held_by_[static_cast<std::size_t>(i)] = -1;
    inv_mass_[static_cast<std::size_t>(i)] = 1.f / mass_[static_cast<std::size_t>(i)];
  }
  gr.active = false;
  gr.particles.clear();
  gr.local.clear();
}

void ClothWorld::release_all() {
  for (std::size_t k = 0; k < grasps_.size(); ++k) release(static_cast<GraspId>(k));
}

bool ClothWorld::grasp_active(GraspId id) const {
  return id >= 0 && static_cast<std::size_t>(id) < grasps_.size() && grasps_[static_cast<std::size_t>(id)].active;
}

int ClothWorld::grasp_size(GraspId id) const {
  check_grasp(id, grasps_.size(), "ClothWorld::grasp_size");
  return static_cast<int>(grasps_[static_cast<std::size_t>(id)].particles.size());
}

std::vector<std::pair<int, int>> ClothWorld::grasped_particles(GraspId id) const {
  check_grasp(id, grasps_.size(), "ClothWorld::grasped_particles");
  std::vector<std::pair<int, int>> out;
  for (int i : grasps_[static_cast<std::size_t>(id)].particles) {
    const int gi = garment_of_[static_cast<std::size_t>(i)];
    out.emplace_back(gi, i - garment_offset_[static_cast<std::size_t>(gi)]);
  }
  return out;
}

// ---- Diagnostics --------------------------------------------------------------------------------

bool ClothWorld::has_non_finite() const {
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (!x_[i].allFinite() || !v_[i].allFinite()) return true;
  return false;
}

double ClothWorld::min_height_over_table() const {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& x : x_)
    if (table_.contains_xy(x.x(), x.y())) m = std::min(m, static_cast<double>(x.z()));
  return m;
}

}  // namespace clothsense::simulation
