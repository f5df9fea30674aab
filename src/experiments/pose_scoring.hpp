#pragma once
// Scoring of one tracked frame for [Diss Table 5.1] (pose experiment; private to src/experiments, tested in
// tests/experiments/pose_scoring_test.cpp).

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/groundtruth/true_surface.hpp"

namespace clothsense::experiments {

/// Squared errors and counts over frames (and, by add, over sequences) of one tracking run.
struct PoseScore {
  double se_all = 0, se_boundary = 0, se_3d = 0;  ///< [px²], [px²], [m²] against the anchored garment point
  double se_surface_px = 0, se_surface_3d = 0;    ///< [px²], [m²] to the nearest point of the true mesh
  long n_all = 0, n_boundary = 0, n_total = 0;    ///< viewed vertices, viewed boundary vertices, all vertices
  int lost_frames = 0, frames = 0;
  double track_s = 0;
  std::vector<double> rmse_per_frame_mm;
  void add(const PoseScore& o);
  /// Table 5.1's columns: mse_all_px2 = se_all / n_all, mse_boundary_px2, viewed_pct = 100 n_all / n_total,
  /// rmse_3d_mm = 1000 sqrt(se_3d / n_all), mse_surface_px2, rmse_surface_mm, lost_frames, frames (0 when empty).
  nlohmann::json to_json() const;
};

/// One frame's own sums (for the per-frame RMSE and the frame log).
struct FrameError {
  double se_px = 0, se_3d = 0;  ///< [px²], [m²] over the viewed vertices
  long n = 0;                   ///< viewed vertices
};

/// Tolerance of the visibility test: a true point is hidden when the seen depth differs from its depth by more.
constexpr double kViewedDepthTolM = 0.03;

/// Scores the vertices `V` (camera frame, one column per vertex) of one frame against the truth and adds to `score`.
/// Vertex i is compared with the true position of its anchor (the garment point it was placed on in the first
/// frame). It counts as viewed when that point projects (rounded) inside `gt_mask` onto `garment_id` and the depth
/// seen there is 0 or within kViewedDepthTolM of the point's depth. Viewed vertex i adds
///   se_all += |pi(v_i) - pi(p_i)|²,  se_3d += |v_i - p_i|²,  and with w_i = the nearest point of the true mesh to v_i,
///   se_surface_px += |pi(v_i) - pi(w_i)|²,  se_surface_3d += |v_i - w_i|²;  boundary vertices also add to se_boundary.
/// Every vertex adds 1 to n_total. A vertex behind the camera adds 1e6 px².
FrameError score_frame(const Eigen::Matrix3Xd& V, const std::vector<groundtruth::SurfacePoint>& anchors,
                       const groundtruth::TrueSurface& truth, const core::RgbdFrame& frame, const cv::Mat& gt_mask,
                       int garment_id, const std::vector<char>& boundary, PoseScore& score);

}  // namespace clothsense::experiments
