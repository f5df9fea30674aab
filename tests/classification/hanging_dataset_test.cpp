#include "clothsense/classification/hanging_dataset.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"

namespace clothsense::classification {
namespace {

// A disc of radius r_px at depth z_m, as a pinhole camera sees it (radius ∝ 1 / z).
HangingViewImages disc_view(double r_px, float z_m) {
  HangingViewImages v;
  v.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(235, 235, 235));
  v.background = v.color.clone();
  cv::circle(v.color, {300, 200}, static_cast<int>(r_px), cv::Scalar(50, 60, 170), cv::FILLED);
  cv::Mat cloth;
  cv::inRange(v.color, cv::Scalar(50, 60, 170), cv::Scalar(50, 60, 170), cloth);
  v.depth_m = cv::Mat(480, 640, CV_32F, cv::Scalar(3.0f));
  v.depth_m.setTo(z_m, cloth);
  v.fx = 525, v.cx = 319.5, v.cy = 239.5;
  return v;
}

TEST(HangingViewFeatures, DistanceNormalisationMakesSizesComparable) {
  // The same disc seen from 1.6 m (radius 80 px) and from 2.0 m (radius 64 px).
  const HangingViewImages near_view = disc_view(80, 1.6f), far_view = disc_view(64, 2.0f);
  HangingViewOptions diss;
  const double a_near = hanging_view_features(near_view, diss).area_px;
  const double a_far = hanging_view_features(far_view, diss).area_px;
  EXPECT_GT(a_near / a_far, 1.5);  // pixels: (80/64)² = 1.56
  HangingViewOptions ours;
  ours.normalise_distance_m = 2.5;
  const double n_near = hanging_view_features(near_view, ours).area_px;
  const double n_far = hanging_view_features(far_view, ours).area_px;
  constexpr double kRelTol = 0.03;  // rasterising two discs of ~50 px radius
  EXPECT_NEAR(n_near / n_far, 1.0, kRelTol);
  EXPECT_NEAR(n_near, a_near * (1.6 / 2.5) * (1.6 / 2.5), kRelTol * n_near);  // scaled by z / 2.5 m
  HangingViewImages no_depth = near_view;
  no_depth.depth_m = cv::Mat();
  EXPECT_THROW(hanging_view_features(no_depth, ours), Error);
}

}  // namespace
}  // namespace clothsense::classification
