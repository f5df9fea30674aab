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
#include <limits>
#include <map>
#include <utility>

#ifdef __SSE2__
#include <immintrin.h>
#endif

#include "clothsense/core/closest_point.hpp"
#include "clothsense/core/error.hpp"

namespace clothsense::simulation {

namespace {
constexpr std::size_t kSweepStreams = 4;  // interleaved runs of the constraint sweep (see interleave_constraints)

/// `items` cut into kSweepStreams contiguous runs, one taken from each in turn.
template <class T>
std::vector<T> interleaved(const T* items, std::size_t m) {
  const std::size_t q = (m + kSweepStreams - 1) / kSweepStreams;
  std::vector<T> order;
  order.reserve(m);
  for (std::size_t t = 0; t < q; ++t)
    for (std::size_t c = 0; c < kSweepStreams; ++c)
      if (c * q + t < m) order.push_back(items[c * q + t]);
  return order;
}

/// Per group of four consecutive items (ends(k) = the two particles of item k): 1 when the group's eight particles
/// are distinct, so its four updates are independent and may run side by side.
template <class Ends>
std::vector<std::uint8_t> distinct_groups_of_four(std::size_t count, const Ends& ends) {
  std::vector<std::uint8_t> free(count / 4, 0);
  for (std::size_t g = 0; g < free.size(); ++g) {
    int p[8];
    for (std::size_t l = 0; l < 4; ++l) {
      const std::pair<int, int> e = ends(4 * g + l);
      p[2 * l] = e.first;
      p[2 * l + 1] = e.second;
    }
    bool shared = false;  // all 28 comparisons, branch-free (a sort of eight mispredicts)
    for (int u = 0; u < 8; ++u)
      for (int v = u + 1; v < 8; ++v) shared |= p[u] == p[v];
    free[g] = !shared;
  }
  return free;
}
}  // namespace

std::optional<std::string> ClothOptions::validate() const {
  if (!(mass_per_area_kg_m2 > 0)) return "mass_per_area_kg_m2 must be > 0";
  if (stretch_compliance < 0 || shear_compliance < 0 || bend_compliance < 0 || seam_compliance < 0)
    return "compliances must be >= 0";
  if (!(gravity_m_s2 >= 0)) return "gravity_m_s2 must be >= 0";
  if (!(damping_per_s >= 0)) return "damping_per_s must be >= 0";
  if (!(frame_dt_s > 0 && frame_dt_s <= 0.1)) return "frame_dt_s must be in (0, 0.1]";
  if (substeps < 1 || substeps > 1000) return "substeps must be in [1, 1000]";
  if (collision_distance_m < 0) return "collision_distance_m must be >= 0";
  if (!(layer_thickness_m >= 0 && layer_thickness_m <= 0.05)) return "layer_thickness_m must be in [0, 0.05] m";
  if (layer_thickness_m > 0 && collision_distance_m > 0)
    return "set collision_distance_m or layer_thickness_m, not both (thin layers collide at the thickness)";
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
  collision_distance_ = options_.layer_thickness_m > 0 ? options_.layer_thickness_m : options_.collision_distance_m;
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
  const bool thin = options_.layer_thickness_m > 0;
  if (garments_.empty() && options_.collision_distance_m <= 0 && !thin) collision_distance_ = 1.0 * h;
  // Thin layers: the particle-triangle list's skin, a quarter spacing (and at least a thickness).
  if (garments_.empty() && thin) triangle_skin_ = static_cast<float>(std::max(options_.layer_thickness_m, 0.25 * h));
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
    constraints_.push_back({off + a, off + b, rest, static_cast<float>(compliance), 0.f});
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
  const std::size_t first_constraint = constraints_.size();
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
  seam_mate_.resize(x_.size(), -1);
  for (const auto& f : g.faces) triangles_.push_back({off + f[0], off + f[1], off + f[2]});
  for (const auto& [a, b] : g.seams) {
    seam_mate_[static_cast<std::size_t>(off + a)] = off + b;
    seam_mate_[static_cast<std::size_t>(off + b)] = off + a;
    constraints_.push_back(
        {off + a, off + b, static_cast<float>(collision_distance_), static_cast<float>(options_.seam_compliance), 0.f});
    seam_pairs_.emplace_back(off + a, off + b);
  }
  interleave_constraints(first_constraint);
  stiffness_stale_ = true;

  garment_offset_.push_back(off);
  garments_.push_back(std::move(g));
  rebuild_neighbour_exclusion();
  if (thin) rebuild_edges();
  return gi;
}

void ClothWorld::interleave_constraints(std::size_t first) {
  // The sweep in construction order updates one particle six times in a row, and each update
  // waits for the previous one (a chain of sqrt and divide latencies). Cutting the garment's
  // constraints into kSweepStreams contiguous runs and taking one from each in turn gives the
  // processor independent updates to overlap. Runs that share no particle commute, so this is the
  // construction-order Gauss-Seidel sweep up to the few constraints where two runs meet.
  const std::vector<Constraint> order = interleaved(constraints_.data() + first, constraints_.size() - first);
  std::copy(order.begin(), order.end(), constraints_.begin() + static_cast<std::ptrdiff_t>(first));
}

void ClothWorld::update_constraint_stiffness() {
  const float h = static_cast<float>(options_.frame_dt_s / options_.substeps);
  const float inv_h2 = 1.f / (h * h);
  for (auto& c : constraints_) {
    const float w = inv_mass_[static_cast<std::size_t>(c.a)] + inv_mass_[static_cast<std::size_t>(c.b)];
    c.k = w == 0.f ? 0.f : 1.f / (w + c.compliance * inv_h2);
  }
  // Groups of four consecutive constraints on eight distinct particles (see substep).
  sweep_group_free_ = distinct_groups_of_four(constraints_.size(), [&](std::size_t k) {
    return std::pair<int, int>(constraints_[k].a, constraints_[k].b);
  });
  stiffness_stale_ = false;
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
  // The pair (i, j > i) is excluded when j is in i's list (the seam sharing above is not
  // symmetric). Store that relation symmetrically, so the pair search may test a pair from
  // either end.
  std::vector<std::vector<int>> sym(x_.size());
  for (std::size_t i = 0; i < x_.size(); ++i)
    for (int j : excluded_[i])
      if (static_cast<std::size_t>(j) > i) {
        sym[i].push_back(j);
        sym[static_cast<std::size_t>(j)].push_back(static_cast<int>(i));
      }
  excluded_ = std::move(sym);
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

// ---- Collision candidates (Verlet lists on a uniform grid) ------------------------------------

float ClothWorld::relative_motion(const std::vector<Eigen::Vector3f>& x_ref) const {
  // Verlet list with a skin s: the pairs within d + s stay complete while no two particles have
  // approached by more than s since the list was built, which holds while the two largest
  // |Δx_i - mean Δx| sum to at most s (|Δx_i - Δx_j| <= |Δx_i - m| + |Δx_j - m| for any m;
  // a garment falling or carried as a whole needs no rebuild).
  const std::size_t n = x_.size();
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += x_[i] - x_ref[i];
  mean /= static_cast<float>(n);
  float first2 = 0, second2 = 0;  // the two largest squared deviations
  for (std::size_t i = 0; i < n; ++i) {
    const float e2 = (x_[i] - x_ref[i] - mean).squaredNorm();
    if (e2 > second2) {
      second2 = std::min(e2, first2);
      first2 = std::max(e2, first2);
    }
  }
  return std::sqrt(first2) + std::sqrt(second2);
}

void ClothWorld::update_contact_pairs() {
  if (!options_.self_collision || x_.size() < 2) {
    candidates_.clear();
    near_pairs_.clear();
    return;
  }
  const float d = static_cast<float>(collision_distance_);
  const float skin_far = kFarSkin * d, skin_near = kNearSkin * d;
  // The near list is filtered from the far one, so the far list must hold every pair within
  // d + skin_near whenever the near list is rebuilt. The near list is rebuilt once particles have
  // approached by more than skin_near since its last build, and also on the far schedule: once they
  // have approached by more than skin_far - skin_near since the schedule's last point. The far list
  // built at that point is complete until the next one. A far list kept from before is checked at
  // each rebuild of the near list (by all particles, or by garment: see far_list_holds_by_garment)
  // and searched again only when it may have become incomplete. A near list filtered from any
  // complete far list is the same (the pairs within reach, in (i, j) order), so the results do not
  // depend on when the far list was searched.
  const float slack = skin_far - skin_near;
  const bool fresh = x_at_far_schedule_.size() != x_.size() || x_at_candidates_.size() != x_.size();
  const bool schedule = fresh || relative_motion(x_at_far_schedule_) > slack;
  if (!schedule && !(relative_motion(x_at_near_) > skin_near)) return;
  if (schedule) {
    x_at_far_schedule_ = x_;
    far_at_schedule_ = false;
  }
  if (fresh || (!far_at_schedule_ && relative_motion(x_at_candidates_) > slack &&
                !far_list_holds_by_garment(d, skin_far, skin_near))) {
    find_collision_candidates(d + skin_far);
    far_at_schedule_ = schedule;
  }
  filter_near_pairs(d + skin_near);
}

bool ClothWorld::far_list_holds_by_garment(float d, float skin_far, float skin_near) {
  // The far list holds every pair that was within d + skin_far when it was built, and a pair (i of
  // garment A, j of B) was then at least the gap between A's and B's boxes apart. It can have come
  // within d + skin_near only if it approached by more than max(gap, d + skin_far) - (d + skin_near),
  // and |Δx_i - Δx_j| <= |Δx_i - m_A| + |m_A - m_B| + |Δx_j - m_B| with m_A, m_B the garments' mean
  // motions; pairs within one garment as in relative_motion. So a garment carried or falling far
  // from the others, while the rest lies still, needs no rebuild. False also when anything is not finite.
  const std::size_t G = garments_.size();
  std::vector<Eigen::Vector3f>& mean = motion_mean_;
  std::vector<float>& dev = motion_dev_;  // per garment: the largest and the second largest deviation
  mean.assign(G, Eigen::Vector3f::Zero());
  dev.assign(2 * G, 0.f);
  for (std::size_t g = 0; g < G; ++g) {
    const std::size_t lo = static_cast<std::size_t>(garment_offset_[g]), hi = lo + garments_[g].particle_count();
    for (std::size_t i = lo; i < hi; ++i) mean[g] += x_[i] - x_at_candidates_[i];
    mean[g] /= static_cast<float>(hi - lo);
    float first2 = 0, second2 = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      const float e2 = (x_[i] - x_at_candidates_[i] - mean[g]).squaredNorm();
      if (!(e2 <= second2)) {
        second2 = std::min(e2, first2);
        first2 = std::max(e2, first2);
      }
    }
    dev[2 * g] = std::sqrt(first2);
    dev[2 * g + 1] = std::sqrt(second2);
    if (!(dev[2 * g] + dev[2 * g + 1] <= skin_far - skin_near)) return false;
  }
  for (std::size_t a = 0; a < G; ++a)
    for (std::size_t b = a + 1; b < G; ++b) {
      const bool boxes = (far_box_lo_[a].array() <= far_box_hi_[a].array()).all() &&
                         (far_box_lo_[b].array() <= far_box_hi_[b].array()).all();
      const Eigen::Vector3f gap = (far_box_lo_[b] - far_box_hi_[a]).cwiseMax(far_box_lo_[a] - far_box_hi_[b]).cwiseMax(0.f);
      const float budget = std::max(boxes ? gap.norm() : 0.f, d + skin_far) - (d + skin_near);
      if (!(dev[2 * a] + dev[2 * b] + (mean[a] - mean[b]).norm() <= budget)) return false;
    }
  return true;
}

void ClothWorld::filter_near_pairs(float radius) {
  x_at_near_ = x_;
  const float r2 = radius * radius;
  std::vector<std::pair<int, int>>& kept = near_kept_;
  kept.clear();
  for (const auto& [a, b] : candidates_)
    if ((x_[static_cast<std::size_t>(a)] - x_[static_cast<std::size_t>(b)]).squaredNorm() <= r2) kept.emplace_back(a, b);
  // Interleaved from kSweepStreams contiguous runs of the (i, j)-sorted pairs, as the constraint
  // sweep is (see interleave_constraints): consecutive pairs then rarely share a particle.
  near_pairs_ = interleaved(kept.data(), kept.size());
  // Groups of four consecutive pairs on eight distinct particles (see solve_contacts).
  near_group_free_ = distinct_groups_of_four(near_pairs_.size(), [&](std::size_t k) { return near_pairs_[k]; });
}

void ClothWorld::find_collision_candidates(float radius) {
  candidates_.clear();
  x_at_candidates_ = x_;
  // Each garment's bounding box now (see far_list_holds_by_garment); empty (lo > hi) when it has no finite particle.
  far_box_lo_.assign(garments_.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()));
  far_box_hi_.assign(garments_.size(), Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity()));
  for (std::size_t i = 0; i < x_.size(); ++i)
    if (x_[i].allFinite()) {
      const std::size_t g = static_cast<std::size_t>(garment_of_[i]);
      far_box_lo_[g] = far_box_lo_[g].cwiseMin(x_[i]);
      far_box_hi_[g] = far_box_hi_[g].cwiseMax(x_[i]);
    }
  const std::array<int, 3> dim = sort_particles_into_grid(radius);
  if (dim[0] == 0) return;
  order_candidates(scan_grid_pairs(radius, dim));
}

