// The event-driven Kalman filter on the edges (edge_kalman): the direction of its claims on
// simulated motion (a 2-count dither against the PLL, constant velocity, a ramp), and its
// handling of reset, bad input and register files.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "edge_kalman.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "strategy_registry.hpp"
#include "trajectory_events.hpp"

namespace edgestamp {
namespace {

constexpr double kCountsPerRev = 400.0;
constexpr double kRadPerCount = 2.0 * std::numbers::pi / kCountsPerRev;
const sim::CardTiming kTiming{20e6, 1e3};

std::unique_ptr<Estimator> create(const char* strategy, std::vector<edgestamp_param> params = {},
                                  const Axis& axis = Axis{kTiming.clock_hz, kRadPerCount}) {
  auto estimator = create_strategy(strategy, axis, params.data(), params.size());
  EXPECT_TRUE(estimator) << strategy;
  return estimator;
}

// RMS velocity error [rad/s] of `estimator` on `batches` after `skip` samples.
double rms_velocity_error(Estimator& estimator, const std::vector<sim::Batch>& batches,
                          std::size_t skip) {
  const std::vector<Estimate> estimates = test::run(estimator, batches);
  double sum = 0.0;
  for (std::size_t k = skip; k < batches.size(); ++k) {
    const double e = estimates[k].velocity - batches[k].truth.velocity_rad_s;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(batches.size() - skip));
}

// Failed before the edge variance was adapted from the innovations and implausible table
// offsets were ignored (0.95 rad/s against the PLL's 0.36): the table learned +-0.5 counts
// on this dither.
TEST(EdgeKalman, BeatsThePllOnATwoCountDither) {
  // A position loop holding still: a 2-count sine at 5 Hz (robustness.yaml's dither_2counts),
  // a few edges per cycle and a reversal every 100 ms. Untuned defaults against the PLL at
  // its defaults and at the best bandwidth of the suite's grid, both orders.
  const sim::SineProfile profile(2.0 * kRadPerCount, 5.0, 0.5 * kRadPerCount);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 4000);  // 4 s
  auto kalman = create("edge_kalman");
  const double kf = rms_velocity_error(*kalman, batches, 1000);
  double best_pll = std::numeric_limits<double>::infinity();
  for (const char* order : {"2", "3"}) {
    auto pll_default = create("pll", {{"order", order}});
    const double at_default = rms_velocity_error(*pll_default, batches, 1000);
    EXPECT_LT(kf, at_default) << "order " << order << " at its default";
    for (const char* bandwidth : {"2", "5", "10", "20", "40", "50"}) {
      auto pll = create("pll", {{"order", order}, {"bandwidth_hz", bandwidth}});
      best_pll = std::min(best_pll, rms_velocity_error(*pll, batches, 1000));
    }
  }
  EXPECT_LT(kf, best_pll);
}

TEST(EdgeKalman, TracksAConstantVelocity) {
  const double v = 0.75;  // rad/s: 48 counts/s, one edge every 21 samples
  const sim::ConstantVelocityProfile profile(v, 0.3 * kRadPerCount);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 3000);
  auto kalman = create("edge_kalman");
  const std::vector<Estimate> estimates = test::run(*kalman, batches);
  for (std::size_t k = 1500; k < estimates.size(); ++k) {
    ASSERT_TRUE(estimates[k].status & status::kValid) << k;
    EXPECT_NEAR(estimates[k].velocity, v, 0.01 * v) << "sample " << k;
    EXPECT_NEAR(estimates[k].acceleration, 0.0, 2.0) << "sample " << k;
  }
}

TEST(EdgeKalman, TracksARamp) {
  // 20 rad/s^2 from rest: velocity and acceleration both followed, within a few percent of
  // the end velocity once the bank has settled on a jerk level.
  const double a = 20.0;
  const sim::ConstantAccelerationProfile profile(a, 0.0, 0.0);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 2000);
  auto kalman = create("edge_kalman");
  const std::vector<Estimate> estimates = test::run(*kalman, batches);
  for (std::size_t k = 1000; k < estimates.size(); ++k) {
    const double v = batches[k].truth.velocity_rad_s;
    EXPECT_NEAR(estimates[k].velocity, v, 0.01 * v + 0.05) << "sample " << k;
    EXPECT_NEAR(estimates[k].acceleration, a, 0.2 * a) << "sample " << k;
  }
}

