#pragma once
/// \file cloth_world.hpp
/// The physics world: garments as particle cloth solved with extended position-based dynamics
/// (XPBD, [Macklin16]) in small substeps ([Macklin19]), in the style of NVIDIA FleX as wrapped by
/// SoftGym: stretch, shear and bending distance constraints with compliance, gravity, damping,
/// a finite table (top plane z = 0, a rectangle with edges) with static and dynamic friction,
/// particle-particle self- and garment-garment collision through Verlet pair lists found on a
/// uniform grid, and grippers that attach the particles they actually reach. Optionally thin layers
/// (ClothOptions::layer_thickness_m): cloth-cloth contact between particles and triangles at a thickness
/// that does not depend on the particle spacing.
///
/// Units: metres, seconds, kilograms. World frame: z up, table top at z = 0.
/// Deterministic: single-threaded, fixed iteration orders; the same calls give the same bytes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/mesh.hpp"
#include "clothsense/simulation/garment.hpp"

namespace clothsense::simulation {

/// Material and solver parameters. Defaults look like cotton jersey.
struct ClothOptions {
  double mass_per_area_kg_m2 = 0.15;     ///< areal density of one fabric layer [kg/m²] (cotton t-shirt ≈ 0.15)
  double stretch_compliance = 1e-7;      ///< XPBD compliance of structural edges [m/N]; 0 = inextensible
  double shear_compliance = 1e-5;        ///< compliance of the cell diagonals [m/N]
  double bend_compliance = 5e-3;         ///< compliance of the skip-one (bending) edges [m/N]
  double seam_compliance = 1e-7;         ///< compliance of the seams joining front and back [m/N]
  double gravity_m_s2 = 9.81;            ///< along -z
  double damping_per_s = 2.0;            ///< velocity damping rate (air drag): v *= exp(-damping dt)
  double frame_dt_s = 1.0 / 60.0;        ///< one frame [s]
  int substeps = 16;                     ///< XPBD substeps per frame (one constraint pass each)
  double collision_distance_m = 0;       ///< particle-particle distance (≈ thickness); 0 = 1.0 × rest spacing
  /// Thin layers [m]: > 0 = cloth-cloth contact at this thickness a layer, whatever the particle spacing: a particle
  /// is kept this far from every triangle it does not belong to (vertex-triangle proximity, on the side it came
  /// from), particles this far from each other, seams this long; 0 = particle-particle contact at
  /// collision_distance_m alone (cloth one particle spacing thick). Exclusive with collision_distance_m.
  double layer_thickness_m = 0;
  /// Thin layers: also keep the thickness between each open border edge (not along a seam) and the edges near it
  /// (edge-edge proximity), which stops borders slipping through cloth between particles; about doubles the cost.
  bool layer_edge_contacts = false;
  double table_offset_m = 0.002;         ///< particles rest this far above the table top [m]
  double static_friction = 0.6;          ///< table: static coefficient μ_s
  double dynamic_friction = 0.45;        ///< table: dynamic coefficient μ_k
  double self_friction = 0.3;            ///< particle-particle dynamic coefficient
  bool self_collision = true;            ///< collide non-neighbouring particles (same and other garments)
  double max_speed_m_s = 8.0;            ///< velocity clamp (stability) [m/s]
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// The table: top face at z = 0 over the rectangle [x_min, x_max] × [y_min, y_max], a box of
/// `height_m` down to the floor at z = -height_m. Cloth can slide over an edge and hang down.
struct Table {
  double x_min = -0.8, x_max = 0.8;   ///< [m]
  double y_min = -0.6, y_max = 0.6;   ///< [m]
  double height_m = 0.75;             ///< floor at z = -height_m
  bool contains_xy(double x, double y) const { return x >= x_min && x <= x_max && y >= y_min && y <= y_max; }
};

/// A laundry basket's wall standing on the table: a vertical cylinder (no bottom: the table is its floor) that
/// keeps cloth inside it below its rim. Lifting the basket off (ClothWorld::set_basket with nullopt) lets the heap
/// inside slump onto the table.
struct Basket {
  double x_m = 0, y_m = 0;   ///< axis [m]
  double radius_m = 0.2;     ///< inner radius [m]
  double height_m = 0.4;     ///< rim above the table top [m]
};

/// When a settle stops.
struct SettleOptions {
  double kinetic_energy_per_particle_j = 2e-7;  ///< threshold on ½ m v² averaged over free particles [J]
  int calm_frames = 10;                          ///< consecutive frames below the threshold
  double max_time_s = 6.0;                       ///< time cap [s]
  double min_time_s = 0.1;                       ///< never stop before this [s]
  /// Air damping while settling [1/s] (v *= exp(-damping dt), as ClothOptions::damping_per_s); < 0 = the cloth's
  /// own. The state at rest does not depend on it; a larger one only ends the swinging sooner.
  double damping_per_s = -1;
};
struct SettleResult {
  bool settled = false;              ///< false = stopped by the time cap
  double simulated_s = 0;            ///< time simulated by this call [s]
  double kinetic_energy_per_particle_j = 0;  ///< at the end
};

/// A gripper: a rigid frame with the particles it attached (held kinematically).
using GraspId = int;

class ClothWorld {
 public:
  explicit ClothWorld(const ClothOptions& options = {}, const Table& table = {});

