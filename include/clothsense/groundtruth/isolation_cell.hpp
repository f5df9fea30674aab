#pragma once
/// \file isolation_cell.hpp
/// The simulated cell of the isolation experiment and the demo: the table, the overhead stereo rig and its
/// disparity range, and the ground-truth tests of where a garment is.

#include <Eigen/Core>
#include <cstdint>

#include "clothsense/core/rng.hpp"
#include "clothsense/isolation/overhead_sensor.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/stereo/stereo_calibration.hpp"

namespace clothsense::groundtruth {

/// The overhead rig: 1.3 m above the table (the view, 1.6 m x 1.2 m, holds the pile), the stereo baseline 0.2 m, so
/// one disparity step is ~1.6 cm of height at the table.
constexpr double kCameraHeightM = 1.3, kBaselineM = 0.2;
/// Disparity search: the table is at d = f B / z = 525 * 0.2 / 1.3 = 80.8 px; 72 .. 103 px covers heights from 0.16 m
/// below the table to 0.28 m above it.
constexpr int kMinDisparity = 72, kNumDisparities = 32;

/// A table large enough that the overhead view sees only its top, so the table is the one segment that touches the
/// image border, as in [Diss Fig. 3.2].
simulation::Table table();
/// The world's cameras with the overhead rig above.
simulation::WorldCameraOptions camera_options();

/// Mean of a garment's particle positions [m].
Eigen::Vector3d mean_position(const simulation::ClothWorld& world, int g);
/// A garment is in the pile while its particles' mean lies over the table top.
bool on_table(const simulation::ClothWorld& world, int g);

/// The simulated overhead stereo pair [Diss §3.2.2] of the live world, keeping the ground truth of the last capture.
class OverheadStereo : public isolation::OverheadSensor {
 public:
  OverheadStereo(const simulation::ClothWorld& world, const simulation::WorldCameras& cams, std::uint64_t seed);
  isolation::OverheadImages capture() override;
  const simulation::StereoPair& last() const { return last_; }
  const stereo::StereoCalibration& calibration() const { return calib_; }

 private:
  const simulation::ClothWorld& world_;
  const simulation::WorldCameras& cams_;
  core::Rng rng_;
  stereo::StereoCalibration calib_;
  simulation::StereoPair last_;
};

}  // namespace clothsense::groundtruth