// Failed before a predicted turn that this axis's history shows to be a stop was held as
// one (held_as_stop()): the bank carried the deceleration through zero and into the dwell,
// about 1 rad/s the wrong way for 30 ms at every stop (RMS 0.46 rad/s over the dwells' first
// 100 ms).
TEST(EdgeKalman, APointToPointMoveEndsAtRestOnceItsStopsAreLearned) {
  // The suite's trapezoid: 2 pi at 8 rad/s, 40 rad/s^2, 0.5 s dwells; 10 s, six stops.
  const sim::TrapezoidalMoveProfile profile(2.0 * std::numbers::pi, 8.0, 40.0, 0.5,
                                            0.3 * kRadPerCount);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 10000);
  auto kalman = create("edge_kalman");
  const std::vector<Estimate> estimates = test::run(*kalman, batches);
  // The first 100 ms of every dwell after the first two stops (which teach the axis's habit).
  double sum = 0.0;
  std::size_t samples = 0;
  const double half_cycle_s = profile.move_s() + profile.dwell_s();
  for (int stop = 2; stop < 6; ++stop) {
    const double stop_s = stop * half_cycle_s + profile.move_s();
    for (auto k = static_cast<std::size_t>(stop_s * kTiming.rate_hz);
         k < static_cast<std::size_t>((stop_s + 0.1) * kTiming.rate_hz); ++k) {
      sum += estimates[k].velocity * estimates[k].velocity;
      ++samples;
    }
  }
  ASSERT_GT(samples, 390u);
  EXPECT_LT(std::sqrt(sum / static_cast<double>(samples)), 0.1) << "rad/s";
}

// Turns on a sine are reversals: the stop hold must not engage there (it would report rest
// while the axis is already on its way back).
TEST(EdgeKalman, ASinesTurnsAreNotTakenForStops) {
  const sim::SineProfile profile(std::numbers::pi / 2.0, 1.0, 0.3 * kRadPerCount);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 5000);
  auto kalman = create("edge_kalman");
  const std::vector<Estimate> estimates = test::run(*kalman, batches);
  for (std::size_t k = 1000; k < estimates.size(); ++k) {
    EXPECT_NEAR(estimates[k].velocity, batches[k].truth.velocity_rad_s, 0.05) << "sample " << k;
  }
}

TEST(EdgeKalman, AFullFifoEverySampleIsTracked) {
  // 60 000 counts/s accelerating at 6000 counts/s^2: 60 to 63 events a sample, of which at
  // most 16 are fused (the bound on a full FIFO's work).
  const sim::PolynomialProfile profile({0.3, 60000.0, 3000.0});
  const auto batches = sim::simulate_batches(profile, 1.0, kTiming, 500);
  auto kalman = create("edge_kalman", {{"counts_per_rev", "400"}}, Axis{kTiming.clock_hz, 1.0});
  const std::vector<Estimate> estimates = test::run(*kalman, batches);
  ASSERT_GE(batches[100].events.size(), 60u);
  for (std::size_t k = 100; k < estimates.size(); ++k) {
    const double v = batches[k].truth.velocity_rad_s;
    EXPECT_NEAR(estimates[k].velocity, v, 1e-4 * v) << "sample " << k;
    EXPECT_NEAR(estimates[k].acceleration, 6000.0, 300.0) << "sample " << k;
  }
}

TEST(EdgeKalman, ResetForgetsTheMotion) {
  const sim::ConstantVelocityProfile profile(5.0, 0.0);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 500);
  auto kalman = create("edge_kalman");
  test::run(*kalman, batches);
  kalman->reset();
  const Estimate e = kalman->update(
      {batches.back().sample_ticks + 20000, batches.back().sample_count, nullptr, 0, 0, 0, 0});
  EXPECT_TRUE(e.status & status::kWarmingUp);
  EXPECT_EQ(e.velocity, 0.0);
  EXPECT_EQ(e.events_used, 0u);
}

