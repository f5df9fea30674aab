#pragma once
/// \file hanging_match.hpp
/// The match score between two views of hanging garments [Diss §3.3.1, Eq. 3.1] and the eight tests
/// (weight vectors) of [Diss Table 3.3].
///
///   Φ(I_Q, I_D) = Σ_{i=1..4} w_i · f_i(I_Q, I_D) / m_i                                [Diss Eq. 3.1]
///   f1 = |a_Q - a_D|          area difference [px]
///   f2 = |e_Q - e_D|          eccentricity difference
///   f3 = H(BE_Q, BE_D)        Hausdorff distance between the silhouettes' Canny edges [px]
///   f4 = H(CE_Q, CE_D)        Hausdorff distance between the grayscale images' Canny edges [px]
///   m_i = 95th percentile of f_i over the dataset's pairs ("robust maximum")

#include <array>
#include <string>
#include <vector>

#include "clothsense/core/progress.hpp"
#include "clothsense/features/silhouette.hpp"

namespace clothsense::classification {

/// (f1, f2, f3, f4), (w1, ..., w4) or (m1, ..., m4), in the order of [Diss Eq. 3.1].
using HangingFeatureVector = std::array<double, 4>;
inline constexpr int kHangingFeatureCount = 4;

/// f1..f4 of [Diss Eq. 3.1] between a query and a dataset view, exact (Hausdorff through distance
/// transforms). An empty edge set against a non-empty one gives f = +inf.
HangingFeatureVector hanging_feature_distances(const features::SilhouetteFeatures& query,
                                               const features::SilhouetteFeatures& dataset);

/// Φ = Σ w_i f_i / m_i [Diss Eq. 3.1]. Terms with w_i = 0 are skipped (so an unused infinite f_i
/// does not turn Φ into NaN); m_i <= 0 is treated as 1.
double hanging_match_score(const HangingFeatureVector& f, const HangingFeatureVector& w,
                           const HangingFeatureVector& m);

/// One of the eight tests of [Diss Table 3.3]: a name and w ∈ {0, 1}^4.
struct HangingTest {
  std::string name;             ///< "Area", "Eccentricity", "Binary Edges", "Canny Edges", "Combo A".."Combo D"
  HangingFeatureVector weights;
  std::string key() const;      ///< file/JSON-friendly name: "area", ..., "combo_a"
};

/// The eight tests of [Diss Table 3.3], in its order:
///   Area (1,0,0,0), Eccentricity (0,1,0,0), Binary Edges (0,0,1,0), Canny Edges (0,0,0,1),
///   Combo A (1,1,0,0), Combo B (1,1,0,1), Combo C (0,1,0,1), Combo D (1,0,0,1).
const std::vector<HangingTest>& hanging_tests();
/// The test called `name_or_key` ("Combo A" or "combo_a"); throws clothsense::Error naming the
/// known tests otherwise.
const HangingTest& hanging_test(const std::string& name_or_key);

/// f_i for every pair of a set of views: n×n symmetric matrices with a zero diagonal.
struct HangingPairDistances {
  int n = 0;
  std::array<std::vector<double>, kHangingFeatureCount> f;  ///< f[i][a * n + b] = f_{i+1}(view a, view b)
  double at(int feature, int a, int b) const {
    return f[static_cast<std::size_t>(feature)][static_cast<std::size_t>(a) * static_cast<std::size_t>(n) +
                                                static_cast<std::size_t>(b)];
  }
};

/// All pairwise f_i of `views`, exact. The Hausdorff terms take one distance transform per view and
/// edge type (over the bounding box of all edge points) and |P_b| look-ups per pair, so n = 600
/// costs seconds, not the hours of a pairwise brute force.
HangingPairDistances hanging_pair_distances(const std::vector<features::SilhouetteFeatures>& views,
                                            const core::ProgressFn& progress = {});

/// m_i = the `percentile` (0.95 [Diss §3.3.1]) of f_i over the unordered pairs {a, b}, a != b, of
/// `subset` (indices into the matrices; all views when empty), linear interpolation between order
/// statistics; infinite values count as larger than all others. Throws clothsense::Error when the
/// subset has fewer than two views or the percentile is outside [0, 1].
HangingFeatureVector hanging_normalisers(const HangingPairDistances& pairs, const std::vector<int>& subset = {},
                                         double percentile = 0.95);

/// The Φ matrix (n×n, row-major) of one weight vector: S[a * n + b] = Φ(view a, view b).
std::vector<double> hanging_score_matrix(const HangingPairDistances& pairs, const HangingFeatureVector& w,
                                         const HangingFeatureVector& m);

}  // namespace clothsense::classification
