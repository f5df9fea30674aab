#include "clothsense/classification/hanging_match.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "clothsense/core/error.hpp"

namespace clothsense::classification {

using features::EdgePoints;
using features::SilhouetteFeatures;

HangingFeatureVector hanging_feature_distances(const SilhouetteFeatures& query, const SilhouetteFeatures& dataset) {
  return {std::abs(query.area_px - dataset.area_px),                                    // f1 = |a_Q - a_D|
          std::abs(query.eccentricity - dataset.eccentricity),                          // f2 = |e_Q - e_D|
          features::hausdorff_distance(query.silhouette_edges, dataset.silhouette_edges),  // f3 = H(BE_Q, BE_D)
          features::hausdorff_distance(query.gray_edges, dataset.gray_edges)};          // f4 = H(CE_Q, CE_D)
}

double hanging_match_score(const HangingFeatureVector& f, const HangingFeatureVector& w, const HangingFeatureVector& m) {
  // [Diss Eq. 3.1]  Φ = Σ_i w_i · f_i / m_i
  double phi = 0.0;
  for (int i = 0; i < kHangingFeatureCount; ++i) {
    if (w[i] == 0.0) continue;
    phi += w[i] * f[i] / (m[i] > 0.0 ? m[i] : 1.0);
  }
  return phi;
}

std::string HangingTest::key() const {
  std::string k;
  for (char c : name) k += c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return k;
}

const std::vector<HangingTest>& hanging_tests() {
  // [Diss Table 3.3]       w1 (area), w2 (eccentricity), w3 (binary edges), w4 (Canny edges)
  static const std::vector<HangingTest> kTests = {
      {"Area", {1, 0, 0, 0}},         {"Eccentricity", {0, 1, 0, 0}}, {"Binary Edges", {0, 0, 1, 0}},
      {"Canny Edges", {0, 0, 0, 1}},  {"Combo A", {1, 1, 0, 0}},      {"Combo B", {1, 1, 0, 1}},
      {"Combo C", {0, 1, 0, 1}},      {"Combo D", {1, 0, 0, 1}},
  };
  return kTests;
}

const HangingTest& hanging_test(const std::string& name_or_key) {
  std::string known;
  for (const HangingTest& t : hanging_tests()) {
    if (t.name == name_or_key || t.key() == name_or_key) return t;
    known += (known.empty() ? "" : ", ") + t.key();
  }
  throw Error("hanging test \"" + name_or_key + "\"", "unknown; known tests: " + known);
}

namespace {

// h(P_b -> P_a) for all a, b: one distance map per a over the common window, look-ups for every b.
// directed[a * n + b] = max_{p in P_b} D_{P_a}(p).
std::vector<double> directed_hausdorff_matrix(const std::vector<const EdgePoints*>& sets, const core::ProgressFn& progress,
                                              const std::string& stage) {
  const int n = static_cast<int>(sets.size());
  std::vector<double> directed(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
  cv::Rect window;
  for (const EdgePoints* s : sets)
    if (!s->empty()) window = window.area() == 0 ? features::bounding_box(*s) : (window | features::bounding_box(*s));
  for (int a = 0; a < n; ++a) {
    core::report(progress, stage, static_cast<std::size_t>(a), static_cast<std::size_t>(n));
    const bool a_empty = sets[static_cast<std::size_t>(a)]->empty();
    cv::Mat dist;
    if (!a_empty) dist = features::distance_map(*sets[static_cast<std::size_t>(a)], window);
    for (int b = 0; b < n; ++b) {
      const EdgePoints& pb = *sets[static_cast<std::size_t>(b)];
      double h;
      if (pb.empty()) h = 0.0;                                // h(∅, A) = 0
      else if (a_empty) h = features::kInfiniteDistance;      // h(B, ∅) = inf
      else h = features::directed_hausdorff(pb, dist, window.tl());
      directed[static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)] = h;
    }
  }
  core::report(progress, stage, static_cast<std::size_t>(n), static_cast<std::size_t>(n));
  return directed;
}

}  // namespace

HangingPairDistances hanging_pair_distances(const std::vector<SilhouetteFeatures>& views, const core::ProgressFn& progress) {
  HangingPairDistances p;
  p.n = static_cast<int>(views.size());
  const std::size_t n = views.size();
  for (auto& m : p.f) m.assign(n * n, 0.0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      p.f[0][a * n + b] = std::abs(views[a].area_px - views[b].area_px);
      p.f[1][a * n + b] = std::abs(views[a].eccentricity - views[b].eccentricity);
    }
  for (int e = 0; e < 2; ++e) {
    std::vector<const EdgePoints*> sets;
    for (const SilhouetteFeatures& v : views) sets.push_back(e == 0 ? &v.silhouette_edges : &v.gray_edges);
    const std::vector<double> d =
        directed_hausdorff_matrix(sets, progress, e == 0 ? "Hausdorff of silhouette edges" : "Hausdorff of Canny edges");
    // H(A, B) = max(h(A, B), h(B, A))
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) p.f[2 + e][a * n + b] = std::max(d[a * n + b], d[b * n + a]);
  }
  return p;
}

HangingFeatureVector hanging_normalisers(const HangingPairDistances& pairs, const std::vector<int>& subset,
                                         double percentile) {
  if (!(percentile >= 0.0 && percentile <= 1.0)) throw Error("hanging_normalisers", "percentile must be in [0, 1]");
  std::vector<int> idx = subset;
  if (idx.empty())
    for (int i = 0; i < pairs.n; ++i) idx.push_back(i);
  if (idx.size() < 2) throw Error("hanging_normalisers", "need at least two views to form pairs");
  for (int i : idx)
    if (i < 0 || i >= pairs.n) throw Error("hanging_normalisers", "view index " + std::to_string(i) + " out of range");
  HangingFeatureVector m{};
  std::vector<double> values;
  values.reserve(idx.size() * (idx.size() - 1) / 2);
  for (int k = 0; k < kHangingFeatureCount; ++k) {
    values.clear();
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = a + 1; b < idx.size(); ++b) values.push_back(pairs.at(k, idx[a], idx[b]));
    std::sort(values.begin(), values.end());
    // Linear interpolation between order statistics: position p·(N - 1).
    const double pos = percentile * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double t = pos - static_cast<double>(lo);
    m[k] = t == 0.0 ? values[lo] : values[lo] + t * (values[hi] - values[lo]);
  }
  return m;
}

std::vector<double> hanging_score_matrix(const HangingPairDistances& pairs, const HangingFeatureVector& w,
                                         const HangingFeatureVector& m) {
  const std::size_t nn = static_cast<std::size_t>(pairs.n) * static_cast<std::size_t>(pairs.n);
  std::vector<double> s(nn, 0.0);
  for (std::size_t k = 0; k < nn; ++k)
    s[k] = hanging_match_score({pairs.f[0][k], pairs.f[1][k], pairs.f[2][k], pairs.f[3][k]}, w, m);
  return s;
}

}  // namespace clothsense::classification
