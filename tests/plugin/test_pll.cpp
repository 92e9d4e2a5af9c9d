// The tracking loop: steps computed by hand, tracking without lag, step responses. The
// stability bounds, wraps and bad input: test_pll_bounds.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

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

TEST(Pll, Order2MatchesHandComputedSteps) {
  // omega = 100 rad/s, T = 1 ms: kp*T = 2 omega T = 0.2, ki*T = omega^2 T = 10 /s.
  auto pll = make(2);
  Estimate e = pll.update(sample_at(0, 0));  // starts on the count, at rest
  EXPECT_EQ(e.status, status::kValid | status::kWarmingUp);
  EXPECT_DOUBLE_EQ(e.position, 0.0);
  // k=1, count 1: predicted 0; error 1; p = 0.2; v = 10 * 1 = 10 counts/s.
  e = pll.update(sample_at(1000, 1));
  EXPECT_NEAR(e.position, 0.2 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 10.0 * kRadPerCount, 1e-12);
  EXPECT_EQ(e.status, status::kValid);
  // k=2, count 2: predicted 0.2 + 10 * 0.001 = 0.21; error 1.79; p = 0.21 + 0.358 = 0.568;
  // v = 10 + 17.9 = 27.9.
  e = pll.update(sample_at(2000, 2));
  EXPECT_NEAR(e.position, 0.568 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 27.9 * kRadPerCount, 1e-12);
  // k=3, count 3: predicted 0.568 + 0.0279 = 0.5959; error 2.4041; p = 0.5959 + 0.48082 =
  // 1.07672; v = 27.9 + 24.041 = 51.941.
  e = pll.update(sample_at(3000, 3));
  EXPECT_NEAR(e.position, 1.07672 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 51.941 * kRadPerCount, 1e-12);
  // k=4, 1.5 ms later (a late sample, T = 1.5 ms: kp*T = 0.3, ki*T = 15), count 5:
  // predicted 1.07672 + 51.941 * 0.0015 = 1.1546315; error 3.8453685;
  // p = 1.1546315 + 0.3 * 3.8453685 = 2.30824205; v = 51.941 + 15 * 3.8453685 = 109.6215275.
  e = pll.update(sample_at(4500, 5));
  EXPECT_NEAR(e.position, 2.30824205 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 109.6215275 * kRadPerCount, 1e-12);
  EXPECT_EQ(e.acceleration, 0.0);  // order 2 has no acceleration state
}

TEST(Pll, Order3MatchesHandComputedSteps) {
  // omega = 100 rad/s, T = 1 ms: k1 T = 3 omega T = 0.3, k2 T = 3 omega^2 T = 30 /s,
  // k3 T = omega^3 T = 1000 /s^2; the prediction is p + v T + a T^2 / 2.
  auto pll = make(3);
  pll.update(sample_at(0, 0));
  // k=1, count 1: predicted 0; error 1; p = 0.3; v = 30; a = 1000.
  Estimate e = pll.update(sample_at(1000, 1));
  EXPECT_NEAR(e.position, 0.3 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 30.0 * kRadPerCount, 1e-12);
  EXPECT_NEAR(e.acceleration, 1000.0 * kRadPerCount, 1e-10);
  // k=2, count 2: predicted 0.3 + 0.03 + 1000 * 1e-6 / 2 = 0.3305; error 1.6695;
  // p = 0.3305 + 0.50085 = 0.83135; v = 30 + 1000 * 0.001 + 30 * 1.6695 = 81.085;
  // a = 1000 + 1000 * 1.6695 = 2669.5.
  e = pll.update(sample_at(2000, 2));
  EXPECT_NEAR(e.position, 0.83135 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 81.085 * kRadPerCount, 1e-12);
  EXPECT_NEAR(e.acceleration, 2669.5 * kRadPerCount, 1e-10);
  // k=3, count 3: predicted 0.83135 + 0.081085 + 2669.5e-6 / 2 = 0.91376975; error
  // 2.08623025; p = 0.91376975 + 0.625869075 = 1.539638825;
  // v = 81.085 + 2.6695 + 62.5869075 = 146.3414075; a = 2669.5 + 2086.23025 = 4755.73025.
  e = pll.update(sample_at(3000, 3));
  EXPECT_NEAR(e.position, 1.539638825 * kRadPerCount, 1e-14);
  EXPECT_NEAR(e.velocity, 146.3414075 * kRadPerCount, 1e-12);
  EXPECT_NEAR(e.acceleration, 4755.73025 * kRadPerCount, 1e-10);
}

