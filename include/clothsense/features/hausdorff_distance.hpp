#pragma once
/// \file hausdorff_distance.hpp
/// Exact Hausdorff distance between two sets of pixels (edge maps), through Euclidean distance
/// transforms, and a brute-force version that tests check it against ([Diss Eq. 3.1], f3 and f4).
///
///   h(A, B) = max_{a in A} min_{b in B} ||a - b||        (directed, pixels)
///   H(A, B) = max(h(A, B), h(B, A))                       (symmetric Hausdorff distance)
///
/// The distance transform of B gives min_{b in B} ||p - b|| at every pixel p exactly ([Felzenszwalb04],
/// OpenCV's DIST_L2 with DIST_MASK_PRECISE), so h(A, B) is the maximum of that map over A: no sampling.

#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace clothsense::features {

/// A set of pixels (x, y) = (column, row); edge pixels of an edge map in raster order.
using EdgePoints = std::vector<cv::Point>;

inline constexpr double kInfiniteDistance = std::numeric_limits<double>::infinity();

/// The non-zero pixels of an 8-bit single-channel map, in raster order. Throws clothsense::Error on
/// another image type.
EdgePoints edge_points(const cv::Mat& edges);

/// Axis-aligned bounding box of the points (empty Rect for no points).
cv::Rect bounding_box(const EdgePoints& points);

/// The exact Euclidean distance map of `points` over `window` (CV_32F, window.size()): element
/// (r, c) = distance in pixels from (window.x + c, window.y + r) to the nearest point. Every point
/// must lie inside `window` (throws clothsense::Error otherwise, or when `points` is empty).
cv::Mat distance_map(const EdgePoints& points, const cv::Rect& window);

/// h(A, B) read from B's distance map: max over A of the map at a - window.tl(). Every point of A
/// must lie inside the map's window (throws clothsense::Error otherwise). 0 for an empty A.
double directed_hausdorff(const EdgePoints& a, const cv::Mat& distance_map_b, cv::Point window_tl = {0, 0});

/// H(A, B), exact, through the distance maps of A and B over the bounding box of A ∪ B.
/// H(∅, ∅) = 0; H(∅, B) = kInfiniteDistance for a non-empty B.
double hausdorff_distance(const EdgePoints& a, const EdgePoints& b);

/// H(A, B) by the definition, O(|A|·|B|): the oracle for tests.
double hausdorff_distance_brute_force(const EdgePoints& a, const EdgePoints& b);

}  // namespace clothsense::features
