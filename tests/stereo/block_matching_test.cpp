#include "clothsense/stereo/block_matching.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::stereo {
namespace {

/// Random texture, smoothed a little so a 11x11 window has contrast at every scale; values in [lo, hi].
cv::Mat random_texture(int w, int h, std::uint64_t seed, int lo = 20, int hi = 230) {
  core::Rng rng(seed);
  cv::Mat t(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) t.at<uchar>(y, x) = static_cast<uchar>(rng.uniform_int(lo, hi));
  cv::GaussianBlur(t, t, cv::Size(3, 3), 0.7);
  return t;
}

/// Right image of a fronto-parallel plane at disparity d: R(x, y) = L(x + d, y) (new texture where L has none).
cv::Mat shift_left(const cv::Mat& left, int d, std::uint64_t seed, int lo = 20, int hi = 230) {
  cv::Mat right = random_texture(left.cols, left.rows, seed, lo, hi);
  left.colRange(d, left.cols).copyTo(right.colRange(0, left.cols - d));
  return right;
}

/// Fraction of searched pixels with a kept disparity equal to `truth` (within tol px).
double correct_fraction(const DisparityMap& m, const cv::Mat& truth, double tol) {
  int ok = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x)
      if (m.valid.at<uchar>(y, x) && std::abs(m.disparity_px.at<float>(y, x) - truth.at<float>(y, x)) <= tol) ++ok;
  return static_cast<double>(ok) / m.searched_px;
}

/// Background at disparity 4, a raised square at disparity 12. In the left image the 8 columns just left of the
/// square show background the right camera cannot see (it is hidden behind the square there).
struct RaisedSquare {
  static constexpr int W = 200, H = 120, d_bg = 4, d_fg = 12;
  cv::Rect sq{100, 30, 50, 60};  // the square in the left image
  cv::Mat L = cv::Mat(H, W, CV_8U), R = cv::Mat(H, W, CV_8U);
  explicit RaisedSquare(std::uint64_t seed) {
    const cv::Mat bg = random_texture(W + 40, H, seed), fg = random_texture(W + 40, H, seed + 1);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        L.at<uchar>(y, x) = sq.contains({x, y}) ? fg.at<uchar>(y, x) : bg.at<uchar>(y, x);
        // Right pixel xr sees the square where xr + d_fg lies in it, else the background at xr + d_bg.
        const bool on_square = sq.contains({x + d_fg, y});
        R.at<uchar>(y, x) = on_square ? fg.at<uchar>(y, x + d_fg) : bg.at<uchar>(y, x + d_bg);
      }
  }
};

/// A textured pair at disparity 6 with a flat grey patch (no texture) at (70..129, 30..89), and sensor noise of
/// sigma 2 grey levels on both images: seeds `seed` (left texture), +1 (right strip), +2 (noise).
struct NoisyFlatPatch {
  static constexpr int W = 200, H = 120, d = 6;
  cv::Mat L, R;
  explicit NoisyFlatPatch(std::uint64_t seed) : L(random_texture(W, H, seed)) {
    L(cv::Rect(70, 30, 60, 60)).setTo(128);
    R = shift_left(L, d, seed + 1);
    core::Rng rng(seed + 2);
    for (cv::Mat* m : {&L, &R})
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) m->at<uchar>(y, x) = cv::saturate_cast<uchar>(m->at<uchar>(y, x) + rng.normal(0, 2));
  }
};

TEST(BlockMatching, FrontoParallelPlaneIsRecoveredExactlySeed21) {
  const cv::Mat L = random_texture(160, 100, 21);
  const cv::Mat R = shift_left(L, 9, 22);
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;  // the reference SAD of [Diss §3.2.2]
  o.num_disparities = 16;
  const DisparityMap m = match_blocks(L, R, o);
  EXPECT_EQ(m.searched_px, (160 - 5 - (15 + 5)) * (100 - 10));
  EXPECT_GT(m.density(), 0.99);
  EXPECT_GT(correct_fraction(m, cv::Mat(100, 160, CV_32F, cv::Scalar(9)), 0.0), 0.99);
  // Nothing outside the searched area.
  EXPECT_EQ(m.valid.at<uchar>(50, 10), 0);
  EXPECT_EQ(m.disparity_px.at<float>(50, 10), kInvalidDisparity);
}

