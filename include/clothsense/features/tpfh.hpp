#pragma once
/// \file tpfh.hpp
/// Table point feature histogram (TPFH) [Diss §3.3.3.3]: 3 x 45 bins of the angles between each
/// point's normal and the normal at the cloud's centre point, + 128 bins of the angle between each
/// normal and the table normal = 263 values.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "clothsense/geometry/kdtree.hpp"
#include "clothsense/geometry/normals.hpp"

namespace clothsense::features {

constexpr int kTpfhAngleBins = 45;   ///< beta, theta, phi: -90..+90 deg, 4 deg each [Diss §3.3.3.3]
constexpr int kTpfhTableBins = 128;  ///< alpha: 0..180 deg, 1.40625 deg each
constexpr int kTpfhSize = 3 * kTpfhAngleBins + kTpfhTableBins;  // 263

struct TpfhOptions {
  /// Table normal in the cloud's frame, pointing away from the table (for an overhead camera
  /// looking straight down in the camera frame: -z). Normalised internally.
  Eigen::Vector3f table_normal = Eigen::Vector3f(0.0f, 0.0f, -1.0f);
  /// Neighbourhood of the centre point's normal: estimated at the centroid of the cloud by PCA of
  /// its neighbours, oriented toward the same viewpoint as the point normals.
  geometry::NormalOptions centroid_normal = [] {
    geometry::NormalOptions o;
    o.k = 30;
    return o;
  }();

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// The TPFH of a cloud with its normals (NaN normals are skipped). Layout:
///   [0, 45)    beta  = atan(n.v / n.u)   the angle in the u-v plane
///   [45, 90)   theta = atan(n.w / n.v)   in the v-w plane
///   [90, 135)  phi   = atan(n.w / n.u)   in the u-w plane
///   [135, 263) alpha = acos(n . n_T)     between the normal and the table normal, 0..180 deg
/// where (u, v, w) is the Darboux frame at the centre point C with normal n_C and point P_i:
/// u = n_C, v = u x (P_i - C) / |P_i - C|, w = u x v [Diss Fig. 3.13].
/// Each of the four sub-histograms is normalised to sum 1 over the points it counted, so the whole
/// sums to 4 (to 0 when no normal is valid). Throws clothsense::Error on a size mismatch or invalid
/// options.
std::vector<double> tpfh(const geometry::KdTree3& tree, const geometry::Normals& normals,
                         const TpfhOptions& options = {});
/// The same without a tree: n_C from the brute-force neighbourhood of C in `points` (the same
/// neighbours up to the order of equal distances).
std::vector<double> tpfh(const std::vector<Eigen::Vector3f>& points, const geometry::Normals& normals,
                         const TpfhOptions& options = {});

}  // namespace clothsense::features
