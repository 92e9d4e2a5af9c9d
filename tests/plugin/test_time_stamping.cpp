// Time stamping against exact trajectories, the edge convention, standstill and warm-up.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "edgestamp/sim/encoder_simulator.hpp"
#include "time_stamping.hpp"
#include "trajectory_events.hpp"

namespace edgestamp {
namespace {

using sim::Batch;
using sim::CardTiming;
using sim::PolynomialProfile;
using sim::simulate_batches;
using sim::SineProfile;

TimeStampingEstimator make(std::uint32_t events, std::uint32_t order, std::uint32_t skip,
                           double clock_hz, double rad_per_count = 1.0) {
  return TimeStampingEstimator(Axis{clock_hz, rad_per_count},
                               TimeStampingConfig{events, order, skip});
}

// A degree-m trajectory sampled with (near) exact time stamps: a 1e17 Hz capture clock makes
// the latch error 1e-17 s, about the precision of the crossing instants themselves.
struct ExactCase {
  std::uint32_t order;
  std::vector<double> coefficients;  // counts, seconds
};

class ExactPolynomial : public ::testing::TestWithParam<ExactCase> {};

TEST_P(ExactPolynomial, OrderMRecoversADegreeMTrajectory) {
  const ExactCase& c = GetParam();
  const CardTiming timing{1e17, 1e3};
  const PolynomialProfile profile(c.coefficients);
  const auto batches = simulate_batches(profile, 1.0, timing, 30);
  for (std::uint32_t skip : {0u, 1u, 3u}) {
    auto estimator = make(c.order + 3, c.order, skip, timing.clock_hz);
    const auto estimates = test::run(estimator, batches);
    std::size_t checked = 0;
    for (std::size_t k = 10; k < batches.size(); ++k) {
      const Estimate& e = estimates[k];
      const auto& truth = batches[k].truth;
      ASSERT_EQ(e.status, status::kValid) << "sample " << k << " skip " << skip;
      EXPECT_TRUE(test::near_relative(e.position, truth.position_rad, 1e-9));
      EXPECT_TRUE(test::near_relative(e.velocity, truth.velocity_rad_s, 1e-9))
          << e.velocity << " vs " << truth.velocity_rad_s << " skip " << skip;
      const double acceleration_scale = std::fmax(std::fabs(truth.acceleration_rad_s2), 1e3);
      EXPECT_NEAR(e.acceleration, truth.acceleration_rad_s2, 1e-9 * acceleration_scale)
          << "sample " << k << " skip " << skip;
      ++checked;
    }
    EXPECT_EQ(checked, 20u);
  }
}

INSTANTIATE_TEST_SUITE_P(Orders, ExactPolynomial,
                         ::testing::Values(ExactCase{1, {0.37, 5000.0}},
                                           ExactCase{2, {0.37, 3000.0, 2e5}},
                                           ExactCase{3, {0.37, 3000.0, 1e5, 3e6}},
                                           ExactCase{4, {0.37, 3000.0, 1e5, 2e6, 5e7}}));

TEST(TimeStamping, DitheringOnOneEdgeGivesNoVelocity) {
  // The axis oscillates +-0.2 counts around edge 10: up-counts 9 -> 10 and down-counts
  // 10 -> 9 both cross edge 10, so every event sits at the same position.
  const CardTiming timing{20e6, 1e3};
  const SineProfile profile(0.2, 37.0, 10.0);
  const auto batches = simulate_batches(profile, 1.0, timing, 500);
  auto estimator = make(5, 2, 0, timing.clock_hz);
  const auto estimates = test::run(estimator, batches);
  std::size_t events = 0;
  for (const Batch& b : batches) events += b.events.size();
  ASSERT_GT(events, 30u);
  double velocity_sum = 0.0;
  for (std::size_t k = 50; k < estimates.size(); ++k) {
    EXPECT_NEAR(estimates[k].velocity, 0.0, 1e-9) << "sample " << k;
    EXPECT_GE(estimates[k].position, 9.0);
    EXPECT_LE(estimates[k].position, 11.0);
    velocity_sum += estimates[k].velocity;
  }
  EXPECT_NEAR(velocity_sum / 450.0, 0.0, 1e-12);
}

TEST(TimeStamping, NoOneCountStepAtADirectionReversal) {
  // A 40-count sine: at each reversal the edge convention must keep the error continuous.
  const CardTiming timing{20e6, 1e3};
  const SineProfile profile(40.0, 2.0, 0.5);
  const auto batches = simulate_batches(profile, 1.0, timing, 1000);
  // Larger skips span more of the sine and add model error of their own (0.58 counts at
  // sigma = 3 here); sigma <= 1 keeps the window short enough to see the convention alone.
  for (std::uint32_t skip : {0u, 1u}) {
    auto estimator = make(5, 2, skip, timing.clock_hz);
    const auto estimates = test::run(estimator, batches);
    double max_error = 0.0;
    double max_error_step = 0.0;
    for (std::size_t k = 20; k < estimates.size(); ++k) {
      const double error = estimates[k].position - batches[k].truth.position_rad;
      const double previous = estimates[k - 1].position - batches[k - 1].truth.position_rad;
      max_error = std::fmax(max_error, std::fabs(error));
      max_error_step = std::fmax(max_error_step, std::fabs(error - previous));
    }
    // A wrong convention shifts the fit by a whole count across each reversal.
    EXPECT_LT(max_error, 0.35) << "skip " << skip;
    EXPECT_LT(max_error_step, 0.35) << "skip " << skip;
  }
}

TEST(TimeStamping, SmoothMotionIsNotBoundedBetweenEdges) {
  // The paper's pi/2 sine on an ideal 400-count encoder: 100 counts, 1 Hz. Between edges the
  // axis speeds up and turns around, so its velocity exceeds one count over the time since
  // the newest edge (the mean speed since it): bounding it there gave 5.2 counts/s RMS and
  // 68 bounded samples, against 0.72 and none now. Only a fit that has left the count
  // interval is bounded. The turnarounds at +-100 counts sit on an edge, where the
  // extrapolation overshoots it a little without contradicting the counter.
  const CardTiming timing{20e6, 1e3};
  const SineProfile profile(100.0, 1.0, 0.0);
  const auto batches = simulate_batches(profile, 1.0, timing, 3000);
  auto estimator = make(5, 2, 0, timing.clock_hz);
  const auto estimates = test::run(estimator, batches);
  double square_sum = 0.0;
  std::size_t bounded = 0;
  for (std::size_t k = 1000; k < estimates.size(); ++k) {
    const double error = estimates[k].velocity - batches[k].truth.velocity_rad_s;
    square_sum += error * error;
    if (estimates[k].status & status::kStandstillBound) ++bounded;
  }
  const double rms_counts_s = std::sqrt(square_sum / 2000.0);
  EXPECT_EQ(bounded, 0u);
  EXPECT_LT(rms_counts_s, 1.0);  // of a peak 628 counts/s
}

TEST(TimeStamping, MeanVelocityOverWholeCyclesIsZero) {
  const CardTiming timing{20e6, 1e3};
  const SineProfile profile(25.0, 1.0, 0.5);  // peaks 0.5 count beyond an edge, both sides
  const auto batches = simulate_batches(profile, 1.0, timing, 3001);
  auto estimator = make(5, 2, 0, timing.clock_hz);
  const auto estimates = test::run(estimator, batches);
  double sum = 0.0;
  for (std::size_t k = 1000; k < 3000; ++k) sum += estimates[k].velocity;
  const double peak_velocity = 25.0 * 2.0 * M_PI;
  EXPECT_LT(std::fabs(sum / 2000.0), 1e-3 * peak_velocity);
}

// Constant velocity, one count per ms on a 1 MHz clock, then the events stop.
std::vector<Event> ramp_events(int count) {
  std::vector<Event> events;
  for (int i = 1; i <= count; ++i) events.push_back({1000 * i, i});
  return events;
}

TEST(TimeStamping, StandstillBoundsVelocityAndClampsPosition) {
  auto estimator = make(5, 2, 0, 1e6);
  const std::vector<Event> events = ramp_events(6);
  estimator.update({0, 0, nullptr, 0, 0, 0, 0});
  const Estimate moving = estimator.update({6000, 6, events.data(), 6, 0, 0, 0});
  EXPECT_NEAR(moving.velocity, 1000.0, 1e-6);
  EXPECT_EQ(moving.status, status::kValid);

  for (std::int64_t dt_ticks : {2000, 10000, 1000000}) {
    const Estimate e = estimator.update({6000 + dt_ticks, 6, nullptr, 0, 0, 0, 0});
    const double dt_s = static_cast<double>(dt_ticks) / 1e6;
    EXPECT_NEAR(e.velocity, 1.0 / dt_s, 1e-9 / dt_s) << dt_ticks;
    EXPECT_LE(std::fabs(e.acceleration), 11.66 / (dt_s * dt_s));
    EXPECT_GE(e.position, 6.0);
    EXPECT_LE(e.position, 7.0);
    EXPECT_TRUE(e.status & status::kStandstillBound);
    EXPECT_TRUE(e.status & status::kClamped);
    EXPECT_TRUE(e.status & status::kValid);
  }
  // An hour of standstill: everything decays to (nearly) nothing and stays finite.
  const Estimate hour = estimator.update({6000 + 3'600'000'000LL, 6, nullptr, 0, 0, 0, 0});
  EXPECT_LT(hour.velocity, 1.0 / 3600.0 + 1e-12);
  EXPECT_LT(std::fabs(hour.acceleration), 1e-5);
  EXPECT_DOUBLE_EQ(hour.position, 7.0);
}

TEST(TimeStamping, WarmUpFallsBackToFewerEventsAndLowerOrder) {
  auto estimator = make(5, 2, 0, 1e6);
  const std::vector<Event> events = ramp_events(5);
  const Estimate none = estimator.update({500, 0, nullptr, 0, 0, 0, 0});
  EXPECT_EQ(none.status, status::kValid | status::kWarmingUp);
  EXPECT_EQ(none.events_used, 0u);
  EXPECT_DOUBLE_EQ(none.position, 0.5);  // middle of the count interval
  EXPECT_EQ(none.velocity, 0.0);

  std::uint32_t expected_used = 0;
  for (int i = 0; i < 5; ++i) {
    const std::int64_t t = events[static_cast<std::size_t>(i)].ticks;
    const Estimate e =
        estimator.update({t, i + 1, &events[static_cast<std::size_t>(i)], 1, 0, 0, 0});
    ++expected_used;
    EXPECT_EQ(e.events_used, expected_used);
    if (expected_used == 1) {
      EXPECT_EQ(e.velocity, 0.0);  // one event says nothing about speed
    } else {
      EXPECT_NEAR(e.velocity, 1000.0, 1e-6) << "with " << expected_used << " events";
    }
    EXPECT_EQ(bool(e.status & status::kWarmingUp), expected_used < 5);
  }
}

TEST(TimeStamping, EventsAfterTheSampleOrGoingBackAreRejectedAndCounted) {
  auto estimator = make(3, 1, 0, 1e6);
  estimator.update({0, 0, nullptr, 0, 0, 0, 0});
  const std::vector<Event> good = {{100, 1}, {200, 2}, {300, 3}};
  estimator.update({1000, 3, good.data(), 3, 0, 0, 0});
  const std::vector<Event> bad = {{250, 4}, {1500, 4}, {2500, 5}};  // back in time; after sample
  const Estimate e = estimator.update({2000, 4, bad.data(), 3, 0, 0, 0});
  EXPECT_EQ(e.events_rejected, 2u);
  EXPECT_TRUE(e.status & status::kBadInput);
  EXPECT_TRUE(e.status & status::kValid);
  EXPECT_TRUE(std::isfinite(e.velocity));
}

TEST(TimeStamping, SampleTimeGoingBackIsBadInputNotValid) {
  auto estimator = make(3, 1, 0, 1e6);
  const std::vector<Event> good = {{100, 1}, {200, 2}, {300, 3}};
  const Estimate first = estimator.update({1000, 3, good.data(), 3, 0, 0, 0});
  const Estimate back = estimator.update({900, 3, nullptr, 0, 0, 0, 0});
  EXPECT_EQ(back.status, status::kBadInput);
  EXPECT_EQ(back.position, first.position);
}

TEST(TimeStamping, OverflowIsFlaggedAndCountJumpsAreAccepted) {
  auto estimator = make(3, 1, 0, 1e6);
  estimator.update({0, 0, nullptr, 0, 0, 0, 0});
  const std::vector<Event> events = {{400, 4}, {500, 5}};  // events 1..3 lost
  const Estimate e = estimator.update({600, 5, events.data(), 2, 3, 0, 0});
  EXPECT_TRUE(e.status & status::kEventsLost);
  EXPECT_FALSE(e.status & status::kBadInput);  // the jump is explained by the overflow
  EXPECT_EQ(e.events_rejected, 0u);
  EXPECT_NEAR(e.velocity, 10000.0, 1e-6);
}

TEST(TimeStamping, CounterAtSampleDisagreeingWithEventsIsBadInput) {
  auto estimator = make(3, 1, 0, 1e6);
  estimator.update({0, 0, nullptr, 0, 0, 0, 0});
  const std::vector<Event> events = {{100, 1}, {200, 2}};
  const Estimate e = estimator.update({300, 7, events.data(), 2, 0, 0, 0});
  EXPECT_TRUE(e.status & status::kBadInput);
  EXPECT_GE(e.position, 7.0);  // the counter at the sample wins
  EXPECT_LE(e.position, 8.0);
}

TEST(TimeStamping, ResetForgetsHistory) {
  auto estimator = make(3, 1, 0, 1e6);
  const std::vector<Event> events = ramp_events(4);
  estimator.update({4000, 4, events.data(), 4, 0, 0, 0});
  estimator.reset();
  const Estimate e = estimator.update({5000, 4, nullptr, 0, 0, 0, 0});
  EXPECT_EQ(e.events_used, 0u);
  EXPECT_TRUE(e.status & status::kWarmingUp);
}

TEST(TimeStamping, ScalesToRadians) {
  const double rad_per_count = 2.0 * M_PI / 400.0;
  auto estimator = make(3, 1, 0, 1e6, rad_per_count);
  const std::vector<Event> events = ramp_events(4);
  const Estimate e = estimator.update({4000, 4, events.data(), 4, 0, 0, 0});
  EXPECT_NEAR(e.velocity, 1000.0 * rad_per_count, 1e-9);
  EXPECT_NEAR(e.position, 4.0 * rad_per_count, 1e-12);
}

}  // namespace
}  // namespace edgestamp