std::array<int, 3> ClothWorld::sort_particles_into_grid(float radius) {
  const std::size_t n = x_.size();
  // Uniform grid over the bounding box with cells at least `radius` wide, so every pair within
  // the radius lies in the 3 x 3 x 3 cells around a particle. Cells are numbered x fastest, so the
  // three cells of a row are one contiguous run of the cell-sorted particles.
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : x_)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (!(lo.x() <= hi.x())) return {0, 0, 0};  // no finite particle
  float cell_m = radius;
  const std::size_t kMaxCells = std::max<std::size_t>(1u << 16, 16 * n);
  std::array<int, 3> dim{};
  for (;;) {
    for (int k = 0; k < 3; ++k) dim[static_cast<std::size_t>(k)] = static_cast<int>((hi[k] - lo[k]) / cell_m) + 1;
    if (static_cast<std::size_t>(dim[0]) * static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(dim[2]) <= kMaxCells) break;
    cell_m *= 2;  // far-apart garments: coarser cells, still complete
  }
  const float inv = 1.f / cell_m;
  const std::size_t cells = static_cast<std::size_t>(dim[0]) * static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(dim[2]);
  std::vector<int>& cell_start = grid_cell_start_;
  std::vector<int>& sorted = grid_sorted_;
  std::vector<std::array<int, 3>>& cell = grid_cell_;
  std::vector<int>& key = grid_key_;
  cell_start.assign(cells + 1, 0);
  sorted.resize(n);
  cell.resize(n);
  key.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<int, 3> c{0, 0, 0};
    if (x_[i].allFinite())
      for (int k = 0; k < 3; ++k)
        c[static_cast<std::size_t>(k)] = std::min(static_cast<int>((x_[i][k] - lo[k]) * inv), dim[static_cast<std::size_t>(k)] - 1);
    cell[i] = c;
    key[i] = c[0] + dim[0] * (c[1] + dim[1] * c[2]);
    ++cell_start[static_cast<std::size_t>(key[i]) + 1];
  }
  for (std::size_t k = 0; k < cells; ++k) cell_start[k + 1] += cell_start[k];
  {
    std::vector<int>& fill = grid_fill_;
    fill.assign(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted[static_cast<std::size_t>(fill[static_cast<std::size_t>(key[i])]++)] = static_cast<int>(i);
  }
  return dim;
}

