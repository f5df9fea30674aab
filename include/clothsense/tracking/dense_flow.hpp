#pragma once
/// \file dense_flow.hpp
/// A 3-D target for every visible vertex from dense optical flow (DIS, Dense Inverse Search [Kroeger16], OpenCV's
/// cv::DISOpticalFlow, coarse to fine), forward and backward, weighted by their consistency.
///
/// Beyond [Diss] (the dense variant, `TrackerOptions::dense`; [Diss §5.2.2.2] ties tens of sparse matched features
/// to the mesh): the previous mesh's vertex v_i projects to u_i in the previous image; where it is seen there (on the
/// previous garment mask, its depth within `occlusion_m` of the depth read at u_i, so not behind a fold), the flow F
/// moves it to u_i' = u_i + F(u_i) in the current image, and the target is u_i' back-projected with the current
/// depth,
///   t_i = pi^-1(u_i', d(u_i')),
/// with the weight w_i = exp(-|u_i + F(u_i) + B(u_i') - u_i|^2 / (2 sigma_fb^2)) from the backward flow B (0 beyond
/// max_forward_backward_px). Each vertex is its own correspondence, so the data term is diagonal in the vertices.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/core/camera.hpp"

namespace clothsense::tracking {

struct DenseFlowOptions {
  /// cv::DISOpticalFlow preset: 0 ultrafast, 1 fast, 2 medium.
  int preset = 1;
  /// Finest pyramid level of the flow (0 = full resolution; larger is faster and coarser); -1 = the preset's. On the
  /// seed-1 pose sequences levels 0, 1 and 2 gave the same error (the shirts' texture is faint; the silhouette and
  /// the depth carry most of it); a textured plane keeps 0.26 mm at level 0 and 0.5 mm at level 1 over 8 frames.
  int finest_scale = 2;
  /// Variational refinement iterations per level (-1 = the preset's). They spread the flow of textured parts into
  /// uniform ones.
  int refinement_iterations = -1;
  /// DIS's spatial propagation: off, because OpenCV runs it in stripes whose number is the machine's thread count,
  /// which would make the result depend on it.
  bool spatial_propagation = false;
  int margin_px = 32;                    ///< the flow runs on the box of both masks grown by this [px]
  double sigma_fb_px = 0.75;             ///< sigma_fb of the consistency weight [px]
  double max_forward_backward_px = 2.0;  ///< weight 0 beyond this forward-backward error [px]
  double occlusion_m = 0.02;             ///< a vertex farther than this behind the seen depth is hidden [m]
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// One vertex's target of the dense flow term.
struct VertexTarget {
  int vertex = 0;
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();  ///< t_i, camera frame [m]
  double weight = 1;         ///< w_i in (0, 1]
  Eigen::Vector2d from_px = Eigen::Vector2d::Zero(), to_px = Eigen::Vector2d::Zero();  ///< u_i and u_i' [px]
};

struct DenseFlowStats {
  int visible = 0;     ///< vertices seen in the previous frame
  int consistent = 0;  ///< ... with a forward-backward error within max_forward_backward_px
  int kept = 0;        ///< ... landing on the current mask with a depth reading
};

/// The dense flow of one frame pair: the flow fields, kept so several callers can read them.
class DenseFlow {
 public:
  explicit DenseFlow(const DenseFlowOptions& options = {});  ///< throws clothsense::Error on invalid options
  /// Targets for the vertices of `V_prev` (previous frame, camera frame) seen in the previous frame. Images: BGR or
  /// grey of the camera's size; masks CV_8U (non-zero = garment); depths CV_32F [m]. Throws clothsense::Error on
  /// mismatched sizes.
  std::vector<VertexTarget> targets(const cv::Mat& previous_image, const cv::Mat& previous_depth_m,
                                    const cv::Mat& previous_mask, const cv::Mat& current_image,
                                    const cv::Mat& current_depth_m, const cv::Mat& current_mask,
                                    const Eigen::Matrix3Xd& V_prev, const core::Camera& camera,
                                    DenseFlowStats* stats = nullptr) const;
  const DenseFlowOptions& options() const { return options_; }

 private:
  DenseFlowOptions options_;
};

}  // namespace clothsense::tracking
