// The one percentile definition (nearest rank) on arrays small enough to check by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "edgestamp/core/percentile.hpp"

namespace edgestamp {
namespace {

TEST(Percentile, RankIsCeilOfPTimesNWithinOneToN) {
  EXPECT_EQ(percentile_rank(10, 0.0), 1u);
  EXPECT_EQ(percentile_rank(10, 0.05), 1u);
  EXPECT_EQ(percentile_rank(10, 0.1), 1u);
  EXPECT_EQ(percentile_rank(10, 0.11), 2u);
  EXPECT_EQ(percentile_rank(10, 0.5), 5u);
  EXPECT_EQ(percentile_rank(10, 0.99), 10u);
  EXPECT_EQ(percentile_rank(10, 1.0), 10u);
  EXPECT_EQ(percentile_rank(0, 0.5), 0u);
  // Out of [0, 1] is clamped; NaN counts as 0.
  EXPECT_EQ(percentile_rank(10, -1.0), 1u);
  EXPECT_EQ(percentile_rank(10, 2.0), 10u);
  EXPECT_EQ(percentile_rank(10, std::nan("")), 1u);
}

TEST(Percentile, AWholeRankInDecimalIsThatRankDespiteBinaryRounding) {
  ASSERT_GT(0.07 * 100.0, 7.0);  // 7.000000000000001 in binary
  EXPECT_EQ(percentile_rank(100, 0.07), 7u);
  EXPECT_EQ(percentile_rank(300, 0.07), 21u);
  EXPECT_EQ(percentile_rank(10000, 0.9999), 9999u);
}

TEST(Percentile, OddCount) {
  const std::vector<double> sorted{1.0, 2.0, 3.0, 4.0, 5.0};
  EXPECT_EQ(percentile_of_sorted(sorted, 0.0), 1.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.5), 3.0);  // the middle sample
  EXPECT_EQ(percentile_of_sorted(sorted, 0.9), 5.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 1.0), 5.0);
}

TEST(Percentile, EvenCountTakesTheLowerMiddleNeverAnInterpolation) {
  const std::vector<double> sorted{10.0, 20.0, 30.0, 40.0};
  EXPECT_EQ(percentile_of_sorted(sorted, 0.0), 10.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.25), 10.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.26), 20.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.5), 20.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.75), 30.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 0.99), 40.0);
  EXPECT_EQ(percentile_of_sorted(sorted, 1.0), 40.0);
}

TEST(Percentile, OneSampleIsEveryPercentile) {
  const std::vector<double> one{7.5};
  for (double p : {0.0, 0.01, 0.5, 0.99, 1.0}) EXPECT_EQ(percentile_of_sorted(one, p), 7.5) << p;
}

TEST(Percentile, NoSampleIsNaN) {
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(percentile_of_sorted(none, 0.5)));
  EXPECT_TRUE(std::isnan(percentile(none, 0.0)));
  EXPECT_TRUE(std::isnan(percentile(none, 1.0)));
}

TEST(Percentile, UnsortedGivesWhatSortedGives) {
  std::vector<double> values;
  for (int i = 0; i < 101; ++i) values.push_back(static_cast<double>((i * 37) % 101));
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  for (double p : {0.0, 0.01, 0.1, 0.5, 0.9, 0.99, 0.9999, 1.0}) {
    std::vector<double> copy = values;
    EXPECT_EQ(percentile(copy, p), percentile_of_sorted(sorted, p)) << p;
  }
  EXPECT_EQ(percentile_of_sorted(sorted, 0.5), 50.0);   // rank 51 of 0..100
  EXPECT_EQ(percentile_of_sorted(sorted, 0.99), 99.0);  // rank 100
  EXPECT_EQ(percentile_of_sorted(sorted, 1.0), 100.0);
}

}  // namespace
}  // namespace edgestamp