std::size_t ClothWorld::scan_grid_pairs(float radius, const std::array<int, 3>& dim) {
  const std::size_t n = x_.size();
  const std::vector<int>& cell_start = grid_cell_start_;
  const std::vector<int>& sorted = grid_sorted_;
  const std::vector<std::array<int, 3>>& cell = grid_cell_;
  // Pairs (i, j > i) within the radius that are not constraint neighbours, in the order of i and
  // then j: the list depends on the state only, not on the grid. Each pair is tested once, from
  // the particle that comes first in cell order, over half the 3 x 3 x 3 stencil: the rest of its
  // own row (later particles of its cell and the cell at x + 1), the row at y + 1 and the three
  // rows at z + 1. The hits are then put in (i, j) order (order_candidates).
  std::vector<Eigen::Vector3f>& xs = grid_x_;
  xs.resize(n);
  for (std::size_t s = 0; s < n; ++s) xs[s] = x_[static_cast<std::size_t>(sorted[s])];
  // Excluded partners are marked per particle (mark[q] == p), so the scan drops them at once;
  // excluded_ is symmetric, so the mark of either particle of a pair decides.
  std::vector<std::pair<int, int>>& raw = grid_pairs_;
  std::vector<int>& mark = grid_mark_;
  mark.assign(n, -1);
  const float r2 = radius * radius;
  std::size_t count = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const int p = sorted[s];
    for (int e : excluded_[static_cast<std::size_t>(p)]) mark[static_cast<std::size_t>(e)] = p;
    const Eigen::Vector3f xi = xs[s];
    auto scan = [&](int s_begin, int s_end) {
      if (s_end <= s_begin) return;
      if (raw.size() < count + static_cast<std::size_t>(s_end - s_begin))
        raw.resize(2 * (count + static_cast<std::size_t>(s_end - s_begin)));
      for (int t = s_begin; t < s_end; ++t) {
        // Branch-free: which pairs qualify is unpredictable, so write always and advance on a hit.
        const int q = sorted[static_cast<std::size_t>(t)];
        const bool hit = ((xs[static_cast<std::size_t>(t)] - xi).squaredNorm() <= r2) & (mark[static_cast<std::size_t>(q)] != p);
        raw[count] = {std::min(p, q), std::max(p, q)};
        count += hit;
      }
    };
    const auto& c = cell[static_cast<std::size_t>(p)];
    const int x0 = std::max(c[0] - 1, 0), x1 = std::min(c[0] + 1, dim[0] - 1);
    auto row_of = [&](int y, int z) {
      return static_cast<std::size_t>(dim[0]) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(z));
    };
    scan(static_cast<int>(s) + 1, cell_start[row_of(c[1], c[2]) + static_cast<std::size_t>(x1) + 1]);
    if (c[1] + 1 < dim[1]) {
      const std::size_t row = row_of(c[1] + 1, c[2]);
      scan(cell_start[row + static_cast<std::size_t>(x0)], cell_start[row + static_cast<std::size_t>(x1) + 1]);
    }
    if (c[2] + 1 < dim[2])
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dim[1] - 1); ++y) {
        const std::size_t row = row_of(y, c[2] + 1);
        scan(cell_start[row + static_cast<std::size_t>(x0)], cell_start[row + static_cast<std::size_t>(x1) + 1]);
      }
  }
  return count;
}

void ClothWorld::order_candidates(std::size_t count) {
  // Two stable counting sorts, by j and then by i, give the (i, j) order (the pairs are distinct).
  const std::size_t n = x_.size();
  std::vector<int>& first = grid_found_;
  std::vector<int>& fill = grid_fill_;
  auto counting_sort = [&](const std::pair<int, int>* in, std::pair<int, int>* out, auto key) {
    first.assign(n + 1, 0);
    for (std::size_t k = 0; k < count; ++k) ++first[static_cast<std::size_t>(key(in[k])) + 1];
    for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
    fill.assign(first.begin(), first.end() - 1);
    for (std::size_t k = 0; k < count; ++k) out[fill[static_cast<std::size_t>(key(in[k]))]++] = in[k];
  };
  grid_pairs_by_j_.resize(count);
  candidates_.resize(count);
  counting_sort(grid_pairs_.data(), grid_pairs_by_j_.data(), [](const std::pair<int, int>& p) { return p.second; });
  counting_sort(grid_pairs_by_j_.data(), candidates_.data(), [](const std::pair<int, int>& p) { return p.first; });
}

// ---- Time stepping ----------------------------------------------------------------------------

