#pragma once
/// \file scenes.hpp
/// Seeded scenes on a ClothWorld, each returning the world in its final state: drop, flat,
/// fold_over_edge, place, pile, hang, hold; and pull for unfolding.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/garment.hpp"

namespace clothsense::simulation {

/// How a pile is made. kHeap: the garments are dropped one by one into a laundry basket standing on the table (each
/// hung from a random point and let go 10 cm above the heap in it), then the basket is lifted off and the heap
/// slumps, as an emptied basket's does. kSpread: each garment hangs from one random point and falls drop_height_m
/// onto the pile, spreading over the table.
enum class PileStyle { kHeap, kSpread };

/// Settings shared by every scene.
struct SceneOptions {
  ClothOptions cloth;        ///< material and solver
  Table table;               ///< table rectangle
  SettleOptions settle;      ///< when the final settle stops
  double drop_height_m = 0.35;    ///< height of the lowest particle above the table at release [m]
  double place_speed_m_s = 0.05;  ///< lowering speed of `place` [m/s]
  double grasp_radius_m = 0.02;   ///< gripper radius for scene grasps [m]
  /// hang_scene: air damping of the two settles of the hanging item [1/s] (the first after 0.5 s hanging at the
  /// cloth's own damping); < 0 = the cloth's own (2/s), at which an item dropped from flat swings about 2.5 s before
  /// it is calm. 6/s settles in about a third of the time (1.6 instead of 2.7 s simulated a hang) but moves [Diss]'s
  /// combo A: experiment hanging --seed 1, multi-view 0.90 -> 0.67, single-view image LOO 0.63 -> 0.57.
  double hang_settle_damping_per_s = -1;
  /// How `pile` drops its garments: spread (the default: each hung from one point and dropped from drop_height_m
  /// above the pile) or heaped from a basket. Heaps are as compact as real ones only with thin layers: cloth here is
  /// one particle spacing thick, so a heap of 3 cm cloth slumps to cover about 60 % of its flat area.
  PileStyle pile_style = PileStyle::kSpread;
  double basket_radius_m = 0.2;   ///< heaped piles: inner radius of the basket the garments are dropped into [m]
  double basket_height_m = 0.4;   ///< heaped piles: the basket's rim above the table [m]
  core::ProgressFn progress;      ///< called once per simulated frame (may be empty)
  std::optional<std::string> validate() const;
};

/// The result of a scene: the world in its final state and what was done (for labels.json).
struct Scene {
  std::string name;                            ///< "drop", "flat", ...
  ClothWorld world;
  std::map<std::string, double> parameters;    ///< seeded scene parameters (heights, angles, grasp particle, ...)
  double simulated_s = 0;                      ///< simulated time in all [s]
  bool settled = true;                         ///< false if a settle hit its time cap
};

/// Crumpled drop: held at a random particle, lifted so the lowest point is drop_height_m above the
/// table, let hang still, released [Diss §3.3.2.2] ("dropped on the table in a crumpled position
/// from four random grasp points"; [Diss §4.4.3] "dropping the cloth onto the table from a
/// predefined height").
Scene drop_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// A crumpled drop that stays on the table, as the lying dataset's instances [Diss §3.3.2.2]: a long garment dropped
/// from one point can slide off an edge onto the floor (a dress of 1.1 m did, twice in the 808 drops of the seed-1
/// lying dataset), which no one collecting lying garments would keep. Such a drop is made again from a seed of its
/// own (attempt k: derive_seed(seed, 1000 + k)) until at least half of the garment lies on the table or 8 attempts
/// were made; parameters["drop_attempt"] = k when the kept drop was not the first (the first: drop_scene's bytes).
Scene drop_onto_table_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// Share of garment g's particles that lie on the table: over its rectangle and not fallen below its top (z > -5 cm).
double share_on_table(const ClothWorld& world, int g);
/// Canonical flat pose [Diss §3.3.2.2] ("laid flat on a table in a canonical position"), seeded
/// position and rotation about the vertical, settled.
Scene flat_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// Slid across a table corner so it folds on itself [Diss §4.4.3] ("sliding the article across
/// the corner of the table and allowing it to fold on top of itself"): lowered flat so that a part
/// hangs beyond the corner, then dragged back onto the table from the held far side.
Scene fold_over_edge_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// Folded in half: laid on the table (seeded position and yaw as in flat_scene) with the half of the pattern right of
/// the fold line (the particle column nearest the pattern's x = 0) turned over it through a half-circle crease of
/// 3 cm radius and laid back flat 6 cm above the other half, onto which it falls and settles: two layers one on the
/// other (for a towel, category cloth; two-layer garments give four). Their gap is fold_layer_gap.
Scene fold_half_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// Folded twice: laid flat (seeded position and yaw as in flat_scene), then folded over a line across the pattern's
/// x axis (about through its middle: a seeded offset of up to 15 % of the width and a tilt of up to 0.2 rad, a
/// seeded side turned over), settled, and folded again over a line across the first (through the folded cloth's
/// centroid, offset up to 15 % of the height), settled. Each fold turns the side's particles over the line through
/// a half-circle crease (fold_half_scene's, radius max(1 cm, one rest spacing)) onto the stack, where they fall
/// and settle: a washcloth ends in up to four layers, a T-shirt in up to eight.
Scene fold_twice_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// Crumpled: laid flat (seeded as in flat_scene), then four random particles (with their seam partners) taken one by
/// one to one point above the cloth's middle (0.6 times its longer side plus 5-15 cm: the bunch hangs clear of the
/// table), as a hand gathers cloth, then held as one bunch, lowered onto the table at 4 x place_speed_m_s and let go
/// there; the cloth settles in a heap. Unlike drop_scene's hanging drop from one point, the cloth ends gathered on itself in many layers.
Scene crumple_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// How far the folded half of fold_half_scene lies above the other: for every particle right of the fold line by at
/// least `crease_margin_m` and a rest spacing inside the outline, its height above the surface of the half left of
/// the line under it (the highest triangle of that half below it, seen from above; particles with none are skipped;
/// a particle that went through the lower half reads a negative gap).
struct LayerGap {
  double median_m = 0;   ///< [m]
  double p95_m = 0;      ///< 95th percentile [m]
  double min_m = 0;      ///< [m]
  int samples = 0;       ///< particles measured
};
/// The default margin leaves out the crease, which stands in a loop about 6 cm high at a 2 cm spacing (the skip-one
/// bending constraints allow no tighter a fold under the cloth's own weight) and takes about 20 cm of the flap.
LayerGap fold_layer_gap(const ClothWorld& world, int garment = 0, double crease_margin_m = 0.2);

/// Slowly placed [Diss §4.4.3] ("slowly placed on the table from the same position as the dropped
/// cloth"): held at a random particle at the drop height, lowered at place_speed_m_s until it
/// touches, released.
Scene place_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {});
/// N garments dropped one after another on one spot, heaped or spread (SceneOptions::pile_style).
Scene pile_scene(const std::vector<Garment>& garments, std::uint64_t seed, const SceneOptions& options = {});

