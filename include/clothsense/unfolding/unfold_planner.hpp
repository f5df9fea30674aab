#pragma once
/// \file unfold_planner.hpp
/// The two-phase unfolding planner of [Diss ch. 4]: from a height image to the next pull.
///
/// Phase 1 [Diss §4.2, App. A.4 step 1]: for d = 0°, 45°, …, 315° (counter-clockwise, 0° toward the
/// image bottom [Diss §4.4.1]) take the cloth boundary point at angle d from the centroid, the corner
/// nearest to it, grasp there and pull outward along d.
/// Phase 2 [Diss §4.3, App. A.4 step 2]: peak ridge, corners, discontinuities, continuity, the
/// corners on the peak's surface C_C, then grasp one of them (a seeded choice) and pull away from or
/// toward the centroid.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/unfolding/discontinuity.hpp"
#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/mask_corners.hpp"
#include "clothsense/unfolding/peak_ridge.hpp"

namespace clothsense::unfolding {

/// How step six picks the pull direction. [Diss §4.3.6]: "if |{(x, y): C_C(x, y) = 1}| [equals the
/// corners on the peak] region surface, then the cloth is pulled away from the centroid. Otherwise,
/// the cloth is assumed to contain a fold, and ... pulled toward the centroid"; App. A.4: "decided on
/// whether all of the corner locations are located on the peak region".
enum class DirectionRule {
  /// [Diss App. A.4] reading (default): away when every corner of C_L is on the peak's surface
  /// (C_C = C_L: one continuous surface, no fold), toward/over the centroid otherwise (some corner
  /// lies on another fold).
  kAllCornersOnPeakSurface,
  /// The literal reading of "all of C_C lies on the peak region": away when every corner of C_C is
  /// on the peak ridge P_R itself, toward/over the centroid otherwise.
  kCandidatesOnPeakRidge,
};

const char* to_string(DirectionRule rule);

/// Which planner plans the pulls after phase 1 (plan_next).
enum class Planner {
  kDiss,  ///< [Diss §4.3]'s six steps (plan_phase2), after [Diss §4.2]'s phase 1
  /// Beyond [Diss] (issue 19), the default: open the largest flap across its fold line (plan_flap,
  /// flap_planner.hpp), [Diss]'s phase-2 pull where none meets the outline; no phase 1.
  kFlap,
};
const char* to_string(Planner planner);

/// Every threshold of the planner. [Diss]'s values are the defaults where it gives one.
struct UnfoldOptions {
  /// The planner: the flap planner, the best measured (docs/results.md, unfolding; seed 2, which its design never
  /// saw: 58 of 60 episodes reach 95 % flat in a median 6 pulls, [Diss]'s 48 in 7); diss() sets [Diss]'s.
  Planner planner = Planner::kFlap;
  // --- step one, [Diss §4.3.1, Eq. 4.1]
  double peak_fraction = 0.9;  ///< P_R: E >= peak_fraction · max E [Diss Eq. 4.1]
  // --- step two, [Diss §4.3.2]
  MaskCornerOptions corners;   ///< Harris on the binary mask (parameters ours: [Diss] gives none)
  // --- step three, [Diss §4.3.3, Eq. 4.2]
  /// th of B_3x3 / B_5x5. [Diss] gives th = 5 in the units of its simulated depth image; we read them
  /// as millimetres (with its mu = 20 they keep the ratio mu/th = 4): 5 mm.
  double discontinuity_th_m = 0.005;
  /// Gaussian smoothing of E before step three [px]; 0 = none ([Diss]: its simulated image was clean).
  /// Departure from Diss §4.3.3 when > 0: sensor noise otherwise fills D_C with speckle. In [0, 50].
  double height_smoothing_sigma_px = 0.0;
  // --- step five, [Diss §4.3.5, Eq. 4.3]
  /// A corner is on C_P (C_C = C_L ∩ C_P) when a C_P pixel lies within this radius of it [px]. Ours:
  /// a Harris corner sits on the outline, which is itself a discontinuity of a raised region.
  double corner_match_radius_px = 4.0;
  // --- step six, [Diss §4.3.6]
  DirectionRule direction_rule = DirectionRule::kAllCornersOnPeakSurface;
  /// Pull length away from the centroid (phase 1 and phase 2 "away") [m]. [Diss] gives none; ours:
  /// a sixth of a 30 cm washcloth.
  double away_distance_m = 0.05;
  /// Pull toward/over the centroid: the grasp point moves this fraction of its distance to the
  /// cloth centroid (1 = onto the centroid; 2 = mirrored through it). [Diss] gives none.
  double toward_fraction = 1.0;
  /// Height the grasped point is lifted to before it is moved [m] ([Diss Fig. 4.13] "a predefined height").
  double lift_height_m = 0.05;
  /// Optional workspace: a rectangle of the table (world x, y) [m] the pull's target must stay in; a pull
  /// that would end outside it is shortened. Not in [Diss]; off by default. The experiment sets it
  /// to the table minus a margin, so that outward pulls do not drag the cloth off the table.
  bool clip_to_workspace = false;
  double workspace_x_min_m = -0.5, workspace_x_max_m = 0.5;
  double workspace_y_min_m = -0.3, workspace_y_max_m = 0.3;
  // --- phase 1, [Diss §4.2]
  double phase1_step_deg = 45.0;  ///< d step [Diss §4.2: "d is set to be 45"]
  // --- flatness, [Diss Eq. 4.4]
  /// mu of PC_flat. [Diss] gives mu = 20 in its depth units; ours in metres, see flatness defaults in
  /// the experiment (half way between one and two cloth layers of the simulated washcloth).
  double pc_flat_mu_m = 0.008;
  /// Beyond [Diss] (the flap planner's second layer): the raised threshold is min(pc_flat_mu_m, fold_layer_ratio · b),
  /// b = the cloth's single-layer height (the 25th percentile of E on the cloth), so that a thin real cloth (a 2 mm
  /// layer, its fold at 4 mm) shows its fold; 0 = pc_flat_mu_m alone. Unused by [Diss]'s planner.
  double fold_layer_ratio = 1.5;