void ClothWorld::step_frame() {
  const int S = options_.substeps;
  const float h = static_cast<float>(options_.frame_dt_s / S);
  std::vector<Eigen::Isometry3d> start(grasps_.size());
  for (std::size_t k = 0; k < grasps_.size(); ++k) start[k] = grasps_[k].pose;
  for (int s = 0; s < S; ++s) {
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
  const float vmax2 = vmax * vmax;
  // Predict: v += h g; v *= exp(-c h); x_prev = x; x += h v  [Macklin16 Alg. 1]
  for (std::size_t i = 0; i < n; ++i) {
    x_prev_[i] = x_[i];
    if (inv_mass_[i] == 0.f) continue;
    Eigen::Vector3f v = (v_[i] + h * g) * damp;
    const float sp2 = v.squaredNorm();
    if (sp2 > vmax2) v *= vmax / std::sqrt(sp2);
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
  // (λ restarts at 0 every substep, so Δλ needs no accumulated λ; k = 1 / (w_a + w_b + α̃).)
  if (stiffness_stale_) update_constraint_stiffness();
  Eigen::Vector3f* x = x_.data();
  const float* w = inv_mass_.data();
  auto project = [x, w](const Constraint& c) {
    if (c.k == 0.f) return;
    const std::size_t a = static_cast<std::size_t>(c.a), b = static_cast<std::size_t>(c.b);
    const Eigen::Vector3f dvec = x[a] - x[b];
    const float len = dvec.norm();
    if (len < 1e-9f) return;
    const float s = -(len - c.rest) * c.k / len;  // Δλ / |x_a - x_b|
    x[a] += (w[a] * s) * dvec;
    x[b] -= (w[b] * s) * dvec;
  };
  std::size_t ci = 0;
#ifdef __SSE2__
  // Four consecutive constraints come from four different runs (interleave_constraints). When
  // they touch eight distinct particles their sequential updates are independent, so they are
  // evaluated side by side with the same IEEE operations (bit-identical to the sequential sweep);
  // a group that shares a particle is swept one by one.
  for (; ci + 4 <= constraints_.size(); ci += 4) {
    const Constraint* c = &constraints_[ci];
    if (!sweep_group_free_[ci / 4]) {
      for (int l = 0; l < 4; ++l) project(c[l]);
      continue;
    }
    const Eigen::Vector3f &a0 = x[c[0].a], &a1 = x[c[1].a], &a2 = x[c[2].a], &a3 = x[c[3].a];
    const Eigen::Vector3f &b0 = x[c[0].b], &b1 = x[c[1].b], &b2 = x[c[2].b], &b3 = x[c[3].b];
    const __m128 dx = _mm_sub_ps(_mm_setr_ps(a0.x(), a1.x(), a2.x(), a3.x()), _mm_setr_ps(b0.x(), b1.x(), b2.x(), b3.x()));
    const __m128 dy = _mm_sub_ps(_mm_setr_ps(a0.y(), a1.y(), a2.y(), a3.y()), _mm_setr_ps(b0.y(), b1.y(), b2.y(), b3.y()));
    const __m128 dz = _mm_sub_ps(_mm_setr_ps(a0.z(), a1.z(), a2.z(), a3.z()), _mm_setr_ps(b0.z(), b1.z(), b2.z(), b3.z()));
    const __m128 d2 = _mm_add_ps(_mm_mul_ps(dx, dx), _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));  // Eigen order
    const __m128 len = _mm_sqrt_ps(d2);
    const __m128 rest = _mm_setr_ps(c[0].rest, c[1].rest, c[2].rest, c[3].rest);
    const __m128 k = _mm_setr_ps(c[0].k, c[1].k, c[2].k, c[3].k);
    const __m128 neg = _mm_xor_ps(_mm_sub_ps(len, rest), _mm_set1_ps(-0.f));
    const __m128 s = _mm_div_ps(_mm_mul_ps(neg, k), len);
    const int skip = _mm_movemask_ps(_mm_or_ps(_mm_cmpeq_ps(k, _mm_setzero_ps()), _mm_cmplt_ps(len, _mm_set1_ps(1e-9f))));
    const __m128 fa = _mm_mul_ps(_mm_setr_ps(w[c[0].a], w[c[1].a], w[c[2].a], w[c[3].a]), s);
    const __m128 fb = _mm_mul_ps(_mm_setr_ps(w[c[0].b], w[c[1].b], w[c[2].b], w[c[3].b]), s);
    alignas(16) float ax[4], ay[4], az[4], bx[4], by[4], bz[4];
    _mm_store_ps(ax, _mm_mul_ps(fa, dx));
    _mm_store_ps(ay, _mm_mul_ps(fa, dy));
    _mm_store_ps(az, _mm_mul_ps(fa, dz));
    _mm_store_ps(bx, _mm_mul_ps(fb, dx));
    _mm_store_ps(by, _mm_mul_ps(fb, dy));
    _mm_store_ps(bz, _mm_mul_ps(fb, dz));
    for (int l = 0; l < 4; ++l) {
      if (skip & (1 << l)) continue;
      Eigen::Vector3f& xa = x[c[l].a];
      Eigen::Vector3f& xb = x[c[l].b];
      xa.x() += ax[l], xa.y() += ay[l], xa.z() += az[l];
      xb.x() -= bx[l], xb.y() -= by[l], xb.z() -= bz[l];
    }
  }
#endif
  for (; ci < constraints_.size(); ++ci) project(constraints_[ci]);
  update_contact_pairs();
  solve_contacts();
  if (options_.layer_thickness_m > 0 && options_.self_collision) update_triangle_contacts();
  for (std::size_t i = 0; i < n; ++i) apply_table(static_cast<int>(i), x_prev_[i]);
  if (basket_)
    for (std::size_t i = 0; i < n; ++i) apply_basket(static_cast<int>(i));
  const float inv_h = 1.f / h;
  for (std::size_t i = 0; i < n; ++i) v_[i] = (x_[i] - x_prev_[i]) * inv_h;
}

namespace {

/// One substep's particle-particle contacts [Macklin14 §4.4, §5, Eq. 24-25] on the world's arrays.
struct ContactSolver {
  std::vector<Eigen::Vector3f>& x;
  std::vector<Eigen::Vector3f>& x_prev;
  const std::vector<float>& inv_mass;
  float d, d2_max, mu;

  void one(int a, int b) const {
    const std::size_t i = static_cast<std::size_t>(a), j = static_cast<std::size_t>(b);
    const float wi = inv_mass[i], wj = inv_mass[j];
    const float w = wi + wj;
    if (w == 0.f) return;
    const Eigen::Vector3f dvec = x[i] - x[j];
    const float d2 = dvec.squaredNorm();
    if (d2 >= d2_max || d2 < 1e-14f) return;
    const float len = std::sqrt(d2);
    const Eigen::Vector3f nrm = dvec * (1.f / len);
    const float pen = d - len;
    const float si = wi / w, sj = wj / w;
    // Non-penetration: C = |x_i - x_j| - d >= 0  [Macklin14 §5]
    x[i] += si * pen * nrm;
    x[j] -= sj * pen * nrm;
    // Pre-stabilisation [Macklin14 §4.4]: the part of the push that only removes penetration
    // already present before this substep moves x_prev too, so it adds no velocity (otherwise
    // resolving old overlap launches particles, v = Δx / h with a tiny h).
    const float dp2 = (x_prev[i] - x_prev[j]).squaredNorm();
    const float pen_old = dp2 < d2_max ? std::min(pen, d - std::sqrt(dp2)) : 0.f;
    if (pen_old > 0.f) {
      x_prev[i] += si * pen_old * nrm;
      x_prev[j] -= sj * pen_old * nrm;
    }
    // Friction on the relative tangential displacement of this substep, limited by μ · penetration
    // [Macklin14 Eq. 24-25].
    Eigen::Vector3f rel = (x[i] - x_prev[i]) - (x[j] - x_prev[j]);
    rel -= rel.dot(nrm) * nrm;
    const float rl = rel.norm();
    if (rl > 0.f) {
      const float k = std::min(1.f, mu * pen / rl);
      x[i] -= si * k * rel;
      x[j] += sj * k * rel;
    }
  }

#ifdef __SSE2__
  /// Four lanes of 3-vectors, and the operations one() uses, in its order (Eigen's dot: x + (y + z)).
  struct V3 {
    __m128 x, y, z;
  };
  static V3 gather(const std::vector<Eigen::Vector3f>& v, const int* id) {
    const Eigen::Vector3f &p0 = v[static_cast<std::size_t>(id[0])], &p1 = v[static_cast<std::size_t>(id[1])],
                          &p2 = v[static_cast<std::size_t>(id[2])], &p3 = v[static_cast<std::size_t>(id[3])];
    return V3{_mm_setr_ps(p0.x(), p1.x(), p2.x(), p3.x()), _mm_setr_ps(p0.y(), p1.y(), p2.y(), p3.y()),
              _mm_setr_ps(p0.z(), p1.z(), p2.z(), p3.z())};
  }
  static void scatter(std::vector<Eigen::Vector3f>& v, const int* id, const V3& q, int mask) {
    alignas(16) float qx[4], qy[4], qz[4];
    _mm_store_ps(qx, q.x);
    _mm_store_ps(qy, q.y);
    _mm_store_ps(qz, q.z);
    for (int l = 0; l < 4; ++l)
      if (mask & (1 << l)) v[static_cast<std::size_t>(id[l])] = Eigen::Vector3f(qx[l], qy[l], qz[l]);
  }
  static V3 mul(__m128 s, const V3& q) { return V3{_mm_mul_ps(s, q.x), _mm_mul_ps(s, q.y), _mm_mul_ps(s, q.z)}; }
  static V3 add(const V3& p, const V3& q) { return V3{_mm_add_ps(p.x, q.x), _mm_add_ps(p.y, q.y), _mm_add_ps(p.z, q.z)}; }
  static V3 sub(const V3& p, const V3& q) { return V3{_mm_sub_ps(p.x, q.x), _mm_sub_ps(p.y, q.y), _mm_sub_ps(p.z, q.z)}; }
  static __m128 dot(const V3& p, const V3& q) {
    return _mm_add_ps(_mm_mul_ps(p.x, q.x), _mm_add_ps(_mm_mul_ps(p.y, q.y), _mm_mul_ps(p.z, q.z)));
  }
  static V3 select(__m128 m, const V3& p, const V3& q) {  // m ? p : q
    return V3{_mm_or_ps(_mm_and_ps(m, p.x), _mm_andnot_ps(m, q.x)), _mm_or_ps(_mm_and_ps(m, p.y), _mm_andnot_ps(m, q.y)),
              _mm_or_ps(_mm_and_ps(m, p.z), _mm_andnot_ps(m, q.z))};
  }

  /// Four pairs on eight distinct particles side by side: the same IEEE operations in the same order as one()
  /// (bit-identical), so the pairs' independent updates overlap.
  void four(const std::pair<int, int>* pr) const {
    const __m128 vd = _mm_set1_ps(d), vd2 = _mm_set1_ps(d2_max), vmu = _mm_set1_ps(mu), one_ = _mm_set1_ps(1.f);
    const __m128 zero = _mm_setzero_ps(), tiny = _mm_set1_ps(1e-14f);
    const int ia[4] = {pr[0].first, pr[1].first, pr[2].first, pr[3].first};
    const int ib[4] = {pr[0].second, pr[1].second, pr[2].second, pr[3].second};
    const __m128 wi = _mm_setr_ps(inv_mass[static_cast<std::size_t>(ia[0])], inv_mass[static_cast<std::size_t>(ia[1])],
                                  inv_mass[static_cast<std::size_t>(ia[2])], inv_mass[static_cast<std::size_t>(ia[3])]);
    const __m128 wj = _mm_setr_ps(inv_mass[static_cast<std::size_t>(ib[0])], inv_mass[static_cast<std::size_t>(ib[1])],
                                  inv_mass[static_cast<std::size_t>(ib[2])], inv_mass[static_cast<std::size_t>(ib[3])]);
    const __m128 w = _mm_add_ps(wi, wj);
    V3 xi = gather(x, ia), xj = gather(x, ib);
    const V3 dvec = sub(xi, xj);
    const __m128 d2 = dot(dvec, dvec);
    const __m128 act = _mm_and_ps(_mm_cmpneq_ps(w, zero), _mm_and_ps(_mm_cmpnge_ps(d2, vd2), _mm_cmpnlt_ps(d2, tiny)));
    const int mask = _mm_movemask_ps(act);
    if (mask == 0) return;
    const __m128 len = _mm_sqrt_ps(d2);
    const V3 nrm = mul(_mm_div_ps(one_, len), dvec);
    const __m128 pen = _mm_sub_ps(vd, len);
    const __m128 si = _mm_div_ps(wi, w), sj = _mm_div_ps(wj, w);
    xi = add(xi, mul(_mm_mul_ps(si, pen), nrm));
    xj = sub(xj, mul(_mm_mul_ps(sj, pen), nrm));
    V3 pi_ = gather(x_prev, ia), pj_ = gather(x_prev, ib);
    const __m128 dp2 = dot(sub(pi_, pj_), sub(pi_, pj_));
    const __m128 pen_old = _mm_and_ps(_mm_cmplt_ps(dp2, vd2), _mm_min_ps(_mm_sub_ps(vd, _mm_sqrt_ps(dp2)), pen));
    const __m128 po = _mm_cmpgt_ps(pen_old, zero);
    pi_ = select(po, add(pi_, mul(_mm_mul_ps(si, pen_old), nrm)), pi_);
    pj_ = select(po, sub(pj_, mul(_mm_mul_ps(sj, pen_old), nrm)), pj_);
    V3 rel = sub(sub(xi, pi_), sub(xj, pj_));
    rel = sub(rel, mul(dot(rel, nrm), nrm));
    const __m128 rl = _mm_sqrt_ps(dot(rel, rel));
    const __m128 fr = _mm_cmpgt_ps(rl, zero);
    const __m128 k = _mm_min_ps(_mm_div_ps(_mm_mul_ps(vmu, pen), rl), one_);
    xi = select(fr, sub(xi, mul(_mm_mul_ps(si, k), rel)), xi);
    xj = select(fr, add(xj, mul(_mm_mul_ps(sj, k), rel)), xj);
    scatter(x, ia, xi, mask);
    scatter(x, ib, xj, mask);
    scatter(x_prev, ia, pi_, mask);
    scatter(x_prev, ib, pj_, mask);
  }
#endif
};

}  // namespace

void ClothWorld::solve_contacts() {
  if (near_pairs_.empty()) return;
  const float d = static_cast<float>(collision_distance_);
  const ContactSolver solver{x_, x_prev_, inv_mass_, d, d * d, static_cast<float>(options_.self_friction)};
  std::size_t pi = 0;
#ifdef __SSE2__
  // As in the constraint sweep: a group of four consecutive pairs on eight distinct particles is solved side by
  // side; other groups one by one.
  for (; pi + 4 <= near_pairs_.size(); pi += 4) {
    const std::pair<int, int>* pr = &near_pairs_[pi];
    if (near_group_free_[pi / 4]) {
      solver.four(pr);
    } else {
      for (int l = 0; l < 4; ++l) solver.one(pr[l].first, pr[l].second);
    }
  }
#endif
  for (; pi < near_pairs_.size(); ++pi) solver.one(near_pairs_[pi].first, near_pairs_[pi].second);
}

// ---- Thin layers: particle-triangle contact -----------------------------------------------------
//
// [Bridson02] R. Bridson, R. Fedkiw, J. Anderson, "Robust Treatment of Collisions, Contact and Friction for Cloth
//   Animation", SIGGRAPH 2002: cloth keeps a thickness from every triangle it does not belong to (proximity, §7.2),
//   here solved as a position-based contact inside the substep [Macklin14 §5]. Instead of their continuous collision
//   test, each particle-triangle pair remembers the side of the triangle the particle is on while it is clear of the
//   triangle (outside its prism or farther than the list's reach) and keeps it there, so a particle that crossed the
//   triangle within a substep is pushed back to its own side.

namespace {

/// Parameters (s, u) in [0, 1]² of the nearest points p0 + s (p1 - p0) and q0 + u (q1 - q0) of two segments
/// [Ericson, Real-Time Collision Detection, §5.1.9].
std::pair<float, float> closest_on_segments(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& q0,
                                            const Eigen::Vector3f& q1) {
  const Eigen::Vector3f d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const float a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
  constexpr float kTiny = 1e-14f;
  if (a <= kTiny && e <= kTiny) return {0.f, 0.f};
  if (a <= kTiny) return {0.f, std::clamp(f / e, 0.f, 1.f)};
  const float c = d1.dot(r);
  if (e <= kTiny) return {std::clamp(-c / a, 0.f, 1.f), 0.f};
  const float b = d1.dot(d2), den = a * e - b * b;
  float s = den > kTiny * a * e ? std::clamp((b * f - c * e) / den, 0.f, 1.f) : 0.f;
  float u = (b * s + f) / e;
  if (u < 0.f) {
    u = 0.f;
    s = std::clamp(-c / a, 0.f, 1.f);
  } else if (u > 1.f) {
    u = 1.f;
    s = std::clamp((b - c) / a, 0.f, 1.f);
  }
  return {s, u};
}

float point_triangle_distance2(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                               const Eigen::Vector3f& c) {
  const Eigen::Vector3f l = core::closest_barycentric(p, a, b, c);
  return (p - (l[0] * a + l[1] * b + l[2] * c)).squaredNorm();
}

}  // namespace

void ClothWorld::update_triangle_contacts() {
  // Verlet list: the pairs (particle, triangle) within thickness + skin stay complete while no particle has
  // moved by more than the skin relative to any triangle's vertex, which relative_motion bounds (a point of a
  // triangle moves no more than the farthest of its vertices).
  const float t = static_cast<float>(options_.layer_thickness_m);
  if (x_at_tri_.size() != x_.size() || relative_motion(x_at_tri_) > triangle_skin_) find_triangle_contacts(t + triangle_skin_);
  solve_triangle_contacts();
  if (options_.layer_edge_contacts) solve_edge_contacts();
}

bool ClothWorld::build_layer_grid(float radius) {
  const std::size_t n = x_.size();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const auto& p : x_)
    if (p.allFinite()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (!(lo.x() <= hi.x())) return false;
  float cell_m = std::max(2 * radius, static_cast<float>(garments_.front().rest_spacing_m));
  const std::size_t kMaxCells = std::max<std::size_t>(1u << 16, 16 * n);
  std::array<int, 3>& dim = tri_grid_dim_;
  for (;;) {
    for (int k = 0; k < 3; ++k) dim[static_cast<std::size_t>(k)] = static_cast<int>((hi[k] - lo[k]) / cell_m) + 1;
    if (static_cast<std::size_t>(dim[0]) * static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(dim[2]) <= kMaxCells) break;
    cell_m *= 2;
  }
  tri_grid_lo_ = lo;
  tri_grid_inv_ = 1.f / cell_m;
  const std::size_t cells = static_cast<std::size_t>(dim[0]) * static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(dim[2]);
  auto cell_of = [&](float v, int k) {
    return std::min(std::max(static_cast<int>((v - lo[k]) * tri_grid_inv_), 0), dim[static_cast<std::size_t>(k)] - 1);
  };
  std::vector<int>& start = tri_cell_start_;
  std::vector<int>& key = tri_key_;
  start.assign(cells + 1, 0);
  key.assign(n, -1);
  tri_sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!x_[i].allFinite()) continue;
    key[i] = cell_of(x_[i].x(), 0) + dim[0] * (cell_of(x_[i].y(), 1) + dim[1] * cell_of(x_[i].z(), 2));
    ++start[static_cast<std::size_t>(key[i]) + 1];
  }
  for (std::size_t k = 0; k < cells; ++k) start[k + 1] += start[k];
  std::vector<int>& fill = tri_count_;
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (key[i] >= 0) tri_sorted_[static_cast<std::size_t>(fill[static_cast<std::size_t>(key[i])]++)] = static_cast<int>(i);
  return true;
}

