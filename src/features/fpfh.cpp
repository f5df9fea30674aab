#include "clothsense/features/fpfh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "clothsense/core/error.hpp"

namespace clothsense::features {
namespace {

constexpr float kPiF = 3.14159265358979323846f;
using Hist = std::array<float, kFpfhSize>;

int clamp_bin(float t) {  // t in [0, 1] -> one of 11 bins
  const int b = static_cast<int>(std::floor(static_cast<float>(kFpfhSubBins) * t));
  return std::clamp(b, 0, kFpfhSubBins - 1);
}

}  // namespace

std::optional<std::string> FpfhOptions::validate() const {
  if (!(radius_m >= 0.0) || !std::isfinite(radius_m)) return "radius_m must be >= 0";
  if (radius_m == 0.0 && !(radius_spacing_factor > 0.0)) return "radius_spacing_factor must be positive";
  if (max_neighbours < 0) return "max_neighbours must be >= 0";
  return std::nullopt;
}

std::optional<PairFeature> pair_feature(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                                        const Eigen::Vector3f& n2) {
  // [Rusu09] Darboux frame of a pair: the source is the point whose normal makes the smaller angle
  // with the line joining them (PCL's computePairFeatures).
  Eigen::Vector3f d = p2 - p1;
  const float f4 = d.norm();
  if (f4 == 0.0f) return std::nullopt;
  Eigen::Vector3f ns = n1, nt = n2;
  const float a1 = n1.dot(d) / f4, a2 = n2.dot(d) / f4;
  float f3;
  if (std::acos(std::fabs(a1)) > std::acos(std::fabs(a2))) {
    ns = n2;
    nt = n1;
    d = -d;
    f3 = -a2;
  } else {
    f3 = a1;
  }
  // u = n_s, v = d x u / |d x u|, w = u x v
  Eigen::Vector3f v = d.cross(ns);
  const float vn = v.norm();
  if (vn == 0.0f) return std::nullopt;
  v /= vn;
  const Eigen::Vector3f w = ns.cross(v);
  PairFeature f;
  f.f2 = v.dot(nt);                          // alpha = v . n_t
  f.f1 = std::atan2(w.dot(nt), ns.dot(nt));  // theta = atan2(w . n_t, u . n_t)
  f.f3 = f3;                                 // phi = u . d / |d|
  f.f4 = f4;
  return f;
}

double median_point_spacing(const geometry::KdTree3& tree, std::size_t max_samples) {
  const std::size_t n = tree.size();
  if (n < 2) return 0.0;
  const std::size_t stride = std::max<std::size_t>(1, max_samples ? n / max_samples : 1);
  std::vector<float> d;
  geometry::Neighbours nb;
  for (std::size_t i = 0; i < n; i += stride) {
    if (tree.knn(tree.points()[i], 2, nb) == 2) d.push_back(std::sqrt(nb.squared_distances_m2[1]));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

FpfhResult compute_fpfh(const geometry::KdTree3& tree, const geometry::Normals& normals, const FpfhOptions& options,
                        const std::vector<std::uint32_t>& query_indices) {
  if (auto err = options.validate()) throw Error("FpfhOptions", *err);
  const std::size_t n = tree.size();
  if (normals.size() != n) {
    throw Error("compute_fpfh", std::to_string(normals.size()) + " normals for " + std::to_string(n) + " points");
  }
  for (std::uint32_t q : query_indices) {
    if (q >= n) throw Error("compute_fpfh", "query index " + std::to_string(q) + " out of range (" + std::to_string(n) + " points)");
  }
  FpfhResult result;
  result.radius_m = options.radius_m > 0.0 ? options.radius_m : options.radius_spacing_factor * median_point_spacing(tree);
  result.descriptors = cv::Mat(0, kFpfhSize, CV_32F);
  if (n == 0 || !(result.radius_m > 0.0)) return result;
  const auto& pts = tree.points();
  const auto& nrm = normals.normals;
  const float radius = static_cast<float>(result.radius_m);
  const std::size_t cap = static_cast<std::size_t>(options.max_neighbours);

  std::vector<std::uint32_t> queries = query_indices;
  if (queries.empty()) {
    queries.resize(n);
    for (std::size_t i = 0; i < n; ++i) queries[i] = static_cast<std::uint32_t>(i);
  }

  // Neighbourhoods of the queries (with normals), kept for the weighting step.
  std::vector<geometry::Neighbours> query_nb(queries.size());
  std::vector<std::uint8_t> need(n, 0);
  for (std::size_t qi = 0; qi < queries.size(); ++qi) {
    const std::uint32_t q = queries[qi];
    if (!normals.valid(q)) continue;
    tree.radius(pts[q], radius, query_nb[qi], cap);
    for (std::uint32_t j : query_nb[qi].indices) need[j] = 1;
  }

  // SPFH of every point some query needs. PCL's computePointSPFHSignature: each defined pair adds
  // 100 / (neighbours - 1) to one bin per feature; f1 in [-pi, pi], f2 and f3 in [-1, 1].
  std::vector<std::int32_t> row_of(n, -1);
  std::vector<Hist> spfh;
  spfh.reserve(static_cast<std::size_t>(std::count(need.begin(), need.end(), 1)));
  geometry::Neighbours nb;
  for (std::size_t i = 0; i < n; ++i) {
    if (!need[i]) continue;
    row_of[i] = static_cast<std::int32_t>(spfh.size());
    spfh.emplace_back();
    Hist& h = spfh.back();
    h.fill(0.0f);
    if (!normals.valid(i)) continue;
    tree.radius(pts[i], radius, nb, cap);
    if (nb.size() < 2) continue;
    const float incr = 100.0f / static_cast<float>(nb.size() - 1);
    for (std::uint32_t j : nb.indices) {
      if (j == i || !normals.valid(j)) continue;
      const auto f = pair_feature(pts[i], nrm[i], pts[j], nrm[j]);
      if (!f) continue;
      h[static_cast<std::size_t>(clamp_bin((f->f1 + kPiF) / (2.0f * kPiF)))] += incr;
      h[static_cast<std::size_t>(kFpfhSubBins + clamp_bin((f->f2 + 1.0f) * 0.5f))] += incr;
      h[static_cast<std::size_t>(2 * kFpfhSubBins + clamp_bin((f->f3 + 1.0f) * 0.5f))] += incr;
    }
  }

  // [Diss Eq. 3.22] FPFH(p) = SPFH(p) + 1/k sum w_i SPFH(p_i); as PCL's weightPointSPFHSignature:
  // w_i = 1 / |p - p_i|^2 over the neighbours other than p itself, each block rescaled to sum 100.
  std::vector<float> rows;
  rows.reserve(queries.size() * kFpfhSize);
  for (std::size_t qi = 0; qi < queries.size(); ++qi) {
    const std::uint32_t q = queries[qi];
    const geometry::Neighbours& qn = query_nb[qi];
    if (!normals.valid(q) || qn.size() < 2) continue;
    Hist acc;
    acc.fill(0.0f);
    std::array<double, 3> sums = {0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < qn.size(); ++k) {
      if (qn.squared_distances_m2[k] == 0.0f) continue;  // the query itself
      const Hist& h = spfh[static_cast<std::size_t>(row_of[qn.indices[k]])];
      const float wgt = 1.0f / qn.squared_distances_m2[k];
      for (int b = 0; b < kFpfhSize; ++b) {
        const float v = h[static_cast<std::size_t>(b)] * wgt;
        acc[static_cast<std::size_t>(b)] += v;
        sums[static_cast<std::size_t>(b / kFpfhSubBins)] += v;
      }
    }
    if (sums[0] == 0.0 && sums[1] == 0.0 && sums[2] == 0.0) continue;  // no defined pair around p
    for (int b = 0; b < kFpfhSize; ++b) {
      const double s = sums[static_cast<std::size_t>(b / kFpfhSubBins)];
      float v = s != 0.0 ? static_cast<float>(acc[static_cast<std::size_t>(b)] * (100.0 / s)) : 0.0f;
      if (options.add_own_spfh) v += spfh[static_cast<std::size_t>(row_of[q])][static_cast<std::size_t>(b)];
      rows.push_back(v);
    }
    result.point_indices.push_back(q);
  }
  result.descriptors = cv::Mat(static_cast<int>(result.point_indices.size()), kFpfhSize, CV_32F);
  if (!rows.empty()) std::copy(rows.begin(), rows.end(), result.descriptors.ptr<float>(0));
  return result;
}

}  // namespace clothsense::features
