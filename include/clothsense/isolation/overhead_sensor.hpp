#pragma once
/// \file overhead_sensor.hpp
/// What the isolation skill sees of the pile: the overhead stereo pair [Diss §3.2.2] or an overhead RGB-D frame,
/// and the seam through which a simulated or real sensor hands them over.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>

#include "clothsense/core/rgbd_frame.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"

namespace clothsense::isolation {

/// One overhead view of the pile: either a rectified stereo pair with its calibration, or an RGB-D frame.
struct OverheadImages {
  cv::Mat left, right;                                     ///< stereo pair (BGR, rectified); empty for RGB-D
  std::optional<stereo::StereoCalibration> calibration;    ///< the pair's rig (holds its own T_world_camera)
  std::optional<core::RgbdFrame> rgbd;                     ///< the RGB-D frame; unset for stereo
  std::optional<Eigen::Isometry3d> T_world_camera;         ///< RGB-D camera pose (table z = 0, z up); optional

  bool is_stereo() const { return !rgbd.has_value(); }
  /// The colour image that is segmented and differenced: the left image, or the RGB-D colour.
  const cv::Mat& color() const { return rgbd ? rgbd->color : left; }
  /// The camera pose, from the calibration (stereo) or T_world_camera (RGB-D).
  std::optional<Eigen::Isometry3d> pose() const {
    return rgbd ? T_world_camera : (calibration ? calibration->T_world_camera : std::nullopt);
  }
};

/// Overhead sensor the extraction loop looks through. Implemented by the simulator's cameras in the
/// experiments and by a driver for real cameras.
class OverheadSensor {
 public:
  virtual ~OverheadSensor() = default;
  /// Images of the pile as it is now (the arm out of view).
  virtual OverheadImages capture() = 0;
};

}  // namespace clothsense::isolation