  /// Adds a garment with its particles at `positions` (world frame, one per particle) and zero
  /// velocity. Returns its index. Throws clothsense::Error on a size mismatch.
  int add_garment(Garment garment, const std::vector<Eigen::Vector3f>& positions);
  /// Adds a garment in its canonical flat pose transformed by `T_world_garment`.
  int add_garment(Garment garment, const Eigen::Isometry3d& T_world_garment = Eigen::Isometry3d::Identity());

  int garment_count() const { return static_cast<int>(garments_.size()); }
  const Garment& garment(int i) const;
  /// Current particle positions of garment i (world frame) [m].
  std::vector<Eigen::Vector3f> garment_positions(int i) const;
  /// Sets positions of garment i (and zero velocity). Throws on a size mismatch.
  void set_garment_positions(int i, const std::vector<Eigen::Vector3f>& positions);
  /// Current mesh of garment i: particle positions (world frame), faces, uvs, area-weighted normals.
  core::Mesh garment_mesh(int i) const;
  const cv::Mat& garment_texture(int i) const;
  const Table& table() const { return table_; }
  const ClothOptions& options() const { return options_; }

  /// Advances one frame (options.frame_dt_s). Grippers move toward their targets during it.
  void step_frame();
  /// Advances by `duration_s`, rounded up to whole frames.
  void simulate(double duration_s);
  /// Runs frames until the kinetic energy per free particle stays below the threshold.
  SettleResult settle(const SettleOptions& settle = {});
  double time_s() const { return time_s_; }

  /// ½ m v² averaged over particles that are not held [J].
  double kinetic_energy_per_particle() const;
  /// Total kinetic + gravitational potential energy (z relative to the table top) [J].
  double total_energy() const;

  /// Stands a basket wall on the table (cloth below its rim is kept inside it), or lifts it off (nullopt).
  void set_basket(const std::optional<Basket>& basket);
  const std::optional<Basket>& basket() const { return basket_; }

  // ---- Grippers ----------------------------------------------------------------------------
  /// Closes a gripper at `point_m`: attaches every particle within `radius_m` of it (any garment).
  /// nullopt when no particle was reached (a gripper closed above the cloth grasps nothing).
  /// `pinch_depth_m` > 0: only the reached particles no lower than this below the highest reached one (a gripper
  /// pinching the top layer, as at a free corner); 0 = all reached.
  std::optional<GraspId> grasp(const Eigen::Vector3d& point_m, double radius_m = 0.02, double pinch_depth_m = 0);
  /// Attaches exactly the listed particles of garment `garment` with the gripper frame at `point_m`.
  GraspId grasp_particles(int garment, const std::vector<int>& particles, const Eigen::Vector3d& point_m);
  /// Sets where the gripper is at the end of the next frame (it moves there linearly during it,
  /// rotation interpolated). For smooth motion, call once per frame with nearby poses.
  void set_grasp_pose(GraspId id, const Eigen::Isometry3d& T_world_gripper);
  /// Current gripper pose (translation = grasp point, initially identity rotation).
  Eigen::Isometry3d grasp_pose(GraspId id) const;
  /// Moves the gripper in a straight line to `target_m` at `speed_m_s`, simulating as it goes.
  void move_grasp(GraspId id, const Eigen::Vector3d& target_m, double speed_m_s = 0.3);
  /// Rotates the gripper about the world vertical through it by `angle_rad` at `angular_speed_rad_s`.
  void rotate_grasp(GraspId id, double angle_rad, double angular_speed_rad_s = 1.5);
  /// Opens the gripper: its particles become free again (with the gripper's velocity).
  void release(GraspId id);
  void release_all();
  bool grasp_active(GraspId id) const;
  /// Number of particles held by the gripper (0 after release).
  int grasp_size(GraspId id) const;
  /// (garment, particle) pairs held by the gripper.
  std::vector<std::pair<int, int>> grasped_particles(GraspId id) const;

