#pragma once
/// \file block_matching.hpp
/// Window-based sum-of-absolute-differences (SAD) stereo with gain matching and a left-right consistency
/// check [Diss §3.2.2], on OpenCV's StereoBM (the default engine) or the SAD matcher written here (the reference).

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace clothsense::stereo {

/// Disparity value of a pixel without a (kept) disparity.
constexpr float kInvalidDisparity = -1.0f;
/// Largest disparity a search may reach, min_disparity + num_disparities [px]: far beyond any image width, and small
/// enough that no index arithmetic overflows.
constexpr int kMaxDisparityPx = 8192;

/// The matcher behind match_blocks. Every engine gets the same grey images after gain matching, the same search
/// range and left-right tolerance, and the same texture threshold (min_texture).
enum class StereoEngine {
  /// The SAD matcher written here, [Diss §3.2.2] to the letter (grey levels, integer disparities, the right image's
  /// own argmin for the left-right check). Neither the defaults nor the diss preset use it: it is the reference the
  /// tests check the OpenCV engines against, and a row of the isolation experiment's comparison.
  sad,
  /// OpenCV's StereoBM, the engine of the defaults and of the diss preset: the same 11x11 SAD with running sums,
  /// gain matching before it and disp12MaxDiff as the left-right check. Departure from [Diss §3.2.2]: it matches
  /// x-Sobel-prefiltered images clipped to +-prefilter_cap, not grey levels, and its check compares the left
  /// disparities that land on one right pixel (validateDisparity) instead of the right image's own argmin; 1/16 px.
  bm,
  sgbm,  ///< beyond [Diss]: OpenCV's semi-global matcher (StereoSGBM, 5 paths); 1/16 px
};

/// How StereoBM prefilters both images before its SAD (OpenCV's preFilterType).
enum class BmPrefilter {
  xsobel,      ///< horizontal Sobel response, clipped to +-prefilter_cap (OpenCV's default)
  normalized,  ///< I - local mean over prefilter_size x prefilter_size, clipped to +-prefilter_cap
};

/// "sad", "bm", "sgbm".
const char* engine_name(StereoEngine engine);
/// The engine of a name engine_name gives; nullopt for any other string.
std::optional<StereoEngine> parse_engine(const std::string& name);

/// Settings of the matcher. Defaults are [Diss §3.2.2]'s on StereoBM with every filter off (the diss preset's
/// stereo); isolation::filtered_stereo_options() gives the skill's defaults.
struct BlockMatchingOptions {
  StereoEngine engine = StereoEngine::bm;  ///< the matcher (bm: OpenCV's StereoBM; sad: the reference)
  int block_size = 11;            ///< side of the square SAD window [px], odd [Diss §3.2.2: 11x11]
  int min_disparity = 0;          ///< smallest disparity searched [px]
  int num_disparities = 64;       ///< disparities searched: min .. min + num - 1 [px]
  bool match_gain = true;         ///< scale the right image's grey levels to the left's mean [Diss §3.2.2]
  bool left_right_check = true;   ///< keep only disparities consistent both ways [Diss §3.2.2]
  /// Largest |d_L(x) - d_R(x - d_L(x))| [px] the check accepts. [Diss §3.2.2] gives no tolerance; 1 px is the
  /// usual allowance for integer disparities (OpenCV's disp12MaxDiff, [Brown03]).
  int left_right_max_diff = 1;
  /// Beyond [Diss]: drop disparities where the left window has less texture than this, measured as the window's mean
  /// of |I_L(x+1, y) - I_L(x, y)| [grey levels] (a textureless patch matches anywhere; the left-right check alone keeps
  /// about half of such guesses). 0 = off ([Diss]).
  double min_texture = 0;
  /// Beyond [Diss], bm and sgbm only: OpenCV's uniqueness test, the best cost must beat every disparity more than
  /// 1 px away by this margin [%]; 0 = off.
  int uniqueness_ratio = 0;
  /// Beyond [Diss], bm and sgbm only: OpenCV's speckle filter removes connected regions of fewer pixels than this
  /// whose disparities stay within speckle_range_px of their neighbours'; 0 = off.
  int speckle_window_px = 0;
  int speckle_range_px = 2;  ///< bm and sgbm: the largest disparity step inside one speckle region [px]
  BmPrefilter prefilter = BmPrefilter::xsobel;  ///< bm only: OpenCV's preFilterType
  int prefilter_size = 9;    ///< bm only, normalized prefilter: the local-mean window [px], odd, 5..255
  int prefilter_cap = 31;    ///< bm only: the prefiltered levels are clipped to +-this, 1..63
  /// bm only: OpenCV's own texture threshold, the window's sum of |prefiltered level| must reach it; 0 = off.
  int bm_texture_threshold = 0;

  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// Disparity of the left image.
struct DisparityMap {
  /// CV_32F, left image size [px]: integers from sad, multiples of 1/16 from bm and sgbm; kInvalidDisparity where none
  cv::Mat disparity_px;
  cv::Mat valid;               ///< CV_8U, 255 where disparity_px holds a kept disparity
  double gain = 1.0;           ///< factor the right image's grey levels were multiplied by
  int searched_px = 0;         ///< pixels whose window and whole disparity range lie inside both images
  int rejected_by_check_px = 0;  ///< of those, disparities the left-right check removed (sad only: 0 otherwise)
  int rejected_by_texture_px = 0;  ///< of those, disparities the texture threshold removed (checked first)
  /// Fraction of the searched pixels that kept a disparity.
  double density() const { return searched_px > 0 ? static_cast<double>(cv::countNonZero(valid)) / searched_px : 0.0; }
};

/// 8-bit grey from BGR (CV_8UC3) or grey (CV_8UC1, returned as is). Throws clothsense::Error otherwise.
cv::Mat to_gray(const cv::Mat& image);

/// Gain g that makes the right image's mean grey level equal the left's: g = mean(I_L) / mean(I_R)
/// [Diss §3.2.2, "adjusting the gain of one image to match the other"]. 1 when the right image is black.
double estimate_gain(const cv::Mat& left_gray, const cv::Mat& right_gray);

/// SAD block matching of a rectified pair (left = reference): for each left pixel x the disparity
///   d_L(x) = argmin_d sum_{u in W(x)} |I_L(u) - g * I_R(u - d)|,  W(x) the block_size x block_size window,
/// and, with the left-right check, the right image's own best match d_R(x_r) = argmin_d C(x_r + d, d) from the same
/// cost volume; d_L(x) is kept only if |d_R(x - d_L(x)) - d_L(x)| <= left_right_max_diff [Diss §3.2.2]. Ties go to
/// the smaller disparity. Pixels whose window or disparity range leaves the image get no disparity.
/// That is engine sad, the reference. With engine bm (the default) or sgbm, OpenCV's matcher computes d_L on the same
/// images, with disp12MaxDiff = left_right_max_diff (-1 without the check), and bm's prefilter, texture threshold,
/// uniqueness and speckle filtering as set; only pixels of the same searched area keep a disparity, so densities
/// compare across engines.
/// Throws clothsense::Error when the images are empty, differ in size or type, or the options are invalid.
DisparityMap match_blocks(const cv::Mat& left, const cv::Mat& right, const BlockMatchingOptions& options = {});

}  // namespace clothsense::stereo
