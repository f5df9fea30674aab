#pragma once
/// \file flap_planner.hpp
/// Beyond [Diss] (issue 19): a pull planned from the depth image alone that opens a flap. The cloth raised above
/// the flat threshold (PC_flat's mu, [Diss Eq. 4.4]) is a second layer; where that layer meets the cloth's outline
/// lies the fold line, and the raised pixel farthest from it is the top layer's free corner. The pull grasps that
/// corner and puts it down mirrored across the fold line, so the flap lies open. Where no raised region meets the
/// outline (a crumple in the middle), [Diss]'s phase-2 pull is used instead.

#include <cstdint>
#include <opencv2/core.hpp>

#include "clothsense/unfolding/height_image.hpp"
#include "clothsense/unfolding/unfold_planner.hpp"

namespace clothsense::unfolding {

/// What the flap planner saw.
struct FlapAnalysis {
  cv::Mat raised;                  ///< CV_8U: cloth at or above raised_threshold_m, speckle removed
  double raised_threshold_m = 0;   ///< min(pc_flat_mu_m, fold_layer_ratio · single-layer height) [m]
  cv::Mat flap;                    ///< CV_8U: the largest raised region
  int fold_pixels = 0;             ///< flap pixels on the cloth's outline (the fold line's support)
  cv::Point2d fold_point{0, 0};    ///< a point of the fold line [px]
  cv::Point2d fold_direction{1, 0};  ///< its unit direction
  cv::Point tip{0, 0};             ///< the flap pixel farthest from the fold line
  bool found = false;              ///< a flap meeting the outline was found
};

/// Finds the flap: of the four largest raised regions, the first that meets the outline in at least
/// `min_fold_pixels` along a straight segment (a folded corner: the fold line is that segment) or whose edge inside
/// the cloth is straight (a folded band, a cuff: the fold line is parallel to that hem through the farthest outline
/// contact, the free corner on the hem); without either, the largest region's contact fitted as it is. Throws
/// clothsense::Error on an invalid image.
FlapAnalysis analyse_flap(const HeightImage& image, const UnfoldOptions& options, int min_fold_pixels = 8);

/// The flap pull: grasp a tenth of the way from the free corner toward the fold line (on the top layer), put it
/// down mirrored across the fold line. Without a flap, [Diss]'s phase-2 plan (plan_phase2 with `seed`); the note
/// says which. `analysis` (optional) receives what the planner saw.
PlanResult plan_flap(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options,
                     FlapAnalysis* analysis = nullptr);

/// The next pull of the planner options.planner names: plan_flap or [Diss]'s plan_phase2.
PlanResult plan_next(const HeightImage& image, std::uint64_t seed, const UnfoldOptions& options);

}  // namespace clothsense::unfolding