TEST(EdgeKalman, BadInputIsFlaggedCountedAndNeverNaN) {
  auto kalman = create("edge_kalman", {{"calibrate", "false"}}, Axis{1e6, 1.0});
  kalman->update({0, 0, nullptr, 0, 0, 0, 0});
  const std::vector<Event> good = {{100, 1}, {200, 2}, {300, 3}};
  const Estimate ok = kalman->update({1000, 3, good.data(), 3, 0, 0, 0});
  EXPECT_FALSE(ok.status & status::kBadInput);
  // Back in time, kept, no transition, after the sample: three rejected, one kept.
  const std::vector<Event> bad = {{250, 4}, {1500, 4}, {1600, 4}, {2500, 3}};
  const Estimate e = kalman->update({2000, 4, bad.data(), 4, 0, 0, 0});
  EXPECT_EQ(e.events_rejected, 3u);
  EXPECT_EQ(e.events_used, 1u);
  EXPECT_TRUE(e.status & status::kBadInput);
  EXPECT_TRUE(e.status & status::kValid);
  // events == nullptr with a count: flagged, all rejected.
  const Estimate null_events = kalman->update({3000, 4, nullptr, 5, 0, 0, 0});
  EXPECT_TRUE(null_events.status & status::kBadInput);
  EXPECT_EQ(null_events.events_rejected, 5u);
  // Sample time going back: the last estimate held, not valid.
  const Estimate back = kalman->update({2500, 4, nullptr, 0, 0, 0, 0});
  EXPECT_EQ(back.status, status::kBadInput);
  EXPECT_EQ(back.position, null_events.position);
  // A corrupt counter 2^62 counts away, and ticks near the int64 end: finite, flagged.
  const std::int64_t huge = std::int64_t{1} << 62;
  const std::vector<Event> wild = {{3500, huge}, {std::numeric_limits<std::int64_t>::max() - 1, 5}};
  for (int i = 0; i < 3; ++i) {
    const Estimate w = kalman->update(
        {std::numeric_limits<std::int64_t>::max() - 10 + i, huge, wild.data(), 2, 0, 0, 0});
    EXPECT_TRUE(std::isfinite(w.position) && std::isfinite(w.velocity) &&
                std::isfinite(w.acceleration));
    EXPECT_TRUE(w.status & status::kBadInput);
  }
}

TEST(EdgeKalman, LostEventsAreFlaggedAndTheJumpAccepted) {
  auto kalman = create("edge_kalman", {{"calibrate", "false"}}, Axis{1e6, 1.0});
  kalman->update({0, 0, nullptr, 0, 0, 0, 0});
  const std::vector<Event> events = {{400, 4}, {500, 5}};  // events 1..3 lost
  const Estimate e = kalman->update({600, 5, events.data(), 2, 3, 0, 0});
  EXPECT_TRUE(e.status & status::kEventsLost);
  EXPECT_FALSE(e.status & status::kBadInput);
  EXPECT_EQ(e.events_rejected, 0u);
}

TEST(EdgeKalman, RegisterFileSamplesAreUsed) {
  // A card that keeps the last 5 edges (skip 0) and delivers them every sample, each with the
  // edge crossed: the filter takes the new ones and tracks the velocity.
  const double v = 3.0;  // rad/s: 191 counts/s
  const sim::ConstantVelocityProfile profile(v, 0.3 * kRadPerCount);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 2000);
  auto kalman = create("edge_kalman");
  std::vector<Event> registers;
  for (std::size_t k = 0; k < batches.size(); ++k) {
    for (const Event& event : batches[k].events) registers.push_back(event);  // moving up
    if (registers.size() > 5) registers.erase(registers.begin(), registers.end() - 5);
    Sample sample = batches[k].view();
    sample.events = registers.data();
    sample.event_count = static_cast<std::uint32_t>(registers.size());
    sample.flags = EDGESTAMP_SAMPLE_REGISTER_FILE;
    const Estimate e = kalman->update(sample);
    EXPECT_FALSE(e.status & status::kBadInput) << "sample " << k;
    if (k >= 1000) {
      EXPECT_NEAR(e.velocity, v, 0.01 * v) << "sample " << k;
    }
  }
}

