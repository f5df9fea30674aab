#pragma once
/// \file discontinuity.hpp
/// Steps three and four of the second phase: the discontinuity function D_C [Diss §4.3.3, Eq. 4.2]
/// and the continuity region C_P grown from the peak ridge [Diss §4.3.4].

#include <opencv2/core.hpp>

namespace clothsense::unfolding {

/// B_3x3, B_5x5 and their intersection D_C, all CV_8U (255 = set), zero off the cloth.
struct Discontinuities {
  cv::Mat b3;  ///< sharp increases / decreases of E
  cv::Mat b5;  ///< sharp changes of slope of E
  cv::Mat dc;  ///< D_C = B_3x3 ∩ B_5x5
};

/// [Diss Eq. 4.2]  D_C(x, y) = B_3x3(x, y) ∩ B_5x5(x, y), for cloth pixels (x, y), with
///   B_3x3 = 1  iff  max(|E(x+1,y) - E(x-1,y)|, |E(x,y+1) - E(x,y-1)|) > th
///   B_5x5 = 1  iff  along x or along y, the slopes on the two sides of the pixel,
///                   s- = E(p) - E(p-2), s+ = E(p+2) - E(p),
///                   are in different directions (s-·s+ < 0) or differ by more than th (|s+ - s-| > th).
/// Off the cloth E = 0 (the table), so the cloth's raised outline is a discontinuity; beyond the
/// image E repeats the edge pixel (unknown, so no discontinuity is made up there). `th_m` is [Diss]'s th = 5 in metres.
Discontinuities find_discontinuities(const cv::Mat& height_m, const cv::Mat& cloth_mask, double th_m);

/// [Diss §4.3.4]  C_P: flood fill from the peak ridge through 4-neighbours on the cloth with D_C = 0
/// (a pixel with D_C = 1 is not included). The ridge pixels themselves are in C_P. CV_8U, 255 = set.
cv::Mat continuity_region(const cv::Mat& peak_ridge_mask, const cv::Mat& dc, const cv::Mat& cloth_mask);

}  // namespace clothsense::unfolding
