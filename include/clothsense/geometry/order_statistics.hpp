#pragma once
/// \file order_statistics.hpp
/// Medians and percentiles as order statistics: the value of a given rank among n values, never an average of two,
/// so the result is always one of the values (a depth reading, say).
///
/// Usage: `const float mu = geometry::median_in_place(depths);`
///        `std::sort(z.begin(), z.end()); const double lo = geometry::percentile_of_sorted(z, 5);`

#include <algorithm>
#include <cstddef>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::geometry {

/// The median of `values`: the value of rank floor(n / 2) (0-based; for even n the upper of the two middle values).
/// Reorders `values` (std::nth_element, O(n)). Throws clothsense::Error when `values` is empty.
template <class T>
T median_in_place(std::vector<T>& values) {
  if (values.empty()) throw Error("median_in_place", "no values");
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

/// The value of rank floor(n * percent / 100) (0-based) of `sorted` (ascending); percent in [0, 100), so 50 gives
/// the median of median_in_place. Throws clothsense::Error when `sorted` is empty or percent is out of range.
template <class T>
T percentile_of_sorted(const std::vector<T>& sorted, int percent) {
  if (sorted.empty()) throw Error("percentile_of_sorted", "no values");
  if (percent < 0 || percent >= 100) throw Error("percentile_of_sorted", "percent must be in [0, 100)");
  return sorted[sorted.size() * static_cast<std::size_t>(percent) / 100];
}

}  // namespace clothsense::geometry