TEST(EdgeKalman, ParametersAreChecked) {
  const Axis axis{20e6, kRadPerCount};
  const std::vector<edgestamp_param> reversed = {{"q_min", "1e6"}, {"q_max", "1e3"}};
  EXPECT_THROW(create_strategy("edge_kalman", axis, reversed.data(), reversed.size()),
               ParameterError);
  const std::vector<edgestamp_param> orphan = {{"calibrate", "false"}, {"counts_per_rev", "400"}};
  EXPECT_THROW(create_strategy("edge_kalman", axis, orphan.data(), orphan.size()), ParameterError);
  // Calibration needs a whole number of counts per revolution.
  EXPECT_THROW(create_strategy("edge_kalman", Axis{20e6, 0.3}, nullptr, 0), ParameterError);
  EXPECT_TRUE(create_strategy("edge_kalman", Axis{20e6, 0.3},
                              std::vector<edgestamp_param>{{"calibrate", "false"}}.data(), 1));
}

TEST(EdgeKalman, TableDefaultsAreTheEstimatorsOwn) {
  const EdgeKalmanConfig config;
  const auto table = strategy_parameters("edge_kalman");
  const auto fallback = [&](std::string_view key) {
    for (const ParameterSpec& spec : table) {
      if (spec.key == key) return spec.fallback;
    }
    ADD_FAILURE() << "no key " << key;
    return 0.0;
  };
  EXPECT_EQ(fallback("edge_error_counts"), config.edge_error_counts);
  EXPECT_EQ(fallback("calibrated_error_counts"), config.calibrated_error_counts);
  EXPECT_EQ(fallback("time_error_ticks"), config.time_error_ticks);
  EXPECT_EQ(fallback("q_min"), config.q_min);
  EXPECT_EQ(fallback("q_max"), config.q_max);
  EXPECT_EQ(fallback("models"), config.models);
  EXPECT_EQ(fallback("switch_s"), config.switch_s);
  EXPECT_EQ(fallback("max_gap_s"), config.max_gap_s);
  EXPECT_EQ(fallback("adapt_edge_error"), config.adapt_edge_error ? 1.0 : 0.0);
  EXPECT_EQ(fallback("calibrate"), config.calibrate ? 1.0 : 0.0);
  EXPECT_EQ(fallback("calibration_events"), config.calibration.window_events);
  EXPECT_EQ(fallback("calibration_memory"), config.calibration.memory);
  EXPECT_EQ(fallback("calibration_learns_per_update"), config.calibration.learns_per_update);
}

// type: recommended is the README's default (issue 17): an alias the plugin resolves to a
// strategy and its defaults, named in its summary for tools to report, with the same keys.
TEST(EdgeKalman, RecommendedIsAnAliasOfItWithItsDefaults) {
  const sim::SineProfile profile(std::numbers::pi / 2.0, 1.0, 0.0);
  const auto batches = sim::simulate_batches(profile, 1.0 / kRadPerCount, kTiming, 1500);
  auto alias = create("recommended");
  auto kalman = create("edge_kalman");
  const std::vector<Estimate> a = test::run(*alias, batches);
  const std::vector<Estimate> b = test::run(*kalman, batches);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].velocity, b[k].velocity) << k;
    ASSERT_EQ(a[k].acceleration, b[k].acceleration) << k;
    ASSERT_EQ(a[k].status, b[k].status) << k;
  }
  std::string summary;
  for (const edgestamp_strategy_info& info : strategy_infos()) {
    if (std::string(info.name) == "recommended") summary = info.summary;
  }
  EXPECT_EQ(summary.rfind("alias of edge_kalman:", 0), 0u) << summary;
  // Its keys are the target's: a key edge_kalman does not know is refused the same way.
  std::vector<edgestamp_param> wrong{{"skip", "3"}};
  EXPECT_THROW(create_strategy("recommended", Axis{kTiming.clock_hz, kRadPerCount}, wrong.data(),
                               wrong.size()),
               ParameterError);
}

}  // namespace
}  // namespace edgestamp
