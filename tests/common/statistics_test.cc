#include "whirl/common/statistics.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace whirl {
namespace {

TEST(StatisticsTest, MedianOfOddAndEvenCountsSkippingNonFinite) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Median({5, nan, 1, inf, 3}), 3);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_TRUE(std::isnan(Median({nan})));
}

TEST(StatisticsTest, PercentileIsTheNearestRank) {
  const std::vector<double> v = {10, 0, 5, 20, 15};  // sorted 0 5 10 15 20
  EXPECT_EQ(Percentile(v, 0.0), 0);
  EXPECT_EQ(Percentile(v, 1.0), 20);
  EXPECT_EQ(Percentile(v, 0.5), 10);
  EXPECT_EQ(Percentile(v, 0.9), 20);  // rank round(3.6) = 4
  EXPECT_EQ(Percentile(v, 0.6), 10);  // rank round(2.4) = 2
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
}

}  // namespace
}  // namespace whirl
