#include "clothsense/features/fpfh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "clothsense/core/error.hpp"
#include "clothsense/features/angle_bin.hpp"

namespace clothsense::features {
namespace {

using Hist = std::array<float, kFpfhSize>;

int clamp_bin(float t) {  // t in [0, 1] -> one of 11 bins, clamp(floor(11 t), 0, 10)
  // Truncation instead of floor: they differ only below 0, where both clamp to bin 0 (and floor is a library
  // call or a long sequence without SSE4.1).
  const int b = static_cast<int>(static_cast<float>(kFpfhSubBins) * t);
  return std::clamp(b, 0, kFpfhSubBins - 1);
}

}  // namespace

std::optional<std::string> FpfhOptions::validate() const {
  if (!(radius_m >= 0.0) || !std::isfinite(radius_m)) return "radius_m must be >= 0";
  if (radius_m == 0.0 && !(radius_spacing_factor > 0.0)) return "radius_spacing_factor must be positive";
  if (max_neighbours < 0) return "max_neighbours must be >= 0";
  return std::nullopt;
}

namespace {

// The Darboux frame of a pair and its features, with theta left as the two arguments of its atan2 (the SPFH loop
// bins them with atan2_bin, pair_feature takes the atan2).
struct PairFrame {
  float theta_y, theta_x;  ///< theta = atan2(theta_y, theta_x)
  float f2, f3, f4;
};

inline std::optional<PairFrame> pair_frame(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                                           const Eigen::Vector3f& p2, const Eigen::Vector3f& n2) {
  // [Rusu09] Darboux frame of a pair: the source is the point whose normal makes the smaller angle
  // with the line joining them (PCL's computePairFeatures).
  Eigen::Vector3f d = p2 - p1;
  const float f4 = d.norm();
  if (f4 == 0.0f) return std::nullopt;
  Eigen::Vector3f ns = n1, nt = n2;
  const float a1 = n1.dot(d) / f4, a2 = n2.dot(d) / f4;
  float f3;
  if (std::fabs(a1) < std::fabs(a2)) {  // acos(|a1|) > acos(|a2|), acos being decreasing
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
  PairFrame f;
  f.theta_y = w.dot(nt);   // theta = atan2(w . n_t, u . n_t)
  f.theta_x = ns.dot(nt);
  f.f2 = v.dot(nt);        // alpha = v . n_t
  f.f3 = f3;               // phi = u . d / |d|
  f.f4 = f4;
  return f;
}

}  // namespace

std::optional<PairFeature> pair_feature(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                                        const Eigen::Vector3f& n2) {
  const auto f = pair_frame(p1, n1, p2, n2);
  if (!f) return std::nullopt;
  return PairFeature{std::atan2(f->theta_y, f->theta_x), f->f2, f->f3, f->f4};
}

namespace {

/// The two neighbour searches FPFH needs, of point i: on a kd-tree or on an organised cloud's pixel grid.
struct TreeSearch {
  const geometry::KdTree3& tree;
  const std::vector<Eigen::Vector3f>& points() const { return tree.points(); }
  std::size_t knn(std::uint32_t i, std::size_t k, geometry::Neighbours& nb) const { return tree.knn(tree.points()[i], k, nb); }
  void radius(std::uint32_t i, float r, geometry::Neighbours& nb, std::size_t cap) const { tree.radius(tree.points()[i], r, nb, cap); }
  void radius_append(std::uint32_t i, float r, std::vector<std::uint32_t>& idx, std::vector<float>& d2) const {
    tree.radius_append(tree.points()[i], r, idx, d2);
  }
};
struct GridSearch {
  const geometry::PixelGrid& grid;
  const std::vector<Eigen::Vector3f>& points() const { return grid.points(); }
  std::size_t knn(std::uint32_t i, std::size_t k, geometry::Neighbours& nb) const { return grid.knn(i, k, nb); }
  void radius(std::uint32_t i, float r, geometry::Neighbours& nb, std::size_t cap) const { grid.radius(i, r, nb, cap); }
  void radius_append(std::uint32_t i, float r, std::vector<std::uint32_t>& idx, std::vector<float>& d2) const {
    grid.radius_append(i, r, idx, d2);
  }
};

template <typename Search>
double median_spacing(const Search& search, std::size_t max_samples) {
  const std::size_t n = search.points().size();
  if (n < 2) return 0.0;
  const std::size_t stride = std::max<std::size_t>(1, max_samples ? n / max_samples : 1);
  std::vector<float> d;
  geometry::Neighbours nb;
  for (std::size_t i = 0; i < n; i += stride) {
    if (search.knn(static_cast<std::uint32_t>(i), 2, nb) == 2) d.push_back(std::sqrt(nb.squared_distances_m2[1]));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// Radius neighbourhoods in compressed rows: row r is point row_point[r], its neighbours
/// nb_index[row_begin[r] .. row_begin[r + 1]) with squared distances nb_d2; row_of[i] = row of point i or -1.
struct NeighbourRows {
  std::vector<std::int32_t> row_of;
  std::vector<std::uint32_t> row_point;
  std::vector<std::size_t> row_begin = {0};
  std::vector<std::uint32_t> nb_index;
  std::vector<float> nb_d2;
  std::size_t query_rows = 0;  ///< the first rows are the queries'
  std::size_t count(std::size_t r) const { return row_begin[r + 1] - row_begin[r]; }
};

/// One radius search per point involved: first the queries (with a valid normal), then every neighbour of theirs
/// whose SPFH is needed.
template <typename Search>
void neighbour_rows(const Search& search, const geometry::Normals& normals, const std::vector<std::uint32_t>& queries,
                    float radius, std::size_t cap, NeighbourRows& nr) {
  const std::size_t n = search.points().size();
  nr.row_of.assign(n, -1);
  nr.row_point.clear();
  nr.row_begin.assign(1, 0);
  nr.nb_index.clear();
  nr.nb_d2.clear();
  nr.nb_index.reserve(n * 64);  // ~50 neighbours at the automatic radius
  nr.nb_d2.reserve(n * 64);
  geometry::Neighbours nb;
  auto add_row = [&](std::uint32_t i) {
    nr.row_of[i] = static_cast<std::int32_t>(nr.row_point.size());
    nr.row_point.push_back(i);
    if (normals.valid(i)) {
      if (cap == 0) {
        search.radius_append(i, radius, nr.nb_index, nr.nb_d2);
      } else {
        search.radius(i, radius, nb, cap);
        nr.nb_index.insert(nr.nb_index.end(), nb.indices.begin(), nb.indices.end());
        nr.nb_d2.insert(nr.nb_d2.end(), nb.squared_distances_m2.begin(), nb.squared_distances_m2.end());
      }
    }
    nr.row_begin.push_back(nr.nb_index.size());
  };
  for (std::uint32_t q : queries) {
    if (normals.valid(q) && nr.row_of[q] < 0) add_row(q);
  }
  nr.query_rows = nr.row_point.size();
  for (std::size_t r = 0; r < nr.query_rows; ++r) {
    for (std::size_t k = nr.row_begin[r]; k < nr.row_begin[r + 1]; ++k) {
      if (nr.row_of[nr.nb_index[k]] < 0) add_row(nr.nb_index[k]);
    }
  }
}

/// The pairs of one point p1 (normal n1) with some of its neighbours, in structure-of-arrays form so that the
/// pair loop has no branch and the compiler can vectorise it: the neighbours' points and normals in, pair_frame's
/// results out (the same float operations, Eigen's order of a 3-vector sum: e0 + (e1 + e2)).
struct PairBatch {
  std::vector<float> x, y, z, nx, ny, nz;          ///< p2 and n2 of each pair
  std::vector<float> theta_y, theta_x, f2, f3;     ///< theta = atan2(theta_y, theta_x), alpha, phi
  std::vector<std::int32_t> defined;               ///< 0 where pair_frame gives std::nullopt
  std::vector<std::int32_t> row;                   ///< the neighbour's row, -1 for none
  std::size_t size = 0;

  void clear() { size = 0; }
  void push(const Eigen::Vector3f& p, const Eigen::Vector3f& n, std::int32_t r) {
    if (size == x.size()) {
      const std::size_t grown = std::max<std::size_t>(64, 2 * size);
      for (auto* v : {&x, &y, &z, &nx, &ny, &nz, &theta_y, &theta_x, &f2, &f3}) v->resize(grown);
      defined.resize(grown);
      row.resize(grown);
    }
    x[size] = p.x(), y[size] = p.y(), z[size] = p.z();
    nx[size] = n.x(), ny[size] = n.y(), nz[size] = n.z();
    row[size++] = r;
  }
};

inline float dot3(float ax, float ay, float az, float bx, float by, float bz) { return ax * bx + (ay * by + az * bz); }

struct PairIn {
  const float *__restrict x, *__restrict y, *__restrict z, *__restrict nx, *__restrict ny, *__restrict nz;
};
struct PairOut {
  float *__restrict theta_y, *__restrict theta_x, *__restrict f2, *__restrict f3;
  std::int32_t* __restrict defined;
};

/// pair_frame(p1, n1, p2_k, n2_k) for k < m, written out without branches.
void pair_frames(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, std::size_t m, PairIn in, PairOut out) {
  const float px = p1.x(), py = p1.y(), pz = p1.z(), n1x = n1.x(), n1y = n1.y(), n1z = n1.z();
  for (std::size_t k = 0; k < m; ++k) {
    const float dx0 = in.x[k] - px, dy0 = in.y[k] - py, dz0 = in.z[k] - pz;
    const float f4 = std::sqrt(dot3(dx0, dy0, dz0, dx0, dy0, dz0));
    const float n2x = in.nx[k], n2y = in.ny[k], n2z = in.nz[k];
    const float a1 = dot3(n1x, n1y, n1z, dx0, dy0, dz0) / f4, a2 = dot3(n2x, n2y, n2z, dx0, dy0, dz0) / f4;
    // The source is the point whose normal makes the smaller angle with d (PCL's computePairFeatures).
    const bool swap = std::fabs(a1) < std::fabs(a2);
    const float sx = swap ? n2x : n1x, sy = swap ? n2y : n1y, sz = swap ? n2z : n1z;  // u = n_s
    const float tx = swap ? n1x : n2x, ty = swap ? n1y : n2y, tz = swap ? n1z : n2z;  // n_t
    const float dx = swap ? -dx0 : dx0, dy = swap ? -dy0 : dy0, dz = swap ? -dz0 : dz0;
    out.f3[k] = swap ? -a2 : a1;  // phi = u . d / |d|
    // v = d x u / |d x u|, w = u x v
    float vx = dy * sz - dz * sy, vy = dz * sx - dx * sz, vz = dx * sy - dy * sx;
    const float vn = std::sqrt(dot3(vx, vy, vz, vx, vy, vz));
    vx = vx / vn;
    vy = vy / vn;
    vz = vz / vn;
    const float wx = sy * vz - sz * vy, wy = sz * vx - sx * vz, wz = sx * vy - sy * vx;
    out.f2[k] = dot3(vx, vy, vz, tx, ty, tz);       // alpha = v . n_t
    out.theta_y[k] = dot3(wx, wy, wz, tx, ty, tz);  // theta = atan2(w . n_t, u . n_t)
    out.theta_x[k] = dot3(sx, sy, sz, tx, ty, tz);
    out.defined[k] = (f4 != 0.0f && vn != 0.0f) ? 1 : 0;
  }
}

/// SPFH of every row. PCL's computePointSPFHSignature: each defined pair adds 100 / (neighbours - 1) to one bin per
/// feature; f1 in [-pi, pi], f2 and f3 in [-1, 1]. Without a neighbour cap the radius relation is symmetric (the same
/// float distance both ways), and a pair's feature does not depend on its order, so each pair of rows is computed
/// once and counted in both histograms.
void spfh_histograms(const NeighbourRows& nr, const std::vector<Eigen::Vector3f>& pts, const geometry::Normals& normals,
                     bool symmetric, std::vector<Hist>& spfh) {
  const auto& nrm = normals.normals;
  const std::size_t rows_total = nr.row_point.size();
  spfh.resize(rows_total);
  for (Hist& h : spfh) h.fill(0.0f);
  PairBatch batch;
  for (std::size_t r = 0; r < rows_total; ++r) {
    const std::uint32_t i = nr.row_point[r];
    const std::size_t count = nr.count(r);
    if (count < 2) continue;
    const float incr = 100.0f / static_cast<float>(count - 1);
    batch.clear();
    for (std::size_t k = nr.row_begin[r]; k < nr.row_begin[r + 1]; ++k) {
      const std::uint32_t j = nr.nb_index[k];
      if (j == i || !normals.valid(j)) continue;
      const std::int32_t rj = nr.row_of[j];
      if (symmetric && rj >= 0 && j < i) continue;  // done from j's row
      batch.push(pts[j], nrm[j], symmetric ? rj : -1);
    }
    pair_frames(pts[i], nrm[i], batch.size,
                {batch.x.data(), batch.y.data(), batch.z.data(), batch.nx.data(), batch.ny.data(), batch.nz.data()},
                {batch.theta_y.data(), batch.theta_x.data(), batch.f2.data(), batch.f3.data(), batch.defined.data()});
    Hist& h = spfh[r];
    for (std::size_t m = 0; m < batch.size; ++m) {
      if (!batch.defined[m]) continue;
      // f1 = theta in [-pi, pi]: the bin of its atan2, the library's bin without the library call (angle_bin.hpp).
      const std::size_t b1 = static_cast<std::size_t>(atan2_bin(batch.theta_y[m], batch.theta_x[m], kFpfhSubBins));
      const std::size_t b2 = static_cast<std::size_t>(kFpfhSubBins + clamp_bin((batch.f2[m] + 1.0f) * 0.5f));
      const std::size_t b3 = static_cast<std::size_t>(2 * kFpfhSubBins + clamp_bin((batch.f3[m] + 1.0f) * 0.5f));
      h[b1] += incr;
      h[b2] += incr;
      h[b3] += incr;
      if (batch.row[m] >= 0) {
        const std::size_t rjs = static_cast<std::size_t>(batch.row[m]);
        const float incr_j = 100.0f / static_cast<float>(nr.count(rjs) - 1);
        Hist& hj = spfh[rjs];
        hj[b1] += incr_j;
        hj[b2] += incr_j;
        hj[b3] += incr_j;
      }
    }
  }
}

/// [Diss Eq. 3.22] FPFH(p) = SPFH(p) + 1/k sum w_i SPFH(p_i) of query row r into `rows`; as PCL's
/// weightPointSPFHSignature: w_i = 1 / |p - p_i|^2 over the neighbours other than p itself, each block rescaled to
/// sum 100. False when no pair around p is defined (nothing appended).
bool append_fpfh(const NeighbourRows& nr, const std::vector<Hist>& spfh, std::size_t r, bool add_own_spfh,
                 std::vector<float>& rows) {
  Hist acc;
  acc.fill(0.0f);
  for (std::size_t k = nr.row_begin[r]; k < nr.row_begin[r + 1]; ++k) {
    if (nr.nb_d2[k] == 0.0f) continue;  // the query itself
    const Hist& h = spfh[static_cast<std::size_t>(nr.row_of[nr.nb_index[k]])];
    const float wgt = 1.0f / nr.nb_d2[k];
    for (std::size_t b = 0; b < static_cast<std::size_t>(kFpfhSize); ++b) acc[b] += h[b] * wgt;
  }
  std::array<double, 3> sums = {0.0, 0.0, 0.0};
  for (std::size_t b = 0; b < static_cast<std::size_t>(kFpfhSize); ++b) sums[b / kFpfhSubBins] += acc[b];
  if (sums[0] == 0.0 && sums[1] == 0.0 && sums[2] == 0.0) return false;
  for (std::size_t b = 0; b < static_cast<std::size_t>(kFpfhSize); ++b) {
    const double s = sums[b / kFpfhSubBins];
    float v = s != 0.0 ? static_cast<float>(acc[b] * (100.0 / s)) : 0.0f;
    if (add_own_spfh) v += spfh[r][b];
    rows.push_back(v);
  }
  return true;
}

template <typename Search>
FpfhResult fpfh_on(const Search& search, const geometry::Normals& normals, const FpfhOptions& options,
                   const std::vector<std::uint32_t>& query_indices) {
  if (auto err = options.validate()) throw Error("FpfhOptions", *err);
  const std::size_t n = search.points().size();
  if (normals.size() != n) {
    throw Error("compute_fpfh", std::to_string(normals.size()) + " normals for " + std::to_string(n) + " points");
  }
  for (std::uint32_t q : query_indices) {
    if (q >= n) throw Error("compute_fpfh", "query index " + std::to_string(q) + " out of range (" + std::to_string(n) + " points)");
  }
  FpfhResult result;
  result.radius_m = options.radius_m > 0.0 ? options.radius_m : options.radius_spacing_factor * median_spacing(search, 2000);
  result.descriptors = cv::Mat(0, kFpfhSize, CV_32F);
  if (n == 0 || !(result.radius_m > 0.0)) return result;
  const std::size_t cap = static_cast<std::size_t>(options.max_neighbours);

  std::vector<std::uint32_t> queries = query_indices;
  if (queries.empty()) {
    queries.resize(n);
    for (std::size_t i = 0; i < n; ++i) queries[i] = static_cast<std::uint32_t>(i);
  }
  NeighbourRows nr;
  std::vector<Hist> spfh;
  neighbour_rows(search, normals, queries, static_cast<float>(result.radius_m), cap, nr);
  spfh_histograms(nr, search.points(), normals, cap == 0, spfh);

  std::vector<float> rows;
  rows.reserve(nr.query_rows * kFpfhSize);
  for (std::uint32_t q : queries) {
    const std::int32_t rq = nr.row_of[q];
    if (rq < 0 || static_cast<std::size_t>(rq) >= nr.query_rows) continue;  // no valid normal
    const std::size_t r = static_cast<std::size_t>(rq);
    if (nr.count(r) < 2) continue;
    if (append_fpfh(nr, spfh, r, options.add_own_spfh, rows)) result.point_indices.push_back(q);
  }
  result.descriptors = cv::Mat(static_cast<int>(result.point_indices.size()), kFpfhSize, CV_32F);
  if (!rows.empty()) std::copy(rows.begin(), rows.end(), result.descriptors.ptr<float>(0));
  return result;
}

}  // namespace

double median_point_spacing(const geometry::KdTree3& tree, std::size_t max_samples) {
  return median_spacing(TreeSearch{tree}, max_samples);
}
double median_point_spacing(const geometry::PixelGrid& grid, std::size_t max_samples) {
  return median_spacing(GridSearch{grid}, max_samples);
}

FpfhResult compute_fpfh(const geometry::KdTree3& tree, const geometry::Normals& normals, const FpfhOptions& options,
                        const std::vector<std::uint32_t>& query_indices) {
  return fpfh_on(TreeSearch{tree}, normals, options, query_indices);
}
FpfhResult compute_fpfh(const geometry::PixelGrid& grid, const geometry::Normals& normals, const FpfhOptions& options,
                        const std::vector<std::uint32_t>& query_indices) {
  return fpfh_on(GridSearch{grid}, normals, options, query_indices);
}

}  // namespace clothsense::features
