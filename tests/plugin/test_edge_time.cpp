// Relative-time estimation: a sequence computed by hand, the one-count bound, the timeout,
// reversals, both directions, count wraps, register files and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "edge_time.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "finite_estimate.hpp"
#include "parameters.hpp"
#include "strategy_registry.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 1e6;  // 1 us ticks

EdgeTimeEstimator make(double timeout_s = 0.5, double rad_per_count = 1.0,
                       double clock_hz = kClockHz) {
  return EdgeTimeEstimator(Axis{clock_hz, rad_per_count}, EdgeTimeConfig{timeout_s});
}

Estimate step(EdgeTimeEstimator& estimator, std::int64_t ticks, std::int64_t count,
              const std::vector<Event>& events = {}, std::uint32_t flags = 0) {
  const Sample sample{ticks, count, events.data(), static_cast<std::uint32_t>(events.size()), 0,
                      flags, 0};
  return estimator.update(sample);
}

TEST(EdgeTime, MatchesHandComputedSequence) {
  auto e = make(0.5, 0.5);  // 0.5 rad per count
  // No edge yet: the counter, at rest, warming up.
  Estimate out = step(e, 0, 10);
  EXPECT_EQ(out.status, status::kValid | status::kWarmingUp);
  EXPECT_EQ(out.position, 5.0);
  EXPECT_EQ(out.velocity, 0.0);
  // First edges: span 400 -> 900 us, 1 count / 500 us = 2000 counts/s = 1000 rad/s; no
  // earlier span, so no acceleration yet (warming up).
  out = step(e, 1000, 12, {{400, 11}, {900, 12}});
  EXPECT_EQ(out.status, status::kValid | status::kWarmingUp);
  EXPECT_DOUBLE_EQ(out.position, 6.0);
  EXPECT_DOUBLE_EQ(out.velocity, 1000.0);
  EXPECT_EQ(out.acceleration, 0.0);
  EXPECT_EQ(out.events_used, 2u);
  // Span from the previous sample's newest edge, 900 -> 1650 us: 2 counts / 750 us =
  // 2666.67 counts/s. Middles 650 and 1275 us, 625 us apart: a = 666.67 / 625e-6 =
  // 1.0667e6 counts/s^2. Bound 1 count / 350 us = 2857 counts/s: not reached.
  out = step(e, 2000, 14, {{1400, 13}, {1650, 14}});
  EXPECT_EQ(out.status, status::kValid);
  EXPECT_NEAR(out.velocity, 0.5 * 2.0 / 750e-6, 1e-9);
  EXPECT_NEAR(out.acceleration, 0.5 * (2.0 / 750e-6 - 2000.0) / 625e-6, 1e-4);
  // No edge: 1 count / (3000 - 1650) us = 740.74 counts/s bounds it, same sign. The
  // acceleration bound 11.66 counts / (1.35 ms)^2 = 6.4e6 counts/s^2 is not reached.
  out = step(e, 3000, 14);
  EXPECT_EQ(out.status, status::kValid | status::kStandstillBound);
  EXPECT_NEAR(out.velocity, 0.5 / 1350e-6, 1e-9);
  EXPECT_NEAR(out.acceleration, 0.5 * (2.0 / 750e-6 - 2000.0) / 625e-6, 1e-4);
  // One edge back (14 -> 13): a reversal on an edge, velocity and acceleration 0.
  out = step(e, 4000, 13, {{3500, 13}});
  EXPECT_EQ(out.status, status::kValid);
  EXPECT_EQ(out.velocity, 0.0);
  EXPECT_EQ(out.acceleration, 0.0);
  EXPECT_EQ(out.events_used, 0u);
  // Down again: span 3500 -> 4200 us, -1 count / 700 us = -1428.6 counts/s, but no edge for
  // 800 us bounds it to -1250 counts/s = -625 rad/s. No acceleration across the reversal.
  out = step(e, 5000, 12, {{4200, 12}});
  EXPECT_EQ(out.status, status::kValid | status::kStandstillBound);
  EXPECT_DOUBLE_EQ(out.velocity, -625.0);
  EXPECT_EQ(out.acceleration, 0.0);
  // 1 us before the timeout: -1 count / 0.499999 s. At 0.5 s: 0.
  out = step(e, 504'199, 12);
  EXPECT_DOUBLE_EQ(out.velocity, -0.5 / 0.499999);
  out = step(e, 504'200, 12);
  EXPECT_EQ(out.status, status::kValid | status::kStandstillBound);
  EXPECT_EQ(out.velocity, 0.0);
  // The first edge after the timeout starts again from rest: its span (0.55 s) is stale.
  out = step(e, 600'000, 11, {{550'000, 11}});
  EXPECT_EQ(out.status, status::kValid);
  EXPECT_EQ(out.velocity, 0.0);
  // The next one measures: -1 count / 50.5 ms = -19.80 counts/s.
  out = step(e, 601'000, 10, {{600'500, 10}});
  EXPECT_EQ(out.status, status::kValid);
  EXPECT_DOUBLE_EQ(out.velocity, -0.5 / 0.0505);
  EXPECT_EQ(out.acceleration, 0.0);
}

