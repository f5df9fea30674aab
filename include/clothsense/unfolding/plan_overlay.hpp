#pragma once
/// \file plan_overlay.hpp
/// A picture of what the planner saw and chose, in the manner of [Diss Figs. 4.2-4.5].

#include <opencv2/core.hpp>

#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"

namespace clothsense::unfolding {

/// BGR image of the height image's size: E in grey (table black), C_P tinted blue, the peak ridge
/// tinted yellow, D_C in white, corners as circles (green: on the peak's fold, C_C; red: off it),
/// the cloth centroid as a cross and the chosen pull as an arrow from the grasp pixel.
cv::Mat draw_plan_overlay(const HeightImage& image, const PlanResult& plan);

}  // namespace clothsense::unfolding
