#include "clothsense/unfolding/flatness.hpp"

#include <gtest/gtest.h>

#include "clothsense/core/error.hpp"
#include "unfolding/height_scenes.hpp"

namespace clothsense::test {
namespace {

TEST(Flatness, PcFlatCountsClothPixelsBelowMu) {
  const FlapScene s = folded_corner_square();
  const double cloth = cv::countNonZero(s.image.cloth_mask);
  const double flap = cv::countNonZero(s.flap);
  // One layer (6 mm) is below mu = 8 mm, two layers (12 mm) are not.
  EXPECT_NEAR(unfolding::pc_flat(s.image, 0.008), (cloth - flap) / cloth, 1e-12);
  EXPECT_DOUBLE_EQ(unfolding::pc_flat(s.image, 0.013), 1.0);
  EXPECT_DOUBLE_EQ(unfolding::pc_flat(s.image, 0.005), 0.0);
  auto empty = s.image;
  empty.cloth_mask.setTo(0);
  EXPECT_DOUBLE_EQ(unfolding::pc_flat(empty, 0.008), 0.0);
}

TEST(Flatness, CoverageIsTheAreaSeenFromAbove) {
  const auto img = flat_square();
  // fillPoly includes both end rows/columns: 201 x 201 pixels of 1.5 mm.
  EXPECT_NEAR(unfolding::coverage_m2(img), 201 * 201 * kPixelM * kPixelM, 1e-12);
  // A pinhole camera 1 m above the table: a pixel's footprint is (1/525 m)^2 at the centre.
  const auto view = unfolding::TableView::overhead(core::Camera::kinect(), 1.0);
  EXPECT_NEAR(view.pixel_area_m2(319.5, 239.5), 1.0 / (525.0 * 525.0), 1e-12);
  // NC [Lin20]
  EXPECT_DOUBLE_EQ(unfolding::normalised_coverage(0.05, 0.03, 0.09), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(unfolding::normalised_coverage(0.09, 0.03, 0.09), 1.0);
  EXPECT_THROW(unfolding::normalised_coverage(0.09, 0.09, 0.09), Error);
}

TEST(Flatness, MaskDifferenceIsTheXorCount) {
  const auto a = flat_square();
  const FlapScene s = folded_corner_square();
  // The folded square lacks the cut triangle (260,120), (260,240), (140,240) minus the fold line.
  const int d = unfolding::mask_difference_px(a.cloth_mask, s.image.cloth_mask);
  EXPECT_EQ(d, cv::countNonZero(a.cloth_mask) - cv::countNonZero(s.image.cloth_mask));
  EXPECT_NEAR(d, 120 * 120 / 2.0, 130);  // the triangle's area, give or take its rasterised edge
  EXPECT_EQ(unfolding::mask_difference_px(a.cloth_mask, a.cloth_mask), 0);
}

}  // namespace
}  // namespace clothsense::test