TEST(EdgeTime, OneCountBoundWithoutEdgesKeepsTheSign) {
  for (const int direction : {1, -1}) {
    auto e = make();
    step(e, 0, 0);
    std::vector<Event> events;  // 10 counts in 1 ms, one every 100 us: 10000 counts/s
    for (int i = 1; i <= 10; ++i) events.push_back({100 * i, direction * i});
    EXPECT_DOUBLE_EQ(step(e, 1000, direction * 10, events).velocity, direction * 1e4);
    for (std::int64_t k = 2; k < 50; ++k) {
      const Estimate out = step(e, k * 1000, direction * 10);
      const double dt_s = static_cast<double>(k * 1000 - 1000) * 1e-6;
      EXPECT_DOUBLE_EQ(out.velocity, direction * std::fmin(1e4, 1.0 / dt_s)) << k;
      EXPECT_EQ(out.status, status::kValid | status::kWarmingUp | status::kStandstillBound);
    }
  }
}

TEST(EdgeTime, DecaysToZeroAtTheTimeout) {
  auto e = create_strategy("edge_time", Axis{kClockHz, 1.0},
                           std::vector<edgestamp_param>{{"timeout_s", "0.1"}}.data(), 1);
  ASSERT_TRUE(e);
  const Event events[2] = {{100, 1}, {200, 2}};  // 10000 counts/s
  e->update({0, 0, nullptr, 0, 0, 0, 0});
  e->update({1000, 2, events, 2, 0, 0, 0});
  EXPECT_DOUBLE_EQ(e->update({100'199, 2, nullptr, 0, 0, 0, 0}).velocity, 1.0 / 0.099999);
  const Estimate out = e->update({100'200, 2, nullptr, 0, 0, 0, 0});
  EXPECT_EQ(out.velocity, 0.0);
  EXPECT_EQ(out.acceleration, 0.0);
  EXPECT_NE(out.status & status::kStandstillBound, 0u);
  EXPECT_EQ(e->update({900'000, 2, nullptr, 0, 0, 0, 0}).velocity, 0.0);
}

TEST(EdgeTime, ZeroOnAOneEdgeReversal) {
  auto e = make();
  step(e, 0, 5);
  step(e, 1000, 6, {{300, 6}});
  // Balancing on edge 6: down, up, down, each newest edge a reversal.
  EXPECT_EQ(step(e, 2000, 5, {{1500, 5}}).velocity, 0.0);
  EXPECT_EQ(step(e, 3000, 6, {{2100, 6}}).velocity, 0.0);
  EXPECT_EQ(step(e, 4000, 6, {{3100, 5}, {3300, 6}}).velocity, 0.0);
  // A reversal followed by an edge the new way: the span starts at the turning edge,
  // -1 count / 200 us, not an average across the turn.
  EXPECT_DOUBLE_EQ(step(e, 4400, 4, {{4100, 5}, {4300, 4}}).velocity, -5000.0);
}

TEST(EdgeTime, FollowsBothDirectionsOnASimulatedEncoder) {
  for (const double v_rad_s : {3.7, -3.7}) {
    const sim::ConstantVelocityProfile profile(v_rad_s, 0.0);
    const auto batches = sim::simulate_batches(profile, 1000.0, sim::CardTiming{20e6, 1e3}, 50);
    auto e = make(0.5, 1e-3, 20e6);
    for (std::size_t k = 0; k < batches.size(); ++k) {
      const Estimate out = e.update(batches[k].view());
      if (k < 3) continue;
      EXPECT_EQ(out.status & status::kBadInput, 0u);
      // 3.7 counts per sample, spans of about 1 ms latched on 50 ns: 1e-4 relative.
      EXPECT_NEAR(out.velocity, v_rad_s, 1e-4 * 3.7) << k;
      EXPECT_EQ(out.position, static_cast<double>(batches[k].sample_count) * 1e-3);
    }
  }
}

TEST(EdgeTime, AccelerationIsExactUnderConstantAcceleration) {
  // The mean velocity of a span is the velocity at its middle when the acceleration is
  // constant; with (near) exact time stamps the difference quotient is exact.
  const sim::ConstantAccelerationProfile profile(50.0, 5.0, 0.0);
  const auto batches = sim::simulate_batches(profile, 1000.0, sim::CardTiming{1e15, 1e3}, 60);
  auto e = make(0.5, 1e-3, 1e15);
  for (std::size_t k = 0; k < batches.size(); ++k) {
    const Estimate out = e.update(batches[k].view());
    if (k < 3) continue;
    EXPECT_EQ(out.status, status::kValid) << k;
    EXPECT_NEAR(out.acceleration, 50.0, 1e-5 * 50.0) << k;
  }
}

TEST(EdgeTime, CountWrapIsOneCount) {
  for (const std::int64_t direction : {1, -1}) {
    auto e = make();
    const std::int64_t start = direction > 0 ? std::numeric_limits<std::int64_t>::max() - 20
                                             : std::numeric_limits<std::int64_t>::min() + 20;
    auto count_at = [&](std::int64_t n) {
      return static_cast<std::int64_t>(static_cast<std::uint64_t>(start) +
                                       static_cast<std::uint64_t>(direction * n));
    };
    step(e, 0, start);
    for (std::int64_t k = 1; k <= 10; ++k) {  // 4 edges per ms, wrapping at n = 21
      std::vector<Event> events;
      for (std::int64_t i = 1; i <= 4; ++i)
        events.push_back({(k - 1) * 1000 + 250 * i, count_at(4 * (k - 1) + i)});
      const Estimate out = step(e, k * 1000, count_at(4 * k), events);
      EXPECT_DOUBLE_EQ(out.velocity, static_cast<double>(direction) * 4000.0) << k;
      EXPECT_EQ(out.status & status::kBadInput, 0u) << k;
    }
  }
}

TEST(EdgeTime, RegisterFileIsReadAsTheCardsNewestEdges) {
  auto e = make();
  const std::uint32_t kFile = EDGESTAMP_SAMPLE_REGISTER_FILE;
  // Edges crossed, oldest first; the three newest count: 1 / 100 us = 10000 counts/s, the
  // span before 1 / 200 us; middles 150 us apart: a = 5000 / 150e-6 = 3.33e7 counts/s^2.
  const std::vector<Event> file = {{200, 10}, {400, 11}, {600, 12}, {800, 13}, {900, 14}};
  Estimate out = step(e, 1000, 14, file, kFile);
  EXPECT_EQ(out.status, status::kValid);
  EXPECT_DOUBLE_EQ(out.velocity, 1e4);
  EXPECT_NEAR(out.acceleration, 5000.0 / 150e-6, 1e-3);
  EXPECT_EQ(out.events_used, 3u);
  // The same registers again a sample later: not new edges, only older ones; the bounds
  // 1 / 1.1 ms and 11.66 / (1.1 ms)^2 apply.
  out = step(e, 2000, 14, file, kFile);
  EXPECT_EQ(out.status, status::kValid | status::kStandstillBound);
  EXPECT_DOUBLE_EQ(out.velocity, 1.0 / 1100e-6);
  EXPECT_DOUBLE_EQ(out.acceleration, 11.656854249492380 / (1100e-6 * 1100e-6));
  // A new edge shifts the file: 1 / 1600 us = 625 counts/s.
  out = step(e, 3000, 15, {{400, 11}, {600, 12}, {800, 13}, {900, 14}, {2500, 15}}, kFile);
  EXPECT_DOUBLE_EQ(out.velocity, 625.0);
  EXPECT_NEAR(out.acceleration, (625.0 - 1e4) / 850e-6, 1e-3);
  // The same edge crossed back: a one-edge reversal, 0.
  out = step(e, 4000, 14, {{600, 12}, {800, 13}, {900, 14}, {2500, 15}, {2700, 15}}, kFile);
  EXPECT_EQ(out.velocity, 0.0);
  // Registers whose times do not run backwards: the newest valid ones are used, the rest
  // rejected.
  out = step(e, 5000, 16, {{600, 12}, {800, 13}, {4000, 14}, {4500, 15}, {4200, 16}}, kFile);
  EXPECT_EQ(out.status, status::kValid | status::kBadInput | status::kWarmingUp);
  EXPECT_EQ(out.events_rejected, 4u);
  EXPECT_TRUE(test::all_finite(out));
}

TEST(EdgeTime, SampleTimeNotAdvancingIsBadInputAndHoldsTheLastEstimate) {
  auto e = make();
  step(e, 0, 0);
  const Estimate good = step(e, 1000, 2, {{400, 1}, {900, 2}});
  const Estimate bad = step(e, 1000, 3, {{950, 3}});
  EXPECT_EQ(bad.status, status::kBadInput);
  EXPECT_EQ(bad.velocity, good.velocity);
  EXPECT_EQ(bad.events_rejected, 1u);
}

TEST(EdgeTime, RejectsEventsAfterTheSampleBackInTimeOrRepeated) {
  auto e = make();
  step(e, 0, 0);
  step(e, 1000, 2, {{400, 1}, {900, 2}});
  // (800, 3) goes back in time, (1200, 2) repeats the count, (2500, 4) is after the sample.
  const Estimate out = step(e, 1500, 3, {{800, 3}, {1200, 2}, {1400, 3}, {2500, 4}});
  EXPECT_EQ(out.events_rejected, 3u);
  EXPECT_EQ(out.status, status::kValid | status::kBadInput);
  EXPECT_DOUBLE_EQ(out.velocity, 1.0 / 500e-6);  // 900 -> 1400 us
}

TEST(EdgeTime, ExtremeInputIsNeverNonFinite) {
  for (const double rad_per_count : {1e308, 1e-308}) {
    for (const double clock_hz : {1e300, 1e-300}) {
      auto e = make(0.5, rad_per_count, clock_hz);
      for (std::int64_t k = 0; k < 20; ++k) {
        const std::int64_t count = (k % 3 == 0) ? std::numeric_limits<std::int64_t>::min() : k;
        const Estimate out = step(e, k * 1000, count, {{k * 1000 - 1, count}});
        EXPECT_TRUE(test::all_finite(out)) << k;
      }
    }
  }
}

TEST(EdgeTime, RefusesATimeoutOutOfRange) {
  for (const char* value : {"0", "-1", "1e9", "soon"}) {
    const edgestamp_param params[1] = {{"timeout_s", value}};
    try {
      create_strategy("edge_time", Axis{kClockHz, 1.0}, params, 1);
      ADD_FAILURE() << value << " accepted";
    } catch (const ParameterError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("timeout_s"), std::string::npos) << message;
      EXPECT_NE(message.find("allowed: [1e-06, 3600]"), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace edgestamp