  std::optional<std::string> validate() const;

  /// The `diss` preset: [Diss ch. 4]'s planner, every departure above off (no height smoothing, no workspace
  /// clipping; the thresholds [Diss] does not give are ours, as documented).
  static UnfoldOptions diss();
};

enum class PullPhase { kPhase1, kPhase2 };

/// The next pull: where to grasp, which way, how far.
struct PullAction {
  PullPhase phase = PullPhase::kPhase1;
  cv::Point grasp_px{0, 0};                   ///< grasp pixel (x, y), on the cloth [px]
  Eigen::Vector3d grasp_point_m{0, 0, 0};     ///< world point of the cloth surface there [m]
  double direction_rad = 0;                   ///< image angle, 0 = toward the bottom, counter-clockwise [rad]
  cv::Point2d direction_px{0, 1};             ///< unit image direction (x, y)
  Eigen::Vector3d direction_world{0, -1, 0};  ///< unit horizontal world direction
  double distance_m = 0;                      ///< horizontal pull length [m]
  Eigen::Vector3d target_point_m{0, 0, 0};    ///< where the grasped point is put down (z = its grasp height) [m]
  cv::Point2d target_px{0, 0};                ///< the target's pixel [px]
  double lift_height_m = 0;                   ///< lift before the move [m]
  bool toward_centroid = false;               ///< pulled toward/over the centroid (else away from it)
  int direction_index = -1;                   ///< phase 1: which of the eight d (0 = 0°); else -1
  int corner_index = -1;                      ///< index into the analysis' corners, -1 = a boundary point
};

/// What the planner saw (phase 2 steps one to five), for overlays and tests.
struct FoldAnalysis {
  cv::Point2d cloth_centroid_px{0, 0};  ///< centroid of the cloth mask [px]
  int cloth_area_px = 0;
  PeakRidge ridge;                  ///< step one
  std::vector<MaskCorner> corners;  ///< step two: C_L
  Discontinuities discontinuities;  ///< step three
  cv::Mat continuity;               ///< step four: C_P (CV_8U)
  std::vector<int> peak_corners;    ///< step five: indices into `corners` of C_C = C_L ∩ C_P
  std::vector<bool> corner_on_ridge;  ///< per corner: within corner_match_radius_px of P_R
};

/// Result of a plan: the pull (nullopt when there is no cloth or nothing to grasp) and why.
struct PlanResult {
  std::optional<PullAction> action;
  FoldAnalysis analysis;
  std::string note;  ///< why there is no action, or which case of step six applied
};

/// Steps one to five of phase 2 on `image`.
FoldAnalysis analyse_folds(const HeightImage& image, const UnfoldOptions& options = {});

/// The phase-1 boundary point at angle d from the centroid: the farthest cloth pixel on the ray
/// from the centroid along image_direction(d). nullopt for an empty cloth.
std::optional<cv::Point> boundary_point(const cv::Mat& cloth_mask, const cv::Point2d& centroid_px, double angle_rad);

/// The eight phase-1 angles in [Diss]'s order: 0, 45, …, 315 degrees, as radians.
std::vector<double> phase1_angles_rad(const UnfoldOptions& options = {});

/// Phase-1 pull number `direction_index` (0..7) [Diss §4.2, App. A.4 step 1].
PlanResult plan_phase1(const HeightImage& image, int direction_index, const UnfoldOptions& options = {});

/// One phase-2 pull [Diss §4.3]; `seed` makes the "arbitrary" choice among C_C reproducible.
PlanResult plan_phase2(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options = {});

/// A pull from `grasp_px` along image angle `direction_rad` by `distance_m` (used by both phases and
/// by the direction experiment of [Diss §4.4.1]); shortened to stay in the workspace when
/// `clip_to_workspace` is set.
PullAction make_pull(const HeightImage& image, cv::Point grasp_px, double direction_rad, double distance_m,
                     const UnfoldOptions& options);

}  // namespace clothsense::unfolding