/// How the garments of a world lie seen from above, on a grid of cells (a cell counts for a garment when its centre
/// is under one of the garment's triangles).
struct PileFootprint {
  double covered_m2 = 0;  ///< area under at least one garment [m²]
  double flat_m2 = 0;     ///< the garments' own footprints laid flat (canonical pose), summed [m²]
  int max_stacked = 0;    ///< the most garments over one cell
  /// covered_m2 / flat_m2: 1 for flat garments side by side, lower the more they heap.
  double covered_fraction() const { return flat_m2 > 0 ? covered_m2 / flat_m2 : 0.0; }
};
/// The footprint of every garment of `world` on cells of cell_m (> 0).
PileFootprint pile_footprint(const ClothWorld& world, double cell_m = 0.01);

/// A hanging garment seen from two orthogonal directions [Diss §3.3.1]: held at one random
/// particle in the air (clear of table and floor), settled; then rotated 90° about the vertical
/// axis through the gripper and settled again.
struct HangResult {
  Scene first;       ///< settled hanging pose ("frontal view")
  Scene rotated;     ///< after the 90° rotation ("side view")
  int grasp_particle = -1;             ///< index of the held particle
  Eigen::Vector3d grasp_point_m{0, 0, 0};  ///< gripper position
};
HangResult hang_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {},
                      double hang_height_m = 1.2);