TEST(BlockMatching, GainMatchingMakesADoubledGainRightImageMatchSeed31) {
  // A low-contrast texture in [50, 100]: doubled, every right pixel is brighter than every left one, so plain SAD
  // sum |I_L - 2 I_R'| = 2 sum I_R' - sum I_L prefers the darkest window instead of the matching one.
  const cv::Mat L = random_texture(160, 100, 31, 50, 100);
  cv::Mat R = shift_left(L, 7, 32, 50, 100);
  R.convertTo(R, CV_8U, 2.0);
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;  // the reference SAD of [Diss §3.2.2]
  o.num_disparities = 16;
  const DisparityMap with = match_blocks(L, R, o);
  EXPECT_NEAR(with.gain, 0.5, 0.01);  // ratio of means; the right image's fresh strip differs a little
  const cv::Mat truth(100, 160, CV_32F, cv::Scalar(7));
  EXPECT_GT(correct_fraction(with, truth, 0.0), 0.97);
  o.match_gain = false;
  const DisparityMap without = match_blocks(L, R, o);
  EXPECT_DOUBLE_EQ(without.gain, 1.0);
  EXPECT_LT(correct_fraction(without, truth, 0.0), 0.5) << "SAD without gain matching should fail here";
}

TEST(BlockMatching, LeftRightCheckRemovesTheOccludedBandSeed41) {
  const RaisedSquare scene(41);
  const cv::Mat &L = scene.L, &R = scene.R;
  const cv::Rect sq = scene.sq;
  constexpr int d_bg = RaisedSquare::d_bg, d_fg = RaisedSquare::d_fg;
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;  // the reference SAD of [Diss §3.2.2]
  o.num_disparities = 20;
  const DisparityMap checked = match_blocks(L, R, o);
  o.left_right_check = false;
  const DisparityMap unchecked = match_blocks(L, R, o);
  // The occluded band: columns sq.x - (d_fg - d_bg) .. sq.x - 1, away from the top and bottom edges.
  int band = 0, kept_checked = 0, kept_unchecked = 0;
  for (int y = sq.y + 6; y < sq.y + sq.height - 6; ++y)
    for (int x = sq.x - (d_fg - d_bg); x < sq.x; ++x) {
      ++band;
      kept_checked += checked.valid.at<uchar>(y, x) != 0;
      kept_unchecked += unchecked.valid.at<uchar>(y, x) != 0;
    }
  EXPECT_EQ(kept_unchecked, band) << "without the check every pixel gets some disparity";
  EXPECT_LT(kept_checked, 0.3 * band) << "the check removes most of the occluded band";
  EXPECT_GT(checked.rejected_by_check_px, 0);
  // Away from the band, the square and the background keep their true disparities.
  EXPECT_TRUE(checked.valid.at<uchar>(60, 125));
  EXPECT_EQ(checked.disparity_px.at<float>(60, 125), d_fg);
  EXPECT_TRUE(checked.valid.at<uchar>(60, 50));
  EXPECT_EQ(checked.disparity_px.at<float>(60, 50), d_bg);
}

TEST(BlockMatching, LeftRightCheckRemovesMuchOfATexturelessPatchNoiseSeed51Sigma2) {
  // A flat grey patch with only sensor noise (sigma 2 grey levels): its SAD minima are set by noise. Neighbouring
  // windows share most pixels, so the left and right searches often land on the same noise minimum: the check
  // removes a large share of the patch, not all of it ([Diss Fig. 3.3] keeps some noise too), and next to nothing
  // where there is texture.
  constexpr int d = NoisyFlatPatch::d;
  const NoisyFlatPatch pair(51);
  const cv::Mat &L = pair.L, &R = pair.R;
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;  // the reference SAD of [Diss §3.2.2]
  o.num_disparities = 24;
  const DisparityMap checked = match_blocks(L, R, o);
  o.left_right_check = false;
  const DisparityMap unchecked = match_blocks(L, R, o);
  auto count = [&](const cv::Rect& r, int* wrong_unchecked) {
    int kept = 0;
    *wrong_unchecked = 0;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) {
        *wrong_unchecked += unchecked.disparity_px.at<float>(y, x) != d;
        kept += checked.valid.at<uchar>(y, x) != 0;
      }
    return kept;
  };
  const cv::Rect flat(80, 40, 40, 40);      // the patch minus a window's half width
  const cv::Rect textured(150, 20, 40, 80);  // right of the patch
  int wrong_flat = 0, wrong_textured = 0;
  const int kept_flat = count(flat, &wrong_flat), kept_textured = count(textured, &wrong_textured);
  EXPECT_GT(wrong_flat, flat.area() / 2) << "noise alone decides the unchecked disparities";
  EXPECT_EQ(wrong_textured, 0);
  const double removed_flat = 1.0 - static_cast<double>(kept_flat) / flat.area();
  const double removed_textured = 1.0 - static_cast<double>(kept_textured) / textured.area();
  EXPECT_GT(removed_flat, 0.4);
  EXPECT_LT(removed_textured, 0.01);
}

