#include <gtest/gtest.h>

#include "clothsense/core/rng.hpp"
#include "clothsense/tracking/feature_correspondence.hpp"

namespace clothsense::tracking {
namespace {

// Two frames of 40 features that move by one affine map, each with a unique descriptor found again in the next
// frame; `planted` of them are re-detected 15-25 px off their true position (a repeated pattern, a moving fold).
struct PlantedMatches {
  Features previous, current;
  std::vector<char> outlier;  // per previous feature
};
PlantedMatches make_matches(std::uint64_t seed, int planted) {
  core::Rng rng(seed);
  PlantedMatches m;
  m.previous.norm_type = m.current.norm_type = cv::NORM_L2;
  const int n = 40;
  m.previous.descriptors = cv::Mat::zeros(n, 8, CV_32F);
  m.current.descriptors = cv::Mat::zeros(n, 8, CV_32F);
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p(static_cast<float>(rng.uniform(200, 440)), static_cast<float>(rng.uniform(150, 330)));
    // a small rotation, scale and shift: x' = A x + b
    const float c = 0.995f, sn = 0.05f;
    cv::Point2f q(c * p.x - sn * p.y + 12.0f, sn * p.x + c * p.y - 4.0f);
    const bool out = i < planted;
    if (out) {
      const double a = rng.uniform(0, 2 * M_PI), r = rng.uniform(15, 25);
      q += cv::Point2f(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)));
    }
    m.previous.keypoints.emplace_back(p, 4.f);
    m.current.keypoints.emplace_back(q, 4.f);
    for (int k = 0; k < 8; ++k) {
      const float d = static_cast<float>(rng.uniform(0, 1));
      m.previous.descriptors.at<float>(i, k) = d;
      m.current.descriptors.at<float>(i, k) = d + static_cast<float>(rng.uniform(-0.01, 0.01));
    }
    m.outlier.push_back(out ? 1 : 0);
  }
  return m;
}

TEST(MatchFeatures, RansacAffineCheckDropsPlantedOutliersAndKeepsTheRestSeed41) {
  const PlantedMatches m = make_matches(41, 10);
  MatchOptions o;
  o.keep_fraction = 1.0;  // keep every match, so only the affine check decides
  const auto all = match_features(m.previous, m.current, o);
  ASSERT_EQ(all.size(), 40u);  // [Diss]'s matching (the default) keeps the outliers
  o.ransac_affine_px = 5.0;
  const auto checked = match_features(m.previous, m.current, o);
  int outliers = 0;
  for (const auto& d : checked) {
    EXPECT_EQ(d.queryIdx, d.trainIdx);
    outliers += m.outlier[static_cast<std::size_t>(d.queryIdx)];
  }
  EXPECT_EQ(outliers, 0);
  EXPECT_EQ(checked.size(), 30u);  // every exact match survives
}

TEST(MatchFeatures, RansacCheckLeavesFewMatchesAlone) {
  const PlantedMatches m = make_matches(42, 2);
  Features prev = m.previous, cur = m.current;
  prev.keypoints.resize(5);
  cur.keypoints.resize(5);
  prev.descriptors = prev.descriptors.rowRange(0, 5).clone();
  cur.descriptors = cur.descriptors.rowRange(0, 5).clone();
  MatchOptions o;
  o.keep_fraction = 1.0;
  o.ransac_affine_px = 5.0;
  EXPECT_EQ(match_features(prev, cur, o).size(), 5u);  // below 6 matches there is no check
  o.ransac_affine_px = -1;
  EXPECT_TRUE(o.validate().has_value());
}

}  // namespace
}  // namespace clothsense::tracking