template <class F>
void ClothWorld::for_particles_in_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, F&& f) const {
  const std::array<int, 3>& dim = tri_grid_dim_;
  auto cell_of = [&](float v, int k) {
    return std::min(std::max(static_cast<int>((v - tri_grid_lo_[k]) * tri_grid_inv_), 0),
                    dim[static_cast<std::size_t>(k)] - 1);
  };
  const int x0 = cell_of(lo.x(), 0), x1 = cell_of(hi.x(), 0), y0 = cell_of(lo.y(), 1), y1 = cell_of(hi.y(), 1),
            z0 = cell_of(lo.z(), 2), z1 = cell_of(hi.z(), 2);
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(dim[0]) *
                              (static_cast<std::size_t>(y) + static_cast<std::size_t>(dim[1]) * static_cast<std::size_t>(z));
      for (int s = tri_cell_start_[row + static_cast<std::size_t>(x0)];
           s < tri_cell_start_[row + static_cast<std::size_t>(x1) + 1]; ++s) {
        const int q = tri_sorted_[static_cast<std::size_t>(s)];
        const Eigen::Vector3f& xq = x_[static_cast<std::size_t>(q)];
        if ((xq.array() < lo.array()).any() || (xq.array() > hi.array()).any()) continue;
        f(q);
      }
    }
}