TEST(BlockMatching, TextureThresholdRemovesTheTexturelessPatchNoiseSeed54Sigma2) {
  // Beyond [Diss]: noise of sigma 2 gives a mean |dI/dx| of about 2 * sqrt(2) * 0.8 = 2.3 grey levels; a threshold of
  // 5 removes the flat patch and keeps the texture (mean |dI/dx| of the test texture is tens of grey levels).
  const NoisyFlatPatch pair(54);
  const cv::Mat &L = pair.L, &R = pair.R;
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;  // the reference SAD of [Diss §3.2.2]
  o.num_disparities = 24;
  o.min_texture = 5;
  const DisparityMap m = match_blocks(L, R, o);
  EXPECT_EQ(cv::countNonZero(m.valid(cv::Rect(80, 40, 40, 40))), 0);
  EXPECT_GT(m.rejected_by_texture_px, 40 * 40);
  const cv::Rect textured(150, 20, 40, 80);
  EXPECT_EQ(cv::countNonZero(m.valid(textured)), textured.area());
}

TEST(StereoEngines, NamesParseBackAndOthersAreRefused) {
  for (StereoEngine e : {StereoEngine::sad, StereoEngine::bm, StereoEngine::sgbm}) EXPECT_EQ(parse_engine(engine_name(e)), e);
  EXPECT_FALSE(parse_engine("BM").has_value());
  EXPECT_FALSE(parse_engine("").has_value());
}

TEST(StereoEngines, OpenCvEnginesRecoverAFrontoParallelPlaneToASixteenthSeed21) {
  const cv::Mat L = random_texture(160, 100, 21);
  const cv::Mat R = shift_left(L, 9, 22);
  for (StereoEngine e : {StereoEngine::bm, StereoEngine::sgbm}) {
    BlockMatchingOptions o;
    o.engine = e;
    o.num_disparities = 16;
    const DisparityMap m = match_blocks(L, R, o);
    EXPECT_EQ(m.searched_px, (160 - 5 - (15 + 5)) * (100 - 10)) << engine_name(e);  // the same area as sad
    EXPECT_GT(m.density(), 0.95) << engine_name(e);
    EXPECT_GT(correct_fraction(m, cv::Mat(100, 160, CV_32F, cv::Scalar(9)), 0.25), 0.95) << engine_name(e);
    EXPECT_EQ(m.valid.at<uchar>(50, 10), 0) << engine_name(e);  // outside the searched area
    EXPECT_EQ(m.rejected_by_check_px, 0) << engine_name(e);   // counted by sad only
    for (int y = 0; y < m.disparity_px.rows; ++y)
      for (int x = 0; x < m.disparity_px.cols; ++x)
        if (m.valid.at<uchar>(y, x)) {
          const float d16 = 16.f * m.disparity_px.at<float>(y, x);
          ASSERT_EQ(d16, std::round(d16)) << engine_name(e) << ": not a multiple of 1/16 px";
        }
  }
}