  // ---- Diagnostics -------------------------------------------------------------------------
  std::size_t particle_count() const { return x_.size(); }
  /// True if any position or velocity is NaN or infinite.
  bool has_non_finite() const;
  /// Lowest z of any particle above the table rectangle (the table's own constraint) [m].
  double min_height_over_table() const;
  /// Collision distance in use [m].
  double collision_distance() const { return collision_distance_; }

 private:
  struct Constraint {
    int a, b;
    float rest, compliance;
    float k;   ///< 1 / (w_a + w_b + compliance / h²) for the substep h; 0 = both ends pinned
  };
  struct Grasp {
    bool active = false;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    std::vector<int> particles;                 ///< global indices
    std::vector<Eigen::Vector3f> local;         ///< offsets in the gripper frame
  };
  /// Pins the grasp's particles (infinite mass, at rest) and stores it; returns its id.
  GraspId attach(Grasp grasp);
  void rebuild_neighbour_exclusion();
  /// Interleaves constraints [first, end) (one garment's) so that neighbours in the sweep rarely share a particle.
  void interleave_constraints(std::size_t first);
  /// Recomputes every Constraint::k (after inverse masses changed).
  void update_constraint_stiffness();
  /// The two largest |(x_i - x_ref_i) - mean| over all particles, summed: how far any two
  /// particles may have approached each other since `x_ref` [m].
  float relative_motion(const std::vector<Eigen::Vector3f>& x_ref) const;
  /// True when the far list is still complete by garment: each garment's own motion since the build within the
  /// skin, and every two garments still farther apart than their gap then allows (see the definition).
  bool far_list_holds_by_garment(float d, float skin_far, float skin_near);
  /// Brings the far and near pair lists up to date for the current positions.
  void update_contact_pairs();
  /// Far list: all non-neighbour pairs within `radius` [m], from a uniform grid.
  void find_collision_candidates(float radius);
  /// find_collision_candidates' steps: the particles sorted into a uniform grid of cells ≥ radius (returns its
  /// size, {0, 0, 0} when no particle is finite); the pairs within radius found in the grid (returns how many are in
  /// grid_pairs_); those put into candidates_ in (i, j) order.
  std::array<int, 3> sort_particles_into_grid(float radius);
  std::size_t scan_grid_pairs(float radius, const std::array<int, 3>& dim);
  void order_candidates(std::size_t count);
  /// Near list: the far pairs within `radius` [m] (the ones the contact solve reads).
  void filter_near_pairs(float radius);
  void substep(float h);
  void apply_table(int i, const Eigen::Vector3f& x_prev);
  void apply_basket(int i);
  void solve_contacts();
  /// Thin layers: brings the particle-triangle list up to date (rebuilt once particles have moved by more than its
  /// skin relative to each other since it was built) and solves its contacts.
  void update_triangle_contacts();
  void find_triangle_contacts(float radius);
  /// Thin layers: sorts the particles into a uniform grid of cells of at least 2 radius (and a rest spacing) for
  /// for_particles_in_box; false when no particle is finite.
  bool build_layer_grid(float radius);
  /// Calls f(q) for every particle q of the layer grid inside the box [lo, hi].
  template <class F>
  void for_particles_in_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, F&& f) const;
  /// Thin layers: the open border edges near other edges, within `radius` (after build_layer_grid).
  void find_edge_contacts(float radius);
  void solve_triangle_contacts();
  /// Thin layers: the edges, each particle's edges and the open border edges, after a garment was added.
  void rebuild_edges();
  void solve_edge_contacts();