void ClothWorld::find_triangle_contacts(float radius) {
  x_at_tri_ = x_;
  const std::size_t n = x_.size();
  std::vector<TriangleContact>& found = tri_found_;
  found.clear();
  // A uniform grid of the particles with cells of a rest spacing (at least 2 radius); each triangle's box grown by
  // the radius visits the cells it overlaps and keeps the particles within the radius of the triangle.
  if (!build_layer_grid(radius)) {
    tri_contacts_.clear();
    edge_contacts_.clear();
    return;
  }
  const float r2 = radius * radius;
  for (std::size_t ti = 0; ti < triangles_.size(); ++ti) {
    const std::array<int, 3>& f = triangles_[ti];
    const Eigen::Vector3f &a = x_[static_cast<std::size_t>(f[0])], &b = x_[static_cast<std::size_t>(f[1])],
                          &c = x_[static_cast<std::size_t>(f[2])];
    if (!(a.allFinite() && b.allFinite() && c.allFinite())) continue;
    const Eigen::Vector3f blo = a.cwiseMin(b).cwiseMin(c).array() - radius, bhi = a.cwiseMax(b).cwiseMax(c).array() + radius;
    // The particles of the triangle and their seam partners (which lie a thickness from it by construction).
    int own[6] = {f[0], f[1], f[2], -2, -2, -2};
    for (int k = 0; k < 3; ++k) {
      const int m = seam_mate_[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])];
      if (m >= 0) own[3 + k] = m;
    }
    for_particles_in_box(blo, bhi, [&](int q) {
      if (q == own[0] || q == own[1] || q == own[2] || q == own[3] || q == own[4] || q == own[5]) return;
      if (point_triangle_distance2(x_[static_cast<std::size_t>(q)], a, b, c) > r2) return;
      found.push_back({q, static_cast<int>(ti), 0.f});
    });
  }
  // Into (p, tri) order: a stable counting sort by particle of the pairs found in triangle order.
  std::vector<int>& first = tri_count_;
  first.assign(n + 1, 0);
  for (const auto& e : found) ++first[static_cast<std::size_t>(e.p) + 1];
  for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  std::vector<TriangleContact>& by_p = tri_by_p_;
  by_p.resize(found.size());
  for (const auto& e : found) by_p[static_cast<std::size_t>(first[static_cast<std::size_t>(e.p)]++)] = e;
  // Sides: a pair already in the list keeps the side it keeps to; a new pair takes the side its particle was on at
  // the start of this substep.
  std::size_t o = 0;
  for (auto& e : by_p) {
    while (o < tri_contacts_.size() &&
           (tri_contacts_[o].p < e.p || (tri_contacts_[o].p == e.p && tri_contacts_[o].tri < e.tri)))
      ++o;
    if (o < tri_contacts_.size() && tri_contacts_[o].p == e.p && tri_contacts_[o].tri == e.tri) {
      e.side = tri_contacts_[o].side;
      continue;
    }
    const std::array<int, 3>& f = triangles_[static_cast<std::size_t>(e.tri)];
    const Eigen::Vector3f &a = x_prev_[static_cast<std::size_t>(f[0])], &b = x_prev_[static_cast<std::size_t>(f[1])],
                          &c = x_prev_[static_cast<std::size_t>(f[2])];
    e.side = (x_prev_[static_cast<std::size_t>(e.p)] - a).dot((b - a).cross(c - a)) >= 0 ? 1.f : -1.f;
  }
  std::swap(tri_contacts_, by_p);
  if (options_.layer_edge_contacts) find_edge_contacts(radius);
}

