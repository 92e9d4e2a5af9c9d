// The quantized baseline: exact where the counter is exact, warm-up, bad sample times.
#include <gtest/gtest.h>

#include <vector>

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

// A plain event stream of `steps` transitions of +1 in (ticks0, ticks0 + 1000), ending at
// `count` (the counter at the sample), into `events`.
Sample sample_with_events(std::int64_t ticks0, std::int64_t count, int steps,
                          std::vector<Event>& events) {
  events.clear();
  for (int i = 0; i < steps; ++i) {
    events.push_back({ticks0 + 100 * (i + 1), count - steps + 1 + i});
  }
  return {ticks0 + 1000, count, events.data(), static_cast<std::uint32_t>(events.size()), 0, 0, 0};
}

// Time stamping flags a counter that the events do not explain; naive differencing must as
// well, or a corrupt counter register (a jump of 2^31) passes as a huge VALID velocity.
TEST(NaiveDifference, ACounterJumpTheEventsDoNotExplainIsBadInput) {
  NaiveDifferenceEstimator estimator(Axis{kClockHz, kRadPerCount});
  std::vector<Event> events;
  std::int64_t count = 100;
  for (int k = 0; k < 4; ++k) {
    count += 2;
    const Estimate e = estimator.update(sample_with_events(1000 * k, count, 2, events));
    if (k >= 2) {
      EXPECT_EQ(e.status, status::kValid);
    }
  }
  // The counter jumps by 2^31 while the events show two transitions.
  Sample jump = sample_with_events(4000, count + 2, 2, events);
  jump.sample_count = count + 2 + (std::int64_t{1} << 31);
  EXPECT_NE(estimator.update(jump).status & status::kBadInput, 0u);
  // More counts than events, with the last event agreeing: still not explained.
  Sample more = sample_with_events(5000, jump.sample_count + 5, 2, events);
  EXPECT_NE(estimator.update(more).status & status::kBadInput, 0u);
  // A reported FIFO overflow explains missing transitions: EVENTS_LOST, not BAD_INPUT.
  Sample lost = sample_with_events(6000, more.sample_count + 5, 2, events);
  lost.overflow_count = 3;
  EXPECT_EQ(estimator.update(lost).status, status::kValid | status::kEventsLost);
  // Back and forth over one edge: two events, no net motion, explained.
  events = {{7100, lost.sample_count + 1}, {7200, lost.sample_count}};
  const Sample dither{8000 - 1, lost.sample_count, events.data(), 2, 0, 0, 0};
  EXPECT_EQ(estimator.update(dither).status, status::kValid);
}

}  // namespace
}  // namespace edgestamp
