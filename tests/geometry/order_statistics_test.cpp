#include "clothsense/geometry/order_statistics.hpp"

#include <gtest/gtest.h>

namespace clothsense::geometry {
namespace {

TEST(OrderStatistics, MedianIsTheValueOfRankHalfN) {
  std::vector<float> odd = {5, 1, 4, 2, 3};
  EXPECT_EQ(median_in_place(odd), 3.0f);
  std::vector<double> even = {5, 1, 4, 2};
  EXPECT_EQ(median_in_place(even), 4.0);  // rank 2 of 4: the upper middle value, no average
  std::vector<int> one = {7};
  EXPECT_EQ(median_in_place(one), 7);
  std::vector<double> none;
  EXPECT_THROW(median_in_place(none), Error);
}

TEST(OrderStatistics, PercentileOfSortedIsTheValueOfRankNPOver100) {
  std::vector<double> z;
  for (int i = 0; i < 250; ++i) z.push_back(0.01 * i);
  EXPECT_EQ(percentile_of_sorted(z, 0), z[0]);
  EXPECT_EQ(percentile_of_sorted(z, 5), z[12]);   // 250 * 5 / 100 = 12
  EXPECT_EQ(percentile_of_sorted(z, 50), z[125]);
  EXPECT_EQ(percentile_of_sorted(z, 99), z[247]);  // 250 * 99 / 100 = 247
  std::vector<double> copy = z;
  EXPECT_EQ(percentile_of_sorted(z, 50), median_in_place(copy));
  EXPECT_THROW(percentile_of_sorted(z, 100), Error);
  EXPECT_THROW(percentile_of_sorted(std::vector<double>{}, 50), Error);
}

}  // namespace
}  // namespace clothsense::geometry