  ClothOptions options_;
  Table table_;
  std::optional<Basket> basket_;
  /// Verlet-list skins as fractions of the collision distance: the far list (grid search) is
  /// rebuilt rarely, the near list (filtered from it every few substeps) is what contacts read.
  static constexpr float kFarSkin = 1.0f, kNearSkin = 0.25f;
  double collision_distance_ = 0.016;
  double time_s_ = 0;
  std::vector<Garment> garments_;
  std::vector<int> garment_offset_;   ///< first global particle index of each garment
  std::vector<int> garment_of_;       ///< garment of each global particle
  std::vector<Eigen::Vector3f> x_, v_, x_prev_, x_frame_start_;
  std::vector<float> inv_mass_, mass_;
  std::vector<int> held_by_;          ///< grasp id holding each particle or -1
  std::vector<Constraint> constraints_;
  std::vector<std::uint8_t> sweep_group_free_;  ///< per group of 4 constraints: no shared particle
  bool stiffness_stale_ = true;       ///< Constraint::k needs update_constraint_stiffness()
  std::vector<std::pair<int, int>> seam_pairs_;  ///< global indices
  std::vector<std::vector<int>> excluded_;  ///< per particle: partners of the pairs that never collide (symmetric)
  std::vector<std::pair<int, int>> candidates_;   ///< far list, sorted by (i, j)
  std::vector<std::pair<int, int>> near_pairs_;   ///< near list: candidates_ within reach, interleaved
  std::vector<std::uint8_t> near_group_free_;   ///< per group of 4 near pairs: no shared particle
  std::vector<std::pair<int, int>> near_kept_;    // filter buffer (reused)
  std::vector<Eigen::Vector3f> x_at_candidates_, x_at_near_;    // positions when each list was built
  std::vector<Eigen::Vector3f> x_at_far_schedule_;              // positions at the far schedule's last point
  bool far_at_schedule_ = false;      ///< the far list was searched at the far schedule's last point
  std::vector<Eigen::Vector3f> far_box_lo_, far_box_hi_;        // per garment: its bounding box when the far list was built
  std::vector<Eigen::Vector3f> motion_mean_;                    // far_list_holds_by_garment buffers (reused)
  std::vector<float> motion_dev_;
  std::vector<int> grid_cell_start_, grid_sorted_, grid_fill_, grid_found_, grid_key_, grid_mark_;   // grid buffers (reused)
  std::vector<std::array<int, 3>> grid_cell_;
  std::vector<std::pair<int, int>> grid_pairs_, grid_pairs_by_j_;
  std::vector<Eigen::Vector3f> grid_x_;
  std::vector<Grasp> grasps_;
  // Thin layers (layer_thickness_m > 0).
  struct TriangleContact {
    int p, tri;     ///< global particle, index into triangles_
    float side;     ///< +1 / -1: the side of the triangle's plane (normal (b - a) x (c - a)) the particle keeps to
  };
  std::vector<std::array<int, 3>> triangles_;     ///< every garment's faces, global particle indices
  std::vector<int> seam_mate_;                    ///< per particle: its seam partner or -1
  float triangle_skin_ = 0;                       ///< skin of the particle-triangle list [m]
  std::vector<TriangleContact> tri_contacts_, tri_found_, tri_by_p_;  ///< the list (sorted by (p, tri)), buffers
  std::vector<Eigen::Vector3f> x_at_tri_;         ///< positions when the list was built
  /// An open border edge near another edge (found with the particle-triangle list): the edges keep the thickness
  /// apart, the first on side n of the second (n the direction between their nearest points while they were apart).
  struct EdgeContact {
    int open, other;     ///< indices into edges_
    Eigen::Vector3f n;   ///< unit, from the other edge toward the open one
  };
  std::vector<std::array<int, 2>> edges_;         ///< every garment's unique edges, global particle indices
  std::vector<std::uint8_t> edge_open_;           ///< per edge: on one face only and not along a seam
  std::vector<int> open_edges_;                   ///< indices of the open edges
  std::vector<int> edge_start_, edge_list_;       ///< per particle: its edges (CSR)
  std::vector<EdgeContact> edge_contacts_, edge_found_;
  std::vector<int> edge_mark_;
  std::vector<int> tri_cell_start_, tri_sorted_, tri_key_, tri_count_;   // grid buffers (reused)
  Eigen::Vector3f tri_grid_lo_ = Eigen::Vector3f::Zero();  ///< the layer grid: its corner, cells per axis, 1 / cell
  std::array<int, 3> tri_grid_dim_{};
  float tri_grid_inv_ = 0;
};

}  // namespace clothsense::simulation
