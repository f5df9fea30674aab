#pragma once
/// \file fpfh.hpp
/// Fast point feature histograms (FPFH) [Rusu09], [Diss §3.3.4.2, Eq. 3.22]: our own
/// implementation on the kd-tree, binned as PCL's FPFHEstimation (3 x 11 = 33 bins).

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/geometry/kdtree.hpp"
#include "clothsense/geometry/normals.hpp"
#include "clothsense/geometry/pixel_grid.hpp"

namespace clothsense::features {

constexpr int kFpfhSubBins = 11;
constexpr int kFpfhSize = 3 * kFpfhSubBins;  // 33

struct FpfhOptions {
  /// Neighbourhood radius [m]. 0 = chosen per cloud as radius_spacing_factor x the median
  /// nearest-neighbour spacing ([Diss §3.3.4.2]: "the radius is precomputed for each point cloud").
  double radius_m = 0.0;
  double radius_spacing_factor = 4.0;
  /// At most this many nearest neighbours inside the radius (0 = all of them, as PCL).
  int max_neighbours = 0;
  /// false: PCL's FPFHEstimation, FPFH(p) = the weighted sum of the neighbours' SPFH alone (what
  /// [Diss] computed with PCL). true: the written form of [Diss Eq. 3.22] / [Rusu09],
  /// FPFH(p) = SPFH(p) + the weighted sum.
  bool add_own_spfh = false;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// The Darboux-frame pair feature of [Rusu09] between (p1, n1) and (p2, n2), with PCL's choice of
/// source point: f1 = atan2(w . n_t, u . n_t) [rad], f2 = v . n_t, f3 = u . d / |d|, f4 = |d|.
/// std::nullopt when the points coincide or d is parallel to the source normal.
struct PairFeature {
  float f1, f2, f3, f4;
};
std::optional<PairFeature> pair_feature(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                                        const Eigen::Vector3f& p2, const Eigen::Vector3f& n2);

struct FpfhResult {
  cv::Mat descriptors;                      ///< rows x 33, CV_32F; each 11-bin block sums to 100 (200 with add_own_spfh)
  std::vector<std::uint32_t> point_indices; ///< the point of each row
  double radius_m = 0.0;                    ///< the radius used
};

/// FPFH of the points `query_indices` (all points when empty), [Diss Eq. 3.22] as PCL computes it:
///   SPFH(p) = histograms of f1, f2, f3 over the pairs (p, p_i) of p's radius neighbours, each
///             pair adding 100 / (neighbours - 1) to one of 11 bins per feature;
///   FPFH(p) = sum_i w_i SPFH(p_i) over the neighbours p_i != p, w_i = 1 / |p - p_i|^2, rescaled
///             per 11-bin block to sum 100 (+ SPFH(p) when options.add_own_spfh).
/// Points with a NaN normal or no valid neighbour get no row. Throws clothsense::Error on a size
/// mismatch, an index out of range or invalid options.
FpfhResult compute_fpfh(const geometry::KdTree3& tree, const geometry::Normals& normals,
                        const FpfhOptions& options = {},
                        const std::vector<std::uint32_t>& query_indices = {});
/// The same on an organised cloud's pixel grid: the same neighbourhoods as on the kd-tree (in
/// another order, so the same descriptors up to float rounding), found in a window of pixels.
FpfhResult compute_fpfh(const geometry::PixelGrid& grid, const geometry::Normals& normals,
                        const FpfhOptions& options = {},
                        const std::vector<std::uint32_t>& query_indices = {});

/// Median distance from each point to its nearest other point [m] (0 for fewer than 2 points);
/// on at most `max_samples` evenly strided points.
double median_point_spacing(const geometry::KdTree3& tree, std::size_t max_samples = 2000);
double median_point_spacing(const geometry::PixelGrid& grid, std::size_t max_samples = 2000);

}  // namespace clothsense::features