TEST(StereoEngines, OpenCvEnginesAgreeWithTheSadOracleOnARaisedSquareSeed43) {
  // The hand-written SAD is [Diss §3.2.2] exactly: where it and an OpenCV engine both keep a disparity, they agree
  // to a pixel almost everywhere, and both find the square and the background.
  const RaisedSquare scene(43);
  BlockMatchingOptions o;
  o.engine = StereoEngine::sad;
  o.num_disparities = 32;
  const DisparityMap sad = match_blocks(scene.L, scene.R, o);
  for (StereoEngine e : {StereoEngine::bm, StereoEngine::sgbm}) {
    o.engine = e;
    const DisparityMap m = match_blocks(scene.L, scene.R, o);
    int both = 0, agree = 0;
    for (int y = 0; y < RaisedSquare::H; ++y)
      for (int x = 0; x < RaisedSquare::W; ++x)
        if (sad.valid.at<uchar>(y, x) && m.valid.at<uchar>(y, x)) {
          ++both;
          agree += std::abs(sad.disparity_px.at<float>(y, x) - m.disparity_px.at<float>(y, x)) <= 1.f;
        }
    EXPECT_GT(both, sad.searched_px / 2) << engine_name(e);
    EXPECT_GT(agree, 0.98 * both) << engine_name(e);
    EXPECT_NEAR(m.disparity_px.at<float>(60, 125), RaisedSquare::d_fg, 0.5) << engine_name(e);
    EXPECT_NEAR(m.disparity_px.at<float>(60, 60), RaisedSquare::d_bg, 0.5) << engine_name(e);
  }
}

TEST(StereoEngines, OpenCvEnginesGiveTheSameBytesOnOneAndTwoThreadsSeed61) {
  const cv::Mat L = random_texture(320, 240, 61);
  const cv::Mat R = shift_left(L, 11, 62);
  const int threads = cv::getNumThreads();
  for (StereoEngine e : {StereoEngine::bm, StereoEngine::sgbm}) {
    BlockMatchingOptions o;
    o.engine = e;
    o.num_disparities = 32;
    o.uniqueness_ratio = 10;
    o.speckle_window_px = 50;
    cv::setNumThreads(1);
    const DisparityMap one = match_blocks(L, R, o);
    cv::setNumThreads(2);
    const DisparityMap two = match_blocks(L, R, o);
    EXPECT_EQ(cv::norm(one.disparity_px, two.disparity_px, cv::NORM_INF), 0.0) << engine_name(e);
  }
  cv::setNumThreads(threads);
}

TEST(StereoEngines, UniquenessAndSpeckleFilteringRemoveTexturelessNoiseAndKeepTextureSeed57) {
  // Beyond [Diss]: a flat grey patch with sensor noise (sigma 2) matches anywhere. OpenCV's uniqueness test and
  // speckle filter remove much of it; the textured surround keeps its disparities.
  const NoisyFlatPatch pair(57);
  const cv::Mat &L = pair.L, &R = pair.R;
  const cv::Rect flat(80, 40, 40, 40), textured(150, 20, 40, 80);
  BlockMatchingOptions o;
  o.engine = StereoEngine::bm;
  o.num_disparities = 32;
  const DisparityMap plain = match_blocks(L, R, o);
  o.uniqueness_ratio = 15;
  o.speckle_window_px = 100;
  const DisparityMap filtered = match_blocks(L, R, o);
  EXPECT_LT(cv::countNonZero(filtered.valid(flat)), 0.5 * cv::countNonZero(plain.valid(flat)));
  EXPECT_GT(cv::countNonZero(filtered.valid(textured)), 0.99 * textured.area());
}

TEST(StereoEngines, StereoBmFiltersOnlyRemoveDisparitiesSeed58) {
  // The defaults are the diss preset's StereoBM plus its filters: each filter (uniqueness, speckles, its own texture
  // threshold) drops disparities and changes none, so the filtered map is the unfiltered one on fewer pixels, but
  // for a few that come back: StereoBM's left-right check runs after the uniqueness and texture tests, and a pixel
  // it removed for a rival left pixel with a lower cost keeps its disparity once that rival is filtered out.
  const NoisyFlatPatch pair(58);
  BlockMatchingOptions o;
  ASSERT_EQ(o.engine, StereoEngine::bm);  // the default engine
  o.num_disparities = 32;
  const DisparityMap plain = match_blocks(pair.L, pair.R, o);
  o.uniqueness_ratio = 15;
  o.speckle_window_px = 100;
  o.bm_texture_threshold = 200;
  const DisparityMap filtered = match_blocks(pair.L, pair.R, o);
  int kept = 0, changed = 0, added = 0;
  for (int y = 0; y < pair.L.rows; ++y)
    for (int x = 0; x < pair.L.cols; ++x) {
      if (!filtered.valid.at<uchar>(y, x)) continue;
      ++kept;
      if (!plain.valid.at<uchar>(y, x)) {
        ++added;
        continue;
      }
      changed += filtered.disparity_px.at<float>(y, x) != plain.disparity_px.at<float>(y, x);
    }
  EXPECT_GT(kept, 0);
  EXPECT_LT(added, 0.002 * kept);
  EXPECT_EQ(changed, 0);
  EXPECT_LT(cv::countNonZero(filtered.valid), cv::countNonZero(plain.valid));
}

