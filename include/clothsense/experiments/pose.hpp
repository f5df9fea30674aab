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
/// Beside the three energies (with the defaults, i.e. the tracker's departures from [Diss] on) every sequence is also
/// tracked by "S+D+C+B [Diss]" (every departure off: no translation prediction, fixed sigma_t = 0.15 m, mu_d = the
/// mesh's mean depth, pixel areas in the loss test, the table kept in the garment mask, the mesh frozen while lost, the
/// principal-axes placement, recovery by mask area alone) and by "S+D+C+B true masks" (the defaults on the simulator's
/// garment masks, an oracle that separates segmentation failures from energy failures). The regrasp sequences are also
/// tracked without reinitialisation and with each departure of the reinitialisation switched back to [Diss] alone
/// ("frozen while lost", "axes placement", "area recovery", "with table"; see TrackerOptions). Beyond [Diss]: "S+D+C+B
/// flow" / "flow rigid" (optical-flow correspondences, the rigid prediction) and "S+D+C+B dense" (the defaults: the
/// dense energy of TrackerOptions::dense). results.best = the run without ground truth with the lowest RMSE 3-D.
///
/// results: table_5_1 = {"S+D+C"|"S+D+B"|"S+D+C+B"|"S+D+C+B [Diss]"|"S+D+C+B true masks": {mse_all_px2,
/// mse_boundary_px2, viewed_pct, rmse_3d_mm, mse_surface_px2, rmse_surface_mm, lost_frames, frames}} over the
/// textured shirt sequences without regrasp (mse_surface / rmse_surface: each viewed vertex against the nearest
/// point of the true mesh, one reading of [Diss]'s "distance from actual points in the simulated point cloud to the
/// mesh vertices", which does not count sliding along the cloth); sequences = {item id: {variant: {...}}}; fps;
/// diss = Table 5.1's numbers; regrasp = {run: {"textured"|"textureless": {the same fields}}} pooled over the
/// regrasp sequences.

#include <string>
#include <vector>

#include "clothsense/experiments/context.hpp"

namespace clothsense::experiments {

struct PoseExperimentOptions {
  /// Articles of the track dataset (0 = the dataset's default: [Diss §5.5]'s 12, or 2 with --quick). A smaller
  /// full-resolution set fits a short run.
  int articles = 0;
  /// Track only the sequences of this motion ("translate", "scale", "in_plane", "out_of_plane", "regrasp");
  /// empty = every sequence. The report says it is a filtered run.
  std::string motion;
  /// Diagnostics: per sequence and run, DIR/pose_frames/<sequence>__<run>.json (per frame: lost, reinitialised,
  /// mu_d, mask area and visible fractions, the mask's precision / recall / table share against the simulator's
  /// mask, errors) and a .png strip of every 3rd frame (mask against the truth under the mesh).
  bool frame_log = false;
  /// Track only the runs of these names (e.g. "S+D+C+B flow rigid", "S+D+C+B dense"); empty = every run. For quick
  /// comparisons; the report says it is a filtered run.
  std::vector<std::string> runs;
  std::optional<std::string> validate() const;  ///< nullopt = valid
  nlohmann::json to_json() const;
  std::string flags() const;  ///< the options that differ from the defaults, as command-line flags
};

/// Throws clothsense::Error on bad input (an unreadable or inconsistent dataset).
void run_pose_experiment(const ExperimentContext& ctx, const PoseExperimentOptions& options = {});

}  // namespace clothsense::experiments