/// One of the two hands of `hold`: a capsule (a skin-coloured finger/hand) the renderer can draw.
struct HandPose {
  Eigen::Isometry3d T_world_hand = Eigen::Isometry3d::Identity();  ///< origin = grasp point, capsule along +x of the hand
  double radius_m = 0.025;   ///< capsule radius [m]
  double length_m = 0.09;    ///< capsule segment length [m]
  bool holding = true;       ///< false while released
  /// The capsule's two end points in the world frame (origin and origin + length · x axis).
  std::array<Eigen::Vector3d, 2> segment() const;
};
/// One keyframe of `hold`.
struct HoldKeyframe {
  double t_s = 0;                              ///< [s]
  std::string phase;                           ///< "translate", "scale", "in_plane", "out_of_plane", "regrasp"
  std::vector<Eigen::Vector3f> positions;      ///< particle positions (world frame) [m]
  std::array<HandPose, 2> hands;               ///< 0 = left top corner, 1 = right top corner
};
struct HoldOptions {
  Eigen::Vector3d camera_position_m{0.0, -1.2, 0.9};  ///< the camera the motion is defined against
  double hold_height_m = 0.9;        ///< height of the hands [m]
  double translate_m = 0.15;         ///< side-to-side amplitude [m]
  double scale_m = 0.25;             ///< toward/away-from-camera amplitude [m]
  double in_plane_rad = 0.6;         ///< in-plane rotation amplitude [rad]
  double out_of_plane_rad = 0.7;     ///< out-of-plane rotation amplitude [rad]
  double phase_s = 2.0;              ///< duration of each motion phase [s]
  double keyframe_dt_s = 1.0 / 15;   ///< keyframe spacing [s]
};
/// Two hands hold the top corners and move the garment [Diss §5.5]: translate, scale toward and
/// away from the camera, in-plane rotation, out-of-plane rotation, then one hand releases and
/// regrasps ([Diss §5.5.5]). Returns the keyframes; `scene` ends with both hands holding.
struct HoldResult {
  Scene scene;
  std::vector<HoldKeyframe> keyframes;
  std::array<int, 2> corner_particles{-1, -1};  ///< particles held by hand 0 and hand 1
};
HoldResult hold_scene(const Garment& garment, std::uint64_t seed, const SceneOptions& options = {},
                      const HoldOptions& hold = {});

/// One unfolding pull [Diss ch. 4]: grasp at `grasp_point_m`, lift by `lift_height_m`, move
/// horizontally `distance_m` along `direction` (x, y; normalised here), lower, release, settle.
struct PullOptions {
  double speed_m_s = 0.2;         ///< gripper speed [m/s]
  double grasp_radius_m = 0.02;   ///< [m]
  SettleOptions settle;
};
struct PullResult {
  bool grasped = false;           ///< false: the gripper reached no cloth (nothing moved)
  int grasped_particles = 0;
  SettleResult settle;
};
PullResult pull(ClothWorld& world, const Eigen::Vector3d& grasp_point_m, const Eigen::Vector2d& direction,
                double distance_m, double lift_height_m, const PullOptions& options = {});

/// The scene names of the CLI: drop, flat, fold, fold_half, place, pile, hang, hold.
const std::vector<std::string>& scene_names();

}  // namespace clothsense::simulation
