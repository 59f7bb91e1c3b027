// Nearest-rank percentiles, medians and number text.
#include <recede/statistics.hpp>

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace recede {
namespace {

TEST(Statistics, NearestRank) {
  const std::vector<double> v = {5, 1, 4, 2, 3};  // unsorted on purpose
  EXPECT_EQ(nearest_rank(v, 0.0), 1);
  EXPECT_EQ(nearest_rank(v, 0.2), 1);
  EXPECT_EQ(nearest_rank(v, 0.21), 2);
  EXPECT_EQ(nearest_rank(v, 0.5), 3);
  EXPECT_EQ(nearest_rank(v, 0.99), 5);
  EXPECT_EQ(nearest_rank(v, 1.0), 5);
  EXPECT_EQ(nearest_rank({1, 2, 3, 4}, 0.5), 2);  // the lower middle value
  EXPECT_TRUE(std::isnan(nearest_rank({}, 0.5)));
  EXPECT_EQ(nearest_rank({}, 0.5, 0.0), 0.0);
}

TEST(Statistics, MedianAveragesTheMiddlePair) {
  EXPECT_EQ(median({3, 1, 2}), 2);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(Statistics, NumberText) {
  EXPECT_EQ(format_number(0.123456789), "0.123457");
  EXPECT_EQ(format_number(0.123456789, 9), "0.123456789");
  EXPECT_EQ(format_number(2.5e-05, 6), "2.5e-05");
  EXPECT_EQ(format_number(1.0), "1");
  EXPECT_EQ(format_number(std::nan("")), "");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity(), 4, "-"), "-");
  EXPECT_EQ(format_number(1234567.891, 9), "1234567.89");
}

}  // namespace
}  // namespace recede