void ClothWorld::find_edge_contacts(float radius) {
  // Open border edges near other edges: an edge within the radius of an open edge has a particle within the radius
  // plus half the longest edge of it, so the particles in that box bring every candidate.
  const float r2 = radius * radius;
  float half_len = 0;
  for (const auto& ed : edges_)
    half_len = std::max(half_len, 0.5f * (x_[static_cast<std::size_t>(ed[0])] - x_[static_cast<std::size_t>(ed[1])]).norm());
  std::vector<EdgeContact>& ef = edge_found_;
  ef.clear();
  edge_mark_.assign(edges_.size(), -1);
  for (int oi : open_edges_) {
    const std::array<int, 2>& eo = edges_[static_cast<std::size_t>(oi)];
    const Eigen::Vector3f &a = x_[static_cast<std::size_t>(eo[0])], &b = x_[static_cast<std::size_t>(eo[1])];
    if (!(a.allFinite() && b.allFinite()) || !std::isfinite(half_len)) continue;
    const float grow = radius + half_len;
    const Eigen::Vector3f blo = a.cwiseMin(b).array() - grow, bhi = a.cwiseMax(b).array() + grow;
    const int own[4] = {eo[0], eo[1], seam_mate_[static_cast<std::size_t>(eo[0])], seam_mate_[static_cast<std::size_t>(eo[1])]};
    for_particles_in_box(blo, bhi, [&](int q) {
      for (int k = edge_start_[static_cast<std::size_t>(q)]; k < edge_start_[static_cast<std::size_t>(q) + 1]; ++k) {
        const int j = edge_list_[static_cast<std::size_t>(k)];
        if (edge_mark_[static_cast<std::size_t>(j)] == oi) continue;
        edge_mark_[static_cast<std::size_t>(j)] = oi;
        if (j == oi || (edge_open_[static_cast<std::size_t>(j)] && j < oi)) continue;  // an open pair once
        const std::array<int, 2>& e2 = edges_[static_cast<std::size_t>(j)];
        bool shared = false;
        for (int v : own) shared |= v == e2[0] || v == e2[1];
        if (shared) continue;
        const Eigen::Vector3f &c = x_[static_cast<std::size_t>(e2[0])], &d = x_[static_cast<std::size_t>(e2[1])];
        const auto [su, sv] = closest_on_segments(a, b, c, d);
        if (((a + su * (b - a)) - (c + sv * (d - c))).squaredNorm() > r2) continue;
        ef.push_back({oi, j, Eigen::Vector3f::Zero()});
      }
    });
  }
  std::sort(ef.begin(), ef.end(), [](const EdgeContact& l, const EdgeContact& r) {
    return l.open < r.open || (l.open == r.open && l.other < r.other);
  });
  // Directions: a pair already in the list keeps its own; a new pair takes the one at the start of this substep.
  std::size_t oe = 0;
  for (auto& e : ef) {
    while (oe < edge_contacts_.size() && (edge_contacts_[oe].open < e.open ||
                                          (edge_contacts_[oe].open == e.open && edge_contacts_[oe].other < e.other)))
      ++oe;
    if (oe < edge_contacts_.size() && edge_contacts_[oe].open == e.open && edge_contacts_[oe].other == e.other) {
      e.n = edge_contacts_[oe].n;
      continue;
    }
    const std::array<int, 2>&e1 = edges_[static_cast<std::size_t>(e.open)], &e2 = edges_[static_cast<std::size_t>(e.other)];
    for (const std::vector<Eigen::Vector3f>* xs : {&x_prev_, &x_}) {
      const Eigen::Vector3f &a = (*xs)[static_cast<std::size_t>(e1[0])], &b = (*xs)[static_cast<std::size_t>(e1[1])],
                            &c = (*xs)[static_cast<std::size_t>(e2[0])], &d = (*xs)[static_cast<std::size_t>(e2[1])];
      const auto [su, sv] = closest_on_segments(a, b, c, d);
      const Eigen::Vector3f v = (a + su * (b - a)) - (c + sv * (d - c));
      if (v.norm() > 1e-9f) {
        e.n = v.normalized();
        break;
      }
    }
  }
  std::swap(edge_contacts_, ef);
}

void ClothWorld::rebuild_edges() {
  std::map<std::pair<int, int>, int> faces_of;
  for (const auto& f : triangles_)
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
      ++faces_of[{std::min(a, b), std::max(a, b)}];
    }
  edges_.clear();
  edge_open_.clear();
  open_edges_.clear();
  for (const auto& [e, count] : faces_of) {
    const bool sewn = seam_mate_[static_cast<std::size_t>(e.first)] >= 0 && seam_mate_[static_cast<std::size_t>(e.second)] >= 0;
    if (count == 1 && !sewn) open_edges_.push_back(static_cast<int>(edges_.size()));
    edge_open_.push_back(count == 1 && !sewn);
    edges_.push_back({e.first, e.second});
  }
  edge_start_.assign(x_.size() + 1, 0);
  for (const auto& e : edges_) ++edge_start_[static_cast<std::size_t>(e[0]) + 1], ++edge_start_[static_cast<std::size_t>(e[1]) + 1];
  for (std::size_t i = 0; i < x_.size(); ++i) edge_start_[i + 1] += edge_start_[i];
  edge_list_.resize(2 * edges_.size());
  std::vector<int> fill(edge_start_.begin(), edge_start_.end() - 1);
  for (std::size_t k = 0; k < edges_.size(); ++k)
    for (int v : edges_[k]) edge_list_[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int>(k);
  edge_contacts_.clear();
}

void ClothWorld::solve_edge_contacts() {
  // Two edges keep the thickness t between their nearest points, the open one on side n of the other; n follows
  // the edges while they are apart by more than t and is kept while they are nearer (so edges that crossed within a
  // substep go back) [Bridson02 §7.2, edge-edge proximity].
  const float t = static_cast<float>(options_.layer_thickness_m);
  Eigen::Vector3f* x = x_.data();
  Eigen::Vector3f* xp = x_prev_.data();
  const float* w = inv_mass_.data();
  for (EdgeContact& e : edge_contacts_) {
    const std::array<int, 2>&e1 = edges_[static_cast<std::size_t>(e.open)], &e2 = edges_[static_cast<std::size_t>(e.other)];
    const std::size_t ia = static_cast<std::size_t>(e1[0]), ib = static_cast<std::size_t>(e1[1]);
    const std::size_t ic = static_cast<std::size_t>(e2[0]), id = static_cast<std::size_t>(e2[1]);
    const auto [su, sv] = closest_on_segments(x[ia], x[ib], x[ic], x[id]);
    const Eigen::Vector3f v = (x[ia] + su * (x[ib] - x[ia])) - (x[ic] + sv * (x[id] - x[ic]));
    const float dist = v.norm();
    if (dist >= t) {
      if (dist > 0) e.n = v * (1.f / dist);  // apart: the side it is on is its own
      continue;
    }
    const float pen = t - v.dot(e.n);
    if (pen <= 0) continue;
    const float la = 1 - su, lb = su, lc = 1 - sv, ld = sv;
    const float W = la * la * w[ia] + lb * lb * w[ib] + lc * lc * w[ic] + ld * ld * w[id];
    if (W == 0.f) continue;
    const float ka = la * w[ia] / W, kb = lb * w[ib] / W, kc = lc * w[ic] / W, kd = ld * w[id] / W;
    x[ia] += (ka * pen) * e.n;
    x[ib] += (kb * pen) * e.n;
    x[ic] -= (kc * pen) * e.n;
    x[id] -= (kd * pen) * e.n;
    const Eigen::Vector3f vp = (xp[ia] + su * (xp[ib] - xp[ia])) - (xp[ic] + sv * (xp[id] - xp[ic]));
    const float pen_old = std::min(pen, t - vp.dot(e.n));
    if (pen_old > 0.f) {
      xp[ia] += (ka * pen_old) * e.n;
      xp[ib] += (kb * pen_old) * e.n;
      xp[ic] -= (kc * pen_old) * e.n;
      xp[id] -= (kd * pen_old) * e.n;
    }
  }
}

