#include "clothsense/features/tpfh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A projection of a unit normal shorter than this is float noise: the normal is perpendicular to
// the plane and its angle in it undefined (e.g. theta of a flat patch, where n = u).
constexpr double kVanishingProjection = 1e-5;

// atan(a / b) in (-90, 90] deg, the angle between two lines in a plane; b = 0 gives +-90 deg, a
// vanishing projection (a, b) gives 0.
double line_angle_deg(double a, double b) {
  if (std::hypot(a, b) < kVanishingProjection) return 0.0;
  if (b < 0.0) {
    a = -a;
    b = -b;
  }
  return std::atan2(a, b) * 180.0 / kPi;
}

// Bin of an angle in [-90, 90] deg, 4 deg each; +90 falls into the last bin.
int angle_bin(double deg) {
  const int b = static_cast<int>(std::floor((deg + 90.0) / (180.0 / kTpfhAngleBins)));
  return std::clamp(b, 0, kTpfhAngleBins - 1);
}

}  // namespace

std::optional<std::string> TpfhOptions::validate() const {
  if (!table_normal.allFinite() || table_normal.norm() < 1e-6f) return "table_normal must be a finite non-zero vector";
  if (auto err = centroid_normal.validate()) return "centroid_normal: " + *err;
  return std::nullopt;
}

namespace {

Eigen::Vector3d centroid_of(const std::vector<Eigen::Vector3f>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p.cast<double>();
  return c / static_cast<double>(pts.size());
}

void check_sizes(std::size_t normals, std::size_t points) {
  if (normals != points) throw Error("tpfh", std::to_string(normals) + " normals for " + std::to_string(points) + " points");
}

/// The histogram about centre c with normal nc_opt (see tpfh()).
std::vector<double> tpfh_about(const std::vector<Eigen::Vector3f>& pts, const geometry::Normals& normals,
                               const Eigen::Vector3d& c, const std::optional<Eigen::Vector3f>& nc_opt,
                               const TpfhOptions& options);

}  // namespace

std::vector<double> tpfh(const geometry::KdTree3& tree, const geometry::Normals& normals, const TpfhOptions& options) {
  if (auto err = options.validate()) throw Error("TpfhOptions", *err);
  check_sizes(normals.size(), tree.size());
  if (normals.valid_count == 0) return std::vector<double>(kTpfhSize, 0.0);
  const Eigen::Vector3d c = centroid_of(tree.points());
  return tpfh_about(tree.points(), normals, c, geometry::estimate_normal_at(tree, c.cast<float>(), options.centroid_normal),
                    options);
}

std::vector<double> tpfh(const std::vector<Eigen::Vector3f>& points, const geometry::Normals& normals,
                         const TpfhOptions& options) {
  if (auto err = options.validate()) throw Error("TpfhOptions", *err);
  check_sizes(normals.size(), points.size());
  if (normals.valid_count == 0) return std::vector<double>(kTpfhSize, 0.0);
  const Eigen::Vector3d c = centroid_of(points);
  return tpfh_about(points, normals, c, geometry::estimate_normal_at(points, c.cast<float>(), options.centroid_normal),
                    options);
}

namespace {

std::vector<double> tpfh_about(const std::vector<Eigen::Vector3f>& pts, const geometry::Normals& normals,
                               const Eigen::Vector3d& c, const std::optional<Eigen::Vector3f>& nc_opt,
                               const TpfhOptions& options) {
  std::vector<double> hist(kTpfhSize, 0.0);
  // The centre point C (centroid of the cloud) and its normal n_C, estimated from the neighbourhood
  // of C [Diss §3.3.3.3]. Without one (too few points), the mean of the normals stands in.
  Eigen::Vector3d u;
  if (nc_opt) {
    u = nc_opt->cast<double>();
  } else {
    u.setZero();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (normals.valid(i)) u += normals.normals[i].cast<double>();
    }
    if (u.norm() < 1e-12) u = -options.table_normal.cast<double>();  // degenerate: any fixed axis
    u.normalize();
  }
  const Eigen::Vector3d n_table = options.table_normal.cast<double>().normalized();

  double counted_frame = 0, counted_table = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!normals.valid(i)) continue;
    const Eigen::Vector3d n = normals.normals[i].cast<double>();
    // Table component: alpha = acos(n . n_T), 0..180 deg, 128 bins.
    const double alpha = std::acos(std::clamp(n.dot(n_table), -1.0, 1.0)) * 180.0 / kPi;
    const int ab = std::clamp(static_cast<int>(std::floor(alpha / (180.0 / kTpfhTableBins))), 0, kTpfhTableBins - 1);
    hist[3 * kTpfhAngleBins + ab] += 1.0;
    counted_table += 1;
    // eFPFH component [Diss Fig. 3.13]: Darboux frame at C, u = n_C, v = u x (P_i - C)/|P_i - C|,
    // w = u x v; the normal projected on the u-v, v-w and u-w planes, each angle against the
    // plane's first axis as a line (-90..+90 deg).
    const Eigen::Vector3d d = pts[i].cast<double>() - c;
    Eigen::Vector3d v = u.cross(d);
    const double vn = v.norm();
    if (vn < 1e-12) continue;  // P_i at C or straight along n_C: the frame is undefined
    v /= vn;
    const Eigen::Vector3d w = u.cross(v);
    const double nu = n.dot(u), nv = n.dot(v), nw = n.dot(w);
    const double beta = line_angle_deg(nv, nu);
    const double theta = line_angle_deg(nw, nv);
    const double phi = line_angle_deg(nw, nu);
    hist[angle_bin(beta)] += 1.0;
    hist[kTpfhAngleBins + angle_bin(theta)] += 1.0;
    hist[2 * kTpfhAngleBins + angle_bin(phi)] += 1.0;
    counted_frame += 1;
  }
  for (int j = 0; j < 3 * kTpfhAngleBins && counted_frame > 0; ++j) hist[j] /= counted_frame;
  for (int j = 3 * kTpfhAngleBins; j < kTpfhSize && counted_table > 0; ++j) hist[j] /= counted_table;
  return hist;
}

}  // namespace

}  // namespace clothsense::features
