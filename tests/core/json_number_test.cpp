#include "clothsense/core/json_number.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace clothsense::core {
namespace {

using nlohmann::json;

TEST(JsonInteger, IntegersAndIntegralFloatsInRangeAreRead) {
  EXPECT_EQ(json_integer<int>(json(-7), "f", "x"), -7);
  EXPECT_EQ(json_integer<int>(json(3.0), "f", "x"), 3);
  EXPECT_EQ(json_integer<int>(json(2147483647), "f", "x"), 2147483647);
  EXPECT_EQ(json_integer<int>(json(-2147483648.0), "f", "x"), -2147483647 - 1);
  EXPECT_EQ(json_integer<std::uint64_t>(json(std::uint64_t{18446744073709551615u}), "f", "x"), 18446744073709551615u);
  EXPECT_EQ(json_integer<std::int64_t>(json(-9223372036854775807 - 1), "f", "x"), -9223372036854775807 - 1);
  EXPECT_EQ(json_integers<int>(json::parse("[1, 2.0, -3]"), "f", "x"), (std::vector<int>{1, 2, -3}));
}

// get<int>() of these casts a double or a wider integer to int: undefined behaviour, found by the fuzz targets.
TEST(JsonInteger, OutOfRangeFractionalOrNonNumbersAreNamedErrors) {
  for (const char* text :
       {"1e300", "-1e300", "2147483648", "-2147483649", "2147483648.0", "0.5", "\"3\"", "null", "[1]", "true"}) {
    try {
      json_integer<int>(json::parse(text), "model.json", "dimension");
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("model.json: field \"dimension\" must be an integer", 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(json_integer<std::uint64_t>(json(-1), "f", "x"), Error);
  EXPECT_THROW(json_integer<std::uint64_t>(json(1.8446744073709552e19), "f", "x"), Error);   // 2^64
  EXPECT_THROW(json_integer<std::int64_t>(json(9.223372036854775808e18), "f", "x"), Error);  // 2^63
  EXPECT_THROW(json_integers<int>(json::parse("[1, 1e10]"), "f", "x"), Error);
  EXPECT_THROW(json_integers<int>(json(1), "f", "x"), Error);
}

}  // namespace
}  // namespace clothsense::core
