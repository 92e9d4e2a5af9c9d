// The quantized baseline: exact where the counter is exact, warm-up, bad sample times.
#include <gtest/gtest.h>

#include "naive_difference.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 1e6;
constexpr double kRadPerCount = 0.01;

Sample sample_at(std::int64_t ticks, std::int64_t count) {
  return {ticks, count, nullptr, 0, 0, 0, 0};
}

TEST(NaiveDifference, ExactOnARamp) {
  NaiveDifferenceEstimator estimator(Axis{kClockHz, kRadPerCount});
  // 3 counts per 1 ms sample = 3000 counts/s = 30 rad/s.
  for (std::int64_t k = 0; k < 10; ++k) {
    const Estimate e = estimator.update(sample_at(k * 1000, 100 + 3 * k));
    EXPECT_DOUBLE_EQ(e.position, static_cast<double>(100 + 3 * k) * kRadPerCount);
    if (k >= 1) {
      EXPECT_NEAR(e.velocity, 30.0, 1e-12);
    }
    if (k >= 2) {
      EXPECT_NEAR(e.acceleration, 0.0, 1e-9);
      EXPECT_EQ(e.status, status::kValid);
    }
  }
}

TEST(NaiveDifference, SecondDifferenceOfAParabola) {
  NaiveDifferenceEstimator estimator(Axis{kClockHz, 1.0});
  // c[k] = k^2 counts at T = 1 ms: second difference 2 counts / T^2 = 2e6 counts/s^2.
  Estimate e{};
  for (std::int64_t k = 0; k < 5; ++k) e = estimator.update(sample_at(k * 1000, k * k));
  EXPECT_NEAR(e.acceleration, 2e6, 1e-6);
  EXPECT_NEAR(e.velocity, 7000.0, 1e-9);  // (16 - 9) counts / 1 ms: backward difference
}

TEST(NaiveDifference, WarmsUpForTwoSamples) {
  NaiveDifferenceEstimator estimator(Axis{kClockHz, kRadPerCount});
  EXPECT_EQ(estimator.update(sample_at(0, 5)).status, status::kValid | status::kWarmingUp);
  EXPECT_EQ(estimator.update(sample_at(1000, 6)).status, status::kValid | status::kWarmingUp);
  EXPECT_EQ(estimator.update(sample_at(2000, 7)).status, status::kValid);
  estimator.reset();
  const Estimate e = estimator.update(sample_at(3000, 8));
  EXPECT_EQ(e.status, status::kValid | status::kWarmingUp);
  EXPECT_EQ(e.velocity, 0.0);
}

TEST(NaiveDifference, SampleTimeNotAdvancingIsBadInputAndHoldsTheLastEstimate) {
  NaiveDifferenceEstimator estimator(Axis{kClockHz, kRadPerCount});
  estimator.update(sample_at(0, 0));
  const Estimate good = estimator.update(sample_at(1000, 2));
  const Estimate bad = estimator.update(sample_at(1000, 50));
  EXPECT_EQ(bad.status, status::kBadInput);  // not valid
  EXPECT_EQ(bad.position, good.position);
  EXPECT_EQ(bad.velocity, good.velocity);
}

}  // namespace
}  // namespace edgestamp