TEST(Pll, TracksARampWithZeroVelocityError) {
  for (const char* order : {"2", "3"}) {
    auto pll = create({{"order", order}});  // default bandwidth 20 Hz at 1 kHz
    Estimate e{};
    for (std::int64_t k = 0; k <= 1000; ++k) e = pll->update(sample_at(k * 1000, 7 + 3 * k));
    // 3 counts per ms: the loop has two (three) integrators, so no lag is left.
    EXPECT_NEAR(e.velocity, 3000.0 * kRadPerCount, 1e-9) << "order " << order;
    EXPECT_NEAR(e.position, (7.0 + 3000.0) * kRadPerCount, 1e-9) << "order " << order;
    EXPECT_NEAR(e.acceleration, 0.0, 1e-6) << "order " << order;
  }
}

TEST(Pll, AveragesAQuantizedRampToItsTrueVelocity) {
  auto pll = create({});
  // 0.37 counts per ms: the counter steps irregularly; the loop's mean velocity over 10 s is
  // the slope to within (loop position error <= 1 count) / 10 s = 0.1 counts/s.
  double sum = 0.0;
  for (std::int64_t k = 0; k < 20000; ++k) {
    const Estimate e = pll->update(sample_at(k * 1000, (37 * k) / 100));
    if (k >= 10000) sum += e.velocity / kRadPerCount;
  }
  EXPECT_NEAR(sum / 10000.0, 370.0, 0.1);
}

TEST(Pll, Order3TracksAParabolaWhereOrder2Lags) {
  // count k^2 at T = 1 ms: a = 2 counts / T^2 = 2e6 counts/s^2, v = 2 k counts / T.
  auto order3 = make(3, kOmega100Hz, 1.0);
  auto order2 = make(2, kOmega100Hz, 1.0);
  Estimate e3{}, e2{};
  const std::int64_t last = 1500;
  for (std::int64_t k = 0; k <= last; ++k) {
    e3 = order3.update(sample_at(k * 1000, k * k));
    e2 = order2.update(sample_at(k * 1000, k * k));
  }
  const double velocity = 2000.0 * static_cast<double>(last);
  EXPECT_NEAR(e3.velocity, velocity, 1e-9 * velocity);
  EXPECT_NEAR(e3.acceleration, 2e6, 1e-6 * 2e6);
  // Order 2 trails a velocity ramp by (kp / ki - T / 2) = 2 / omega - T / 2 = 19.5 ms (ODrive's
  // loop; 2 / omega in the continuous limit): 2e6 counts/s^2 * 19.5 ms = 39000 counts/s.
  EXPECT_NEAR(velocity - e2.velocity, 39000.0, 1e-6);
}

TEST(Pll, VelocityStepIsCriticallyDampedWithoutOvershoot) {
  // From rest into 5 counts per ms. The velocity answers through ki / (s^2 + kp s + ki): no
  // zero, and with kp*T < 1 both discrete poles are real and positive, so it rises
  // monotonically and never overshoots (beyond rounding).
  auto pll = create({});
  double previous = 0.0;
  int first_within_1_percent = -1;
  for (std::int64_t k = 0; k < 400; ++k) {
    const std::int64_t count = k < 10 ? 0 : 5 * (k - 10);
    const double ratio = pll->update(sample_at(k * 1000, count)).velocity / (5000 * kRadPerCount);
    EXPECT_LE(ratio, 1.0 + 1e-12) << "sample " << k;
    EXPECT_GE(ratio, previous - 1e-12) << "sample " << k;
    if (first_within_1_percent < 0 && ratio > 0.99) first_within_1_percent = static_cast<int>(k);
    previous = ratio;
  }
  // (1 + omega t) e^(-omega t) = 1 % at omega t = 6.64: 53 ms at 20 Hz, 10 samples of rest.
  EXPECT_GT(first_within_1_percent, 10 + 45);
  EXPECT_LT(first_within_1_percent, 10 + 60);
}

TEST(Pll, PositionStepOvershootsAtMostTheCriticallyDampedBound) {
  // The position answers through (kp s + ki) / (s^2 + kp s + ki): its zero gives a step an
  // overshoot of e^-2 = 13.5 % in the continuous limit (10.6 % at omega T = 0.126), with a
  // single crossing of the target: no ringing.
  auto pll = create({});
  pll->update(sample_at(0, 0));
  double peak = 0.0;
  int crossings = 0;
  double previous_error = -1.0;
  for (std::int64_t k = 1; k < 2000; ++k) {
    const double p = pll->update(sample_at(k * 1000, 100)).position / (100 * kRadPerCount);
    peak = std::fmax(peak, p);
    const double error = p - 1.0;
    if (std::fabs(error) > 1e-9) {
      if ((error > 0) != (previous_error > 0)) ++crossings;
      previous_error = error;
    }
  }
  EXPECT_LE(peak - 1.0, std::exp(-2.0));
  EXPECT_GT(peak - 1.0, 0.10);
  EXPECT_EQ(crossings, 1);
}

}  // namespace
}  // namespace edgestamp
