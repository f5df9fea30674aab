#include "clothsense/features/lying_shape.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clothsense/core/error.hpp"
#include "support/outline_masks.hpp"

namespace clothsense::features {
namespace {

using testing::flat_frame;
using testing::Outline;
using testing::outline_mask;

const cv::Size kSize(640, 480);

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

TEST(LyingShape, SizeInMetresOfARectangleFromItsDepth) {
  // A 120 × 160 px rectangle at 1.05 m: a pixel is 1.05 / 525 = 2 mm, so 24 × 32 cm.
  const cv::Mat mask = outline_mask(Outline::kRectangle, kSize, {320, 240}, 1.0, 0.0);
  const core::RgbdFrame frame = flat_frame(mask, 1.05);
  const LyingShape s = lying_shape(frame, mask);
  const double pixel = static_cast<double>(1.05f) / frame.camera.fx;  // the depth image holds floats
  EXPECT_NEAR(std::exp(s.log_area_m2), cv::countNonZero(mask) * pixel * pixel, 1e-12);
  EXPECT_NEAR(std::exp(s.log_major_m), 0.32, 0.004);
  EXPECT_NEAR(std::exp(s.log_minor_m), 0.24, 0.004);
  EXPECT_EQ(s.border_fraction, 0.0);
  // Twice as far, the same cloth covers a quarter of the pixels and has the same size.
  const cv::Mat far_mask = outline_mask(Outline::kRectangle, kSize, {320, 240}, 0.5, 0.0);
  const LyingShape far = lying_shape(flat_frame(far_mask, 2.1), far_mask);
  EXPECT_NEAR(far.log_area_m2, s.log_area_m2, 0.03);
  EXPECT_NEAR(far.log_major_m, s.log_major_m, 0.02);
}

TEST(LyingShape, TurningAndMirroringChangeLittleAndOutlinesSeparate) {
  const auto shirt = lying_shape_vector(lying_shape(flat_frame(outline_mask(Outline::kShirt, kSize, {320, 240}, 1.2, 0.0), 1.1),
                                                    outline_mask(Outline::kShirt, kSize, {320, 240}, 1.2, 0.0)));
  ASSERT_EQ(static_cast<int>(shirt.size()), lying_shape_size());
  const auto pants_mask = outline_mask(Outline::kPants, kSize, {320, 240}, 1.2, 0.0);
  const auto pants = lying_shape_vector(lying_shape(flat_frame(pants_mask, 1.1), pants_mask));
  const double between = distance(shirt, pants);
  for (double angle : {0.4, 1.3, 2.2, 3.0, 4.4, 5.9})
    for (bool mirror : {false, true}) {
      const cv::Mat m = outline_mask(Outline::kShirt, kSize, {300, 250}, 1.2, angle, mirror);
      const auto turned = lying_shape_vector(lying_shape(flat_frame(m, 1.1), m));
      EXPECT_LT(distance(shirt, turned), 0.35 * between) << "angle " << angle << " mirror " << mirror;
    }
}

TEST(LyingShape, ShareOfTheOutlineOnTheBorder) {
  const cv::Mat inside = outline_mask(Outline::kRectangle, kSize, {320, 240}, 1.0, 0.0);
  EXPECT_EQ(lying_shape(flat_frame(inside, 1.1), inside).border_fraction, 0.0);
  // Centred on the left edge: the outline is the three inner sides plus the image's column 0.
  const cv::Mat cut = outline_mask(Outline::kRectangle, kSize, {0, 240}, 1.0, 0.0);
  const double f = lying_shape(flat_frame(cut, 1.1), cut).border_fraction;
  EXPECT_NEAR(f, 160.0 / (160 + 60 + 60 + 160), 0.02);
}

TEST(LyingShape, EmptyMaskAndBadInput) {
  const cv::Mat empty = cv::Mat::zeros(kSize, CV_8UC1);
  EXPECT_TRUE(lying_shape(flat_frame(empty, 1.1), empty).empty());
  EXPECT_TRUE(lying_shape_vector(LyingShape{}).empty());
  const cv::Mat mask = outline_mask(Outline::kShirt, kSize, {320, 240}, 1.0, 0.0);
  core::RgbdFrame no_depth = flat_frame(mask, 1.1);
  no_depth.depth_m.setTo(0);
  EXPECT_THROW(lying_shape(no_depth, mask), Error);
  EXPECT_THROW(lying_shape(flat_frame(mask, 1.1), cv::Mat::zeros(10, 10, CV_8UC1)), Error);
  cv::Mat wide;
  mask.convertTo(wide, CV_16U);
  EXPECT_THROW(lying_shape(flat_frame(mask, 1.1), wide), Error);
}

}  // namespace
}  // namespace clothsense::features
