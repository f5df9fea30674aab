#include "clothsense/groundtruth/isolation_cell.hpp"

#include <algorithm>

namespace clothsense::groundtruth {

simulation::Table table() {
  simulation::Table t;
  t.x_min = -1.1;
  t.x_max = 1.1;
  t.y_min = -0.8;
  t.y_max = 0.8;
  return t;
}

simulation::WorldCameraOptions camera_options() {
  simulation::WorldCameraOptions co;
  co.render.threads = 2;
  co.overhead_position_m = Eigen::Vector3d(0.0, 0.0, kCameraHeightM);
  co.stereo.baseline_m = kBaselineM;
  return co;
}

Eigen::Vector3d mean_position(const simulation::ClothWorld& world, int g) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  const auto p = world.garment_positions(g);
  for (const auto& v : p) s += v.cast<double>();
  return s / static_cast<double>(std::max<std::size_t>(1, p.size()));
}

bool on_table(const simulation::ClothWorld& world, int g) {
  const Eigen::Vector3d m = mean_position(world, g);
  return world.table().contains_xy(m.x(), m.y()) && m.z() > -0.05;
}

OverheadStereo::OverheadStereo(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                               std::uint64_t seed)
    : world_(world), cams_(cams), rng_(seed) {
  const auto& so = cams.options().stereo;
  calib_.camera = so.camera;
  calib_.baseline_m = so.baseline_m;
  calib_.min_disparity = kMinDisparity;
  calib_.num_disparities = kNumDisparities;
  calib_.T_world_camera = cams.overhead_left_pose();
}

isolation::OverheadImages OverheadStereo::capture() {
  last_ = cams_.capture_overhead_stereo(world_, rng_);
  isolation::OverheadImages im;
  im.left = last_.left;
  im.right = last_.right;
  im.calibration = calib_;
  return im;
}

}  // namespace clothsense::groundtruth
