#pragma once
/// \file pose.hpp
/// `clothsense experiment pose`: [Diss §5.5.6, Table 5.1, Figs. 5.15, 5.16] on the simulated `track` sequences.
///
/// Every sequence of the world's `track` dataset (two hands moving a shirt / pants / shorts / poster: translate,
/// scale, in-plane, out-of-plane, release-and-regrasp; textured and textureless) is tracked with the three
/// energies of Table 5.1 (S+D+C, S+D+B, S+D+C+B), the regrasp sequences also without reinitialisation. The
/// garment is segmented by the graph cut with a skin detector trained on the other articles' frames (never on
/// the scored article). Error of a vertex = distance between its estimate and the true position of the garment
/// point it was placed on in the first frame (the nearest point of the true mesh to the fitted first-frame
/// vertex, carried through the frames by its triangle and barycentric coordinates).
///
/// results: table_5_1 = {"S+D+C"|"S+D+B"|"S+D+C+B": {mse_all_px2, mse_boundary_px2, viewed_pct, rmse_3d_mm}}
/// over the textured shirt sequences without regrasp; sequences = {item id: {variant: {... , lost_frames}}};
/// fps; diss = Table 5.1's numbers.

#include "clothsense/experiments/report.hpp"

namespace clothsense::experiments {

struct PoseExperimentOptions {
  /// Articles of the track dataset (0 = the dataset's default: [Diss §5.5]'s 12, or 2 with --quick). A smaller
  /// full-resolution set fits a short run.
  int articles = 0;
};

/// Throws clothsense::Error on bad input (an unreadable or inconsistent dataset).
void run_pose_experiment(const ExperimentContext& ctx, const PoseExperimentOptions& options = {});

}  // namespace clothsense::experiments
