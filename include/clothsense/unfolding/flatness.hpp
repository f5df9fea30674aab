#pragma once
/// \file flatness.hpp
/// How flat and how spread a cloth is: PC_flat [Diss Eq. 4.4], table coverage and the normalised
/// coverage of the cloth-manipulation literature [Lin20 (SoftGym)], and the binary-mask difference of
/// [Diss Fig. 4.7].

#include <opencv2/core.hpp>

#include "clothsense/unfolding/height_image.hpp"

namespace clothsense::unfolding {

/// [Diss Eq. 4.4]  PC_flat = #{(x, y) on the cloth : E(x, y) < mu} / #{(x, y) on the cloth}
/// ([Diss] writes the denominator as the sum over E(x, y) > 0: the cloth pixels). 0 for an empty cloth.
double pc_flat(const HeightImage& image, double mu_m);

/// Area of the table the cloth covers seen from above [m²]: the cloth pixels' footprints on z = 0.
double coverage_m2(const HeightImage& image);

/// SoftGym's normalised coverage [Lin20]: NC = (cov - cov0) / (cov_flat - cov0); cov0 = coverage at
/// the start, cov_flat = coverage of the cloth lying flat. Throws if cov_flat == cov0.
double normalised_coverage(double coverage_m2, double initial_coverage_m2, double flat_coverage_m2);

/// [Diss Fig. 4.7] difference of two configurations: the number of pixels where the binary cloth
/// masks differ (XOR). Masks must have the same size.
int mask_difference_px(const cv::Mat& mask_a, const cv::Mat& mask_b);

}  // namespace clothsense::unfolding
