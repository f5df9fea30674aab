#include "pose_scoring.hpp"

#include <cmath>

namespace clothsense::experiments {

void PoseScore::add(const PoseScore& o) {
  se_all += o.se_all, se_boundary += o.se_boundary, se_3d += o.se_3d;
  se_surface_px += o.se_surface_px, se_surface_3d += o.se_surface_3d;
  n_all += o.n_all, n_boundary += o.n_boundary, n_total += o.n_total;
  lost_frames += o.lost_frames, frames += o.frames, track_s += o.track_s;
}

nlohmann::json PoseScore::to_json() const {
  return {{"mse_all_px2", n_all ? se_all / n_all : 0.0},
          {"mse_boundary_px2", n_boundary ? se_boundary / n_boundary : 0.0},
          {"viewed_pct", n_total ? 100.0 * n_all / n_total : 0.0},
          {"rmse_3d_mm", n_all ? 1000.0 * std::sqrt(se_3d / n_all) : 0.0},
          {"mse_surface_px2", n_all ? se_surface_px / n_all : 0.0},
          {"rmse_surface_mm", n_all ? 1000.0 * std::sqrt(se_surface_3d / n_all) : 0.0},
          {"lost_frames", lost_frames},
          {"frames", frames}};
}

FrameError score_frame(const Eigen::Matrix3Xd& V, const std::vector<groundtruth::SurfacePoint>& anchors,
                       const groundtruth::TrueSurface& truth, const core::RgbdFrame& f, const cv::Mat& gt_mask,
                       int garment_id, const std::vector<char>& boundary, PoseScore& score) {
  FrameError fe;
  for (int i = 0; i < V.cols(); ++i) {
    ++score.n_total;
    const Eigen::Vector3d p = groundtruth::position(anchors[static_cast<std::size_t>(i)], truth);
    if (!(p.z() > 0)) continue;
    const Eigen::Vector2d q = f.camera.project(p);
    const int x = static_cast<int>(std::lround(q.x())), y = static_cast<int>(std::lround(q.y()));
    // Viewed: the true point projects onto the garment and is not hidden (its depth matches what is seen).
    if (x < 0 || y < 0 || x >= gt_mask.cols || y >= gt_mask.rows || gt_mask.at<uchar>(y, x) != garment_id) continue;
    const float d = f.depth_m.at<float>(y, x);
    if (d > 0 && std::abs(d - p.z()) > kViewedDepthTolM) continue;
    const Eigen::Vector3d v = V.col(i);
    const double e2px = v.z() > 0 ? (f.camera.project(v) - q).squaredNorm() : 1e6;
    const double e3 = (v - p).squaredNorm();
    score.se_all += e2px;
    score.se_3d += e3;
    fe.se_px += e2px;
    // [Diss Table 5.1]'s reading: "the distance from actual points in the simulated point cloud to the mesh
    // vertices", i.e. to the nearest true point, whichever garment point it is (sliding is not counted).
    const Eigen::Vector3d w = groundtruth::nearest_on_surface(v, truth).point;
    score.se_surface_px += v.z() > 0 && w.z() > 0 ? (f.camera.project(v) - f.camera.project(w)).squaredNorm() : 1e6;
    score.se_surface_3d += (v - w).squaredNorm();
    ++score.n_all;
    fe.se_3d += e3;
    ++fe.n;
    if (boundary[static_cast<std::size_t>(i)]) {
      score.se_boundary += e2px;
      ++score.n_boundary;
    }
  }
  return fe;
}

}  // namespace clothsense::experiments