TEST(StereoEngines, StereoBmRecoversThePlaneWithEitherPrefilterSeed22) {
  const cv::Mat L = random_texture(160, 100, 23);
  const cv::Mat R = shift_left(L, 9, 24);
  BlockMatchingOptions o;
  o.num_disparities = 16;
  for (BmPrefilter f : {BmPrefilter::xsobel, BmPrefilter::normalized}) {
    o.prefilter = f;
    const DisparityMap m = match_blocks(L, R, o);
    EXPECT_GT(m.density(), 0.95);
    EXPECT_GT(correct_fraction(m, cv::Mat(100, 160, CV_32F, cv::Scalar(9)), 0.25), 0.95);
  }
}

TEST(BlockMatching, BadInputThrows) {
  const cv::Mat a(20, 30, CV_8U, cv::Scalar(0)), b(20, 31, CV_8U, cv::Scalar(0));
  EXPECT_THROW(match_blocks(a, b), Error);
  EXPECT_THROW(match_blocks(cv::Mat(), cv::Mat()), Error);
  BlockMatchingOptions o;
  o.block_size = 10;
  EXPECT_THROW(match_blocks(a, a, o), Error);
  // The OpenCV engines' own limits are named: 16-disparity groups, StereoBM's smallest window; and OpenCV's filters'
  // settings are bounded for every engine.
  auto message = [](const BlockMatchingOptions& bad) { return bad.validate().value_or(""); };
  BlockMatchingOptions bm;
  bm.engine = StereoEngine::bm;
  bm.num_disparities = 20;
  EXPECT_NE(message(bm).find("multiple of 16 for the bm engine"), std::string::npos) << message(bm);
  bm.num_disparities = 16;
  bm.block_size = 3;
  EXPECT_NE(message(bm).find(">= 5 for the bm engine"), std::string::npos) << message(bm);
  bm.block_size = 11;
  bm.prefilter_cap = 64;
  EXPECT_NE(message(bm).find("prefilter_cap must be in [1, 63]"), std::string::npos) << message(bm);
  bm.prefilter_cap = 31;
  bm.prefilter_size = 4;
  EXPECT_NE(message(bm).find("prefilter_size must be odd"), std::string::npos) << message(bm);
  bm.prefilter_size = 9;
  bm.bm_texture_threshold = -1;
  EXPECT_TRUE(bm.validate().has_value());
  BlockMatchingOptions sgbm;
  sgbm.engine = StereoEngine::sgbm;
  sgbm.block_size = 3;
  EXPECT_FALSE(sgbm.validate().has_value());
  sgbm.min_disparity = 2040;
  EXPECT_NE(message(sgbm).find("<= 2048"), std::string::npos) << message(sgbm);
  BlockMatchingOptions filters;
  filters.uniqueness_ratio = 101;
  EXPECT_TRUE(filters.validate().has_value());
  filters.uniqueness_ratio = 0;
  filters.speckle_window_px = -1;
  EXPECT_TRUE(filters.validate().has_value());
  EXPECT_THROW(to_gray(cv::Mat(4, 4, CV_32F)), Error);
}

TEST(BlockMatching, TooSmallForTheRangeSearchesNothing) {
  const cv::Mat a = random_texture(40, 20, 3);
  const DisparityMap m = match_blocks(a, a);  // 64 disparities do not fit in 40 columns
  EXPECT_EQ(m.searched_px, 0);
  EXPECT_EQ(cv::countNonZero(m.valid), 0);
  EXPECT_EQ(m.density(), 0.0);
}

}  // namespace
}  // namespace clothsense::stereo
