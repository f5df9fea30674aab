#pragma once
/// \file json_number.hpp
/// Integers read from JSON files. nlohmann's `get<int>()` casts a float such as 1e300 to int, which is undefined
/// behaviour; every reader of an integer field uses json_integer instead.

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

/// The integer in `value` as T. An integral float (3.0) is accepted. Throws clothsense::Error naming `path` and
/// `field` when `value` is not a number, not an integer, or outside T's range.
template <class T>
T json_integer(const nlohmann::json& value, const std::string& path, const std::string& field) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  auto fail = [&]() -> T {
    std::string got = value.dump();
    if (got.size() > 40) got = got.substr(0, 40) + "...";
    throw Error(path, "field \"" + field + "\" must be an integer in " + std::to_string(std::numeric_limits<T>::min()) +
                          " .. " + std::to_string(std::numeric_limits<T>::max()) + ", got " + got);
  };
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    return v <= static_cast<std::uint64_t>(std::numeric_limits<T>::max()) ? static_cast<T>(v) : fail();
  }
  if (value.is_number_integer()) {
    const auto v = value.get<std::int64_t>();
    if constexpr (std::is_unsigned_v<T>) {
      return v >= 0 && static_cast<std::uint64_t>(v) <= std::numeric_limits<T>::max() ? static_cast<T>(v) : fail();
    } else {
      return v >= std::numeric_limits<T>::min() && v <= std::numeric_limits<T>::max() ? static_cast<T>(v) : fail();
    }
  }
  if (value.is_number_float()) {
    const double v = value.get<double>();
    // The bounds as doubles: min is a power of two (exact); max + 1 is one too.
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi_excl = 2.0 * static_cast<double>(std::numeric_limits<T>::max() / 2 + 1);
    return std::isfinite(v) && v == std::floor(v) && v >= lo && v < hi_excl ? static_cast<T>(v) : fail();
  }
  return fail();
}

/// An array of integers (json_integer for each element, named "<field>[i]").
template <class T>
std::vector<T> json_integers(const nlohmann::json& value, const std::string& path, const std::string& field) {
  if (!value.is_array()) throw Error(path, "field \"" + field + "\" must be an array of integers");
  std::vector<T> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i)
    out.push_back(json_integer<T>(value[i], path, field + "[" + std::to_string(i) + "]"));
  return out;
}

}  // namespace clothsense::core
