// The tracking loop's stability bounds at creation and per sample, count wraps, warm-up and
// bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "expect_throw.hpp"
#include "finite_estimate.hpp"
#include "parameters.hpp"
#include "pll_test_axis.hpp"
#include "pll_tracker.hpp"
#include "strategy_registry.hpp"

namespace edgestamp {
namespace {

using test::create;
using test::kClockHz;
using test::kOmega100Hz;
using test::kRadPerCount;
using test::make;
using test::sample_at;

// Creation must throw a one-line ParameterError containing every part.
void expect_refused(const std::vector<edgestamp_param>& params,
                    const std::vector<std::string>& parts) {
  test::expect_throw<ParameterError>([&] { create(params); }, parts);
}

TEST(Pll, RefusesABandwidthThatIsNotCriticallyDampedAtTheRate) {
  // kp*T < 1: bandwidth_hz < rate_hz / (2 pi order) = 79.58 Hz (order 2), 53.05 Hz (order 3).
  EXPECT_TRUE(create({{"bandwidth_hz", "79.5"}}));
  expect_refused({{"bandwidth_hz", "79.6"}}, {"bandwidth_hz", "allowed", "79.57"});
  EXPECT_TRUE(create({{"bandwidth_hz", "53"}, {"order", "3"}}));
  expect_refused({{"bandwidth_hz", "53.1"}, {"order", "3"}}, {"bandwidth_hz", "allowed", "53.05"});
  EXPECT_TRUE(create({{"bandwidth_hz", "700"}, {"rate_hz", "10000"}}));
  // The default 20 Hz is too fast for a 100 Hz loop: the message says it is the default.
  expect_refused({{"rate_hz", "100"}}, {"bandwidth_hz", "default", "allowed", "7.95"});
  expect_refused({{"order", "4"}}, {"order", "[2, 3]"});
  expect_refused({{"rate_hz", "0"}}, {"rate_hz", "allowed"});
  expect_refused({{"bandwith_hz", "10"}}, {"unknown key", "bandwith_hz"});
}

// Samples every period_ticks on a ramp of 3 counts per sample; the final estimate.
Estimate run_ramp(PllTrackerEstimator& pll, std::int64_t period_ticks, int samples,
                  std::uint32_t& statuses_or) {
  Estimate e{};
  statuses_or = 0;
  for (std::int64_t k = 0; k < samples; ++k) {
    e = pll.update(sample_at(k * period_ticks, 3 * k));
    if (k > 0) statuses_or |= e.status;
  }
  return e;
}

TEST(Pll, RunsStablyUpToTheDiscreteStabilityBound) {
  // omega = 100 rad/s; T = 8.2 ms is omega T = 0.82 < 2(sqrt 2 - 1) = 0.8284 (order 2) and
  // T = 5.2 ms is 0.52 < sqrt(7/3) - 1 = 0.5275 (order 3): a pole near -1, yet it converges.
  std::uint32_t statuses = 0;
  auto order2 = make(2);
  Estimate e = run_ramp(order2, 8200, 4000, statuses);
  EXPECT_EQ(statuses, status::kValid);
  EXPECT_NEAR(e.velocity, 3.0 / 8.2e-3 * kRadPerCount, 1e-9);
  auto order3 = make(3);
  e = run_ramp(order3, 5200, 4000, statuses);
  EXPECT_EQ(statuses, status::kValid);
  EXPECT_NEAR(e.velocity, 3.0 / 5.2e-3 * kRadPerCount, 1e-9);
  // Just beyond the bounds every step would diverge: each is refused.
  e = run_ramp(order2, 8300, 50, statuses);
  EXPECT_EQ(statuses, status::kBadInput);
  e = run_ramp(order3, 5300, 50, statuses);
  EXPECT_EQ(statuses, status::kBadInput);
}

TEST(Pll, ALateSampleBeyondTheBoundIsBadInputAndTheLoopResumes) {
  auto pll = make(2);  // 3 counts per ms; the bound is T < 8.28 ms
  Estimate good{};
  for (std::int64_t k = 0; k <= 600; ++k) good = pll.update(sample_at(k * 1000, 3 * k));
  // 9 ms late: omega T = 0.9. Held, not valid.
  const Estimate late = pll.update(sample_at(609'000, 3 * 609));
  EXPECT_EQ(late.status, status::kBadInput);
  EXPECT_EQ(late.velocity, good.velocity);
  EXPECT_EQ(late.position, good.position);
  // Re-anchored on the count with its velocity kept, the next step predicts exactly.
  const Estimate next = pll.update(sample_at(610'000, 3 * 610));
  EXPECT_EQ(next.status, status::kValid);
  EXPECT_NEAR(next.velocity, 3000.0 * kRadPerCount, 1e-9);
  EXPECT_NEAR(next.position, 1830.0 * kRadPerCount, 1e-9);
}

TEST(Pll, AWrapOfTheCountIsASmallStep) {
  auto pll = create({});
  const std::int64_t start = std::numeric_limits<std::int64_t>::max() - 1500;
  for (std::int64_t k = 0; k <= 1000; ++k) {  // the count wraps at k = 500
    const auto count = static_cast<std::int64_t>(static_cast<std::uint64_t>(start) +
                                                 static_cast<std::uint64_t>(3 * k));
    const Estimate e = pll->update(sample_at(k * 1000, count));
    ASSERT_TRUE(test::all_finite(e)) << k;
    if (k >= 300) {
      EXPECT_EQ(e.status, status::kValid) << k;
      EXPECT_NEAR(e.velocity, 3000.0 * kRadPerCount, 1e-6) << k;
    }
  }
}

TEST(Pll, WarmsUpForOneSampleOnTheMeasuredPosition) {
  auto pll = make(2);
  Estimate e = pll.update(sample_at(0, 1234));
  EXPECT_EQ(e.status, status::kValid | status::kWarmingUp);
  EXPECT_DOUBLE_EQ(e.position, 12.34);
  EXPECT_EQ(e.velocity, 0.0);
  EXPECT_EQ(pll.update(sample_at(1000, 1234)).status, status::kValid);
  pll.reset();
  e = pll.update(sample_at(2000, 99));
  EXPECT_EQ(e.status, status::kValid | status::kWarmingUp);
  EXPECT_DOUBLE_EQ(e.position, 0.99);
}

TEST(Pll, SampleTimeNotAdvancingIsBadInputAndHoldsTheLastEstimate) {
  auto pll = make(2);
  pll.update(sample_at(0, 0));
  const Estimate good = pll.update(sample_at(1000, 2));
  const Estimate bad = pll.update(sample_at(1000, 50));
  EXPECT_EQ(bad.status, status::kBadInput);
  EXPECT_EQ(bad.position, good.position);
  EXPECT_EQ(bad.velocity, good.velocity);
  EXPECT_EQ(pll.update(sample_at(900, 50)).status, status::kBadInput);
}

TEST(Pll, EventsOutsideTheSampleIntervalAreFlagged) {
  auto pll = make(2);
  pll.update(sample_at(0, 0));
  const Event events[2] = {{500, 1}, {1200, 2}};  // the second is after the sample
  const Estimate e = pll.update({1000, 2, events, 2, 0, 0, 0});
  EXPECT_EQ(e.status, status::kValid | status::kBadInput);
  EXPECT_EQ(e.events_rejected, 1u);
}

TEST(Pll, ExtremeInputIsNeverNonFinite) {
  // rad_per_count 1e308: any count beyond 1 overflows the published position.
  auto huge = make(3, kOmega100Hz, 1e308);
  bool held = false;
  for (std::int64_t k = 0; k < 20; ++k) {
    const Estimate e = huge.update(sample_at(k * 1000, 5 * k));
    EXPECT_TRUE(test::all_finite(e)) << k;
    held = held || e.status == status::kBadInput;
  }
  EXPECT_TRUE(held);
  // Corrupt counts jumping by 2^63 every sample.
  auto pll = make(3);
  for (std::int64_t k = 0; k < 200; ++k) {
    const std::int64_t count = (k % 2 == 0) ? std::numeric_limits<std::int64_t>::min() : 0;
    EXPECT_TRUE(test::all_finite(pll.update(sample_at(k * 1000, count)))) << k;
  }
}

}  // namespace
}  // namespace edgestamp