void ClothWorld::solve_triangle_contacts() {
  // Each triangle is thick: the particle keeps the thickness t from its nearest point q. Over the triangle's
  // interior (q inside it) the push is along the normal toward the particle's own side, whichever side it is on now
  // (so a particle that crossed within the substep goes back); over an edge or a corner it is along p - q. The side
  // is the particle's own while it is farther than t from the triangle, and kept while it is nearer.
  const float t = static_cast<float>(options_.layer_thickness_m);
  const float reach = t + triangle_skin_;
  const float mu = static_cast<float>(options_.self_friction);
  Eigen::Vector3f* x = x_.data();
  Eigen::Vector3f* xp = x_prev_.data();
  const float* w = inv_mass_.data();
  for (TriangleContact& e : tri_contacts_) {
    const std::size_t p = static_cast<std::size_t>(e.p);
    const std::array<int, 3>& f = triangles_[static_cast<std::size_t>(e.tri)];
    const std::size_t ia = static_cast<std::size_t>(f[0]), ib = static_cast<std::size_t>(f[1]), ic = static_cast<std::size_t>(f[2]);
    const Eigen::Vector3f &xa = x[ia], &xb = x[ib], &xc = x[ic];
    Eigen::Vector3f nrm = (xb - xa).cross(xc - xa);
    const float n2 = nrm.squaredNorm();
    if (!(n2 > 1e-16f)) continue;
    nrm *= 1.f / std::sqrt(n2);
    const float s = (x[p] - xa).dot(nrm);
    if (std::abs(s) > reach) {
      e.side = s >= 0 ? 1.f : -1.f;  // far from the plane: the side it is on is its own
      continue;
    }
    if (e.side * s >= t) continue;  // on its own side, a thickness from the plane: clear, and its side stays
    const Eigen::Vector3f l = core::closest_barycentric(x[p], xa, xb, xc);
    const Eigen::Vector3f q = l[0] * xa + l[1] * xb + l[2] * xc;
    const bool interior = l.minCoeff() > 0.f;
    Eigen::Vector3f dir;
    float pen;
    if (interior) {
      dir = e.side * nrm;
      pen = t - e.side * s;  // C = side · s - t >= 0
    } else {
      const Eigen::Vector3f dq = x[p] - q;
      const float dist = dq.norm();
      if (dist >= t) {
        e.side = s >= 0 ? 1.f : -1.f;  // clear of the triangle
        continue;
      }
      if (!(dist > 1e-9f)) continue;
      dir = dq * (1.f / dist);
      pen = t - dist;
    }
    if (pen <= 0) {
      if (interior && t - std::abs(s) <= 0) e.side = s >= 0 ? 1.f : -1.f;
      continue;
    }
    const float bu = l[0], bv = l[1], bw = l[2];
    const float W = w[p] + bu * bu * w[ia] + bv * bv * w[ib] + bw * bw * w[ic];
    if (W == 0.f) continue;
    const float kp = w[p] / W, ka = bu * w[ia] / W, kb = bv * w[ib] / W, kc = bw * w[ic] / W;
    x[p] += (kp * pen) * dir;
    x[ia] -= (ka * pen) * dir;
    x[ib] -= (kb * pen) * dir;
    x[ic] -= (kc * pen) * dir;
    // Pre-stabilisation as for particle pairs: the part that only removes penetration present before the substep
    // moves the previous positions too, so it adds no velocity.
    const float s_prev = (xp[p] - (bu * xp[ia] + bv * xp[ib] + bw * xp[ic])).dot(dir);
    const float pen_old = std::min(pen, t - s_prev);
    if (pen_old > 0.f) {
      xp[p] += (kp * pen_old) * dir;
      xp[ia] -= (ka * pen_old) * dir;
      xp[ib] -= (kb * pen_old) * dir;
      xp[ic] -= (kc * pen_old) * dir;
    }
    // Friction on the relative tangential displacement of this substep, at most μ · penetration [Macklin14 Eq. 24].
    Eigen::Vector3f rel = (x[p] - xp[p]) - (bu * (x[ia] - xp[ia]) + bv * (x[ib] - xp[ib]) + bw * (x[ic] - xp[ic]));
    rel -= rel.dot(dir) * dir;
    const float rl = rel.norm();
    if (rl > 0.f) {
      const float k = std::min(1.f, mu * pen / rl);
      x[p] -= (kp * k) * rel;
      x[ia] += (ka * k) * rel;
      x[ib] += (kb * k) * rel;
      x[ic] += (kc * k) * rel;
    }
  }
}

void ClothWorld::set_basket(const std::optional<Basket>& basket) {
  if (basket && !(basket->radius_m > 0 && basket->height_m > 0 && std::isfinite(basket->x_m) &&
                  std::isfinite(basket->y_m)))
    throw Error("ClothWorld::set_basket", "the basket needs a finite axis and radius and height > 0");
  basket_ = basket;
}

void ClothWorld::apply_basket(int idx) {
  const std::size_t i = static_cast<std::size_t>(idx);
  if (inv_mass_[i] == 0.f) return;
  Eigen::Vector3f& x = x_[i];
  if (x.z() > static_cast<float>(basket_->height_m)) return;
  // Inside the wall, one table offset (the cloth's clearance) from it; the wall has no friction.
  const float r = static_cast<float>(basket_->radius_m - options_.table_offset_m);
  const float dx = x.x() - static_cast<float>(basket_->x_m), dy = x.y() - static_cast<float>(basket_->y_m);
  const float d2 = dx * dx + dy * dy;
  if (d2 <= r * r) return;
  const float k = r / std::sqrt(d2);
  x.x() = static_cast<float>(basket_->x_m) + k * dx;
  x.y() = static_cast<float>(basket_->y_m) + k * dy;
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
  // The settle's own damping, if it has one, for the settle alone.
  const double own_damping = options_.damping_per_s;
  if (s.damping_per_s >= 0) options_.damping_per_s = s.damping_per_s;
  while (time_s_ - t0 < s.max_time_s - 1e-9) {
    step_frame();
    res.kinetic_energy_per_particle_j = kinetic_energy_per_particle();
    calm = res.kinetic_energy_per_particle_j < s.kinetic_energy_per_particle_j ? calm + 1 : 0;
    if (calm >= s.calm_frames && time_s_ - t0 >= s.min_time_s) {
      res.settled = true;
      break;
    }
  }
  options_.damping_per_s = own_damping;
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

std::optional<GraspId> ClothWorld::grasp(const Eigen::Vector3d& point_m, double radius_m, double pinch_depth_m) {
  if (!(radius_m > 0)) throw Error("ClothWorld::grasp", "radius must be > 0");
  if (!(pinch_depth_m >= 0)) throw Error("ClothWorld::grasp", "pinch depth must be >= 0");
  const Eigen::Vector3f p = point_m.cast<float>();
  const float r2 = static_cast<float>(radius_m * radius_m);
  Grasp gr;
  gr.active = true;
  gr.pose = Eigen::Isometry3d::Identity();
  gr.pose.translation() = point_m;
  gr.target = gr.pose;
  float lowest = -std::numeric_limits<float>::infinity();  // the lowest particle held: all reached, or the top layer
  if (pinch_depth_m > 0) {
    float top = lowest;
    for (std::size_t i = 0; i < x_.size(); ++i)
      if (held_by_[i] < 0 && (x_[i] - p).squaredNorm() <= r2) top = std::max(top, x_[i].z());
    lowest = top - static_cast<float>(pinch_depth_m);
  }
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (held_by_[i] >= 0) continue;
    if ((x_[i] - p).squaredNorm() <= r2 && x_[i].z() >= lowest) {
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
  stiffness_stale_ = true;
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
  stiffness_stale_ = true;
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

