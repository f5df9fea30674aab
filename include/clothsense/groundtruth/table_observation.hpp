#pragma once
/// \file table_observation.hpp
/// The overhead Kinect's view of garment 0 on the table as a height image (the unfolding experiment and the demo
/// observe the cloth this way).

#include <opencv2/core.hpp>

#include "clothsense/core/rng.hpp"
#include "clothsense/simulation/cloth_world.hpp"
#include "clothsense/simulation/sensor_rig.hpp"
#include "clothsense/unfolding/height_image.hpp"

namespace clothsense::groundtruth {

/// Heights E(x, y) [Diss ch. 4] from the noisy depth, the cloth mask from the sensor's segmentation (the simulator's
/// instance mask: [Diss] plans on the "depth image of segmented cloth", App. A.4); cloth hanging below the table top
/// is not cloth on the table; holes in the depth inside the cloth are filled from their neighbours. `color`
/// (optional) receives the colour image.
unfolding::HeightImage observe_cloth_on_table(const simulation::ClothWorld& world, const simulation::WorldCameras& cams,
                                              core::Rng& rng, cv::Mat* color = nullptr);

}  // namespace clothsense::groundtruth
