#include "clothsense/groundtruth/table_observation.hpp"

#include <opencv2/imgproc.hpp>

#include "clothsense/simulation/render_scene.hpp"
#include "clothsense/simulation/sensor_models.hpp"

namespace clothsense::groundtruth {

unfolding::HeightImage observe_cloth_on_table(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                                              core::Rng& rng, cv::Mat* color) {
  const simulation::RgbdCapture c = cams.capture_overhead_rgbd(world, rng);
  const Eigen::Isometry3d T = cams.overhead_rgbd_pose();
  unfolding::HeightImage img;
  img.cloth_mask = c.mask == simulation::garment_mask_id(0);
  cv::Mat h = simulation::height_from_depth(c.frame.depth_m, c.frame.camera, T);
  // Cloth hanging over the table's edge is below the table: not cloth on the table.
  img.cloth_mask &= ~((h < -0.01f) & (c.frame.depth_m > 0));
  h = cv::max(h, 0.0);
  // Pixels of the cloth without a depth reading take the mean of their valid neighbours (a few passes).
  cv::Mat valid = (c.frame.depth_m > 0) & img.cloth_mask;
  cv::Mat holes = img.cloth_mask & ~valid;
  for (int it = 0; it < 20 && cv::countNonZero(holes) > 0; ++it) {
    cv::Mat vf, num, den;
    valid.convertTo(vf, CV_32F, 1.0 / 255.0);
    cv::Mat hv = h.mul(vf);
    cv::blur(hv, num, {3, 3});
    cv::blur(vf, den, {3, 3});
    cv::Mat fill = num / cv::max(den, 1e-6);
    const cv::Mat reach = holes & (den > 0);
    fill.copyTo(h, reach);
    valid |= reach;
    holes &= ~reach;
  }
  img.cloth_mask &= ~holes;
  h.setTo(0.0f, ~img.cloth_mask);
  img.height_m = h;
  img.view.camera = c.frame.camera;
  img.view.T_world_camera = T;
  if (color) *color = c.frame.color;
  return img;
}

}  // namespace clothsense::groundtruth
