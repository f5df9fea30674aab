#pragma once
/// \file pile_analysis_json.hpp
/// A pile analysis as the JSON `clothsense isolate` prints (docs/formats.md, "Isolation output").

#include <nlohmann/json.hpp>

#include "clothsense/isolation/pile_analysis.hpp"

namespace clothsense::isolation {

/// `path` ("stereo" when the analysis has a disparity map, else "rgbd"), image size, segmentation, every foreground
/// region (label, area, bbox, valid pixels, mean depth / height / disparity, score, eligible, above_fraction with the
/// support-plane foreground), the largest region's fraction, `top` ({index, label} or null), `grasp` (pixel,
/// clearance, depth, camera and world point, or null), `no_top` (null, or {reason, message} saying why there is no
/// top item) and, for RGB-D, `support` ({source: pose / fitted / none, plane_camera {normal, offset_m} or null,
/// inlier_fraction or null}).
nlohmann::json pile_analysis_json(const PileAnalysis& analysis);

}  // namespace clothsense::isolation
