// skip: auto: the rule (a shorter window at higher jerk, larger σ at higher event rates for the
// same motion shape, within [0, max_skip], σ+1 1, 2 or a multiple of 4, hysteresis), the
// reported σ, and fixed σ left bit for bit as it was before automatic skip existed.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "auto_skip.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "strategy_registry.hpp"
#include "time_stamping.hpp"
#include "trajectory_events.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 20e6;
const sim::CardTiming kTiming{kClockHz, 1e3};

TimeStampingEstimator make_auto(std::uint32_t max_skip) {
  TimeStampingConfig config;
  config.auto_skip = true;
  config.auto_skip_config.max_skip = max_skip;
  return TimeStampingEstimator(Axis{kClockHz, 1.0}, config);
}

// σ reported over the second half of `seconds` at constant velocity (ideal encoder).
std::set<std::uint32_t> steady_skips(double counts_per_s, std::uint32_t max_skip) {
  const sim::ConstantVelocityProfile profile(counts_per_s, 0.3);
  const auto batches = sim::simulate_batches(profile, 1.0, kTiming, 1000);
  auto estimator = make_auto(max_skip);
  const auto estimates = test::run(estimator, batches);
  std::set<std::uint32_t> skips;
  for (std::size_t k = 500; k < estimates.size(); ++k) skips.insert(estimates[k].skip);
  return skips;
}

AutoSkipConfig with_max_skip(std::uint32_t max_skip) {
  AutoSkipConfig config;
  config.max_skip = max_skip;
  return config;
}

TEST(AutoSkipRule, StridesAreOneTwoThenMultiplesOfFourUpToMaxSkip) {
  const AutoSkip rule(5, 2, with_max_skip(63));
  EXPECT_EQ(rule.quantize(0.0), 1u);
  EXPECT_EQ(rule.quantize(1.9), 1u);
  EXPECT_EQ(rule.quantize(2.5), 2u);
  EXPECT_EQ(rule.quantize(3.99), 2u);  // 3 mixes all four edge types, as 1 does
  EXPECT_EQ(rule.quantize(4.0), 4u);
  EXPECT_EQ(rule.quantize(11.9), 8u);
  EXPECT_EQ(rule.quantize(1e9), 64u);
  // max_skip 5: σ+1 = 6 is allowed by the bound but not a multiple of 4; 4 is preferred.
  EXPECT_EQ(AutoSkip(5, 2, with_max_skip(5)).quantize(1e9), 4u);
  EXPECT_EQ(AutoSkip(5, 2, with_max_skip(2)).quantize(1e9), 3u);
  EXPECT_EQ(AutoSkip(5, 2, with_max_skip(0)).quantize(1e9), 1u);
}

TEST(AutoSkipRule, HysteresisKeepsSigmaWhenTheMotionSitsOnABoundary) {
  // A wanted stride of 3.9 and 4.1 falls on either side of the stride 2 / 4 boundary.
  AutoSkip rule(5, 2, with_max_skip(63));
  ASSERT_NE(rule.quantize(3.9), rule.quantize(4.1));
  int changes = 0;
  std::uint32_t previous = rule.settle(4.1, 1000);
  for (int i = 0; i < 200; ++i) {
    const std::uint32_t skip = rule.settle(i % 2 == 0 ? 3.9 : 4.1, 1000);
    if (skip != previous) ++changes;
    previous = skip;
  }
  EXPECT_LE(changes, 1);
  EXPECT_EQ(rule.settle(1e9, 9), 1u);  // capped to what the history holds: 2 * 4 + 1 events
}

TEST(AutoSkipRule, TheStrideAtMostDoublesPerUpdateAndFallsAtOnce) {
  // The derivative is measured at the current stride, so a noisy estimate at one stride
  // could ask for a much longer one, which measures differently again: a calibrated axis
  // went 3 -> 11 -> 3 -> 19 -> 3 in five samples (0.39 rad/s error at one). Growing at most
  // twofold per update takes that out; falling stays immediate, the safe direction.
  AutoSkip rule(5, 2, with_max_skip(63));
  std::vector<std::uint32_t> strides;
  for (int i = 0; i < 6; ++i) strides.push_back(rule.settle(1e9, 1000) + 1);
  EXPECT_EQ(strides, (std::vector<std::uint32_t>{2, 4, 8, 16, 32, 64}));
  EXPECT_EQ(rule.settle(1.0, 1000), 0u);  // wanted 1: straight back to sigma 0
}

TEST(AutoSkipRule, KIsTheNewestThenEveryStrideBackAndLostEventsKeepThePhase) {
  EventHistory history;
  history.configure(32);
  for (std::int64_t k = 1; k <= 10; ++k) history.push({k * 100, k});
  history.push_lost(2);  // events 11 and 12
  for (std::int64_t k = 13; k <= 14; ++k) history.push({k * 100, k});
  StrideSelection k_set;
  k_set.select(history, 4, 5);
  std::vector<std::int64_t> edges;
  for (std::uint32_t i = 0; i < k_set.size(); ++i) edges.push_back(k_set[i].edge);
  EXPECT_EQ(edges, (std::vector<std::int64_t>{14, 10, 6, 2}));  // 14 - 4 j: one edge type
  k_set.select(history, 1, 5);
  edges.clear();
  for (std::uint32_t i = 0; i < k_set.size(); ++i) edges.push_back(k_set[i].edge);
  EXPECT_EQ(edges, (std::vector<std::int64_t>{14, 13, 10, 9, 8}));  // placeholders skipped
  // Times: 100 .. 1000, the placeholders at 1000, then 1300, 1400.
  EXPECT_EQ(history.count_since(1000), 5u);
  EXPECT_EQ(history.count_since(1001), 2u);
  EXPECT_EQ(history.count_since(0), history.size());
}

TEST(AutoSkip, WithCalibrationTheDefaultEdgeErrorIsTheTablesAndTheWindowsShorter) {
  // A calibrated encoder's edges are off by what the table missed (~0.005 counts), not by the
  // raw 0.15: with the raw value auto chose windows 5-9 times too long for corrected events
  // (paper's pi/2 sine, calibrated: 0.114 rad/s against 0.013 at sigma 0).
  const sim::SineProfile profile(100.0, 1.0, 0.0);
  const auto batches = sim::simulate_batches(profile, 1.0, kTiming, 2000);
  const auto mean_skip = [&](std::vector<edgestamp_param> params) {
    params.push_back({"skip", "auto"});
    params.push_back({"calibrate", "true"});
    params.push_back({"counts_per_rev", "400"});
    auto estimator =
        create_strategy("time_stamping", Axis{kClockHz, 1.0}, params.data(), params.size());
    const auto estimates = test::run(*estimator, batches);
    double sum = 0.0;
    for (std::size_t k = 1000; k < estimates.size(); ++k) sum += estimates[k].skip;
    return sum / 1000.0;
  };
  const double calibrated_default = mean_skip({});
  const double raw_default = mean_skip({{"edge_error_counts", "0.15"}});
  const double explicit_small = mean_skip({{"edge_error_counts", "0.005"}});
  EXPECT_DOUBLE_EQ(calibrated_default, explicit_small);
  EXPECT_LT(2.0 * calibrated_default, raw_default);
}

TEST(AutoSkip, PicksLargerSigmaAtHigherEventRates) {
  std::uint32_t previous = 0;
  for (double rate : {50.0, 200.0, 1000.0, 5000.0, 20000.0, 100000.0}) {
    const auto skips = steady_skips(rate, 63);
    ASSERT_EQ(skips.size(), 1u) << rate << " events/s: constant speed, constant sigma";
    const std::uint32_t skip = *skips.begin();
    EXPECT_GE(skip, previous) << rate;
    EXPECT_LE(skip, 63u);
    if (skip >= 3) {
      EXPECT_EQ((skip + 1) % 4, 0u) << rate;
    }
    previous = skip;
  }
  // No jerk: the window spans max_window_s, 0.25 s; at 50 events/s 12 events fall in it,
  // (12 - 1) / 4 = 2.75 strides: σ+1 = 2.
  EXPECT_EQ(*steady_skips(50.0, 63).begin(), 1u);
  EXPECT_EQ(*steady_skips(100000.0, 63).begin(), 63u);  // capped
  EXPECT_GT(*steady_skips(1000.0, 63).begin(), *steady_skips(200.0, 63).begin());
}

// σ over the samples near the velocity peaks (x = 0) of a sine of `counts` at `hz`, seconds
// 1 to 3 (ideal encoder), as [smallest, largest].
std::pair<std::uint32_t, std::uint32_t> skips_at_peak_speed(double counts, double hz) {
  const sim::SineProfile profile(counts, hz, 0.0);
  const auto batches = sim::simulate_batches(profile, 1.0, kTiming, 3000);
  auto estimator = make_auto(63);
  const auto estimates = test::run(estimator, batches);
  std::pair<std::uint32_t, std::uint32_t> range{1000, 0};
  for (std::size_t k = 1000; k < estimates.size(); ++k) {
    const double half_cycles = 2.0 * hz * batches[k].t_s;
    if (std::fabs(half_cycles - std::round(half_cycles)) > 0.04) continue;
    range.first = std::min(range.first, estimates[k].skip);
    range.second = std::max(range.second, estimates[k].skip);
  }
  return range;
}

TEST(AutoSkip, PicksLargerSigmaAtHigherEventRatesForTheSameSine) {
  // The paper's case (Fig. 10): one frequency, larger amplitudes. Jerk and rate both grow
  // with the amplitude A; T ~ A^(-1/3), events in T ~ A^(2/3).
  const auto small = skips_at_peak_speed(20.0, 1.0);
  const auto medium = skips_at_peak_speed(80.0, 1.0);
  const auto large = skips_at_peak_speed(320.0, 1.0);
  EXPECT_LT(small.second, medium.first);
  EXPECT_LT(medium.second, large.first);
}

TEST(AutoSkip, PicksAShorterWindowAtHigherJerkForTheSameEventRate) {
  // The same peak speed, 1005 counts/s, so the same event rate; the 4 Hz sine has 16 times
  // the jerk (A w^3) at the peak, and the fit window should be 16^(1/3) = 2.5 times shorter.
  const auto slow = skips_at_peak_speed(160.0, 1.0);
  const auto fast = skips_at_peak_speed(40.0, 4.0);
  EXPECT_LT(fast.second, slow.first);
  EXPECT_LE(2 * (fast.second + 1), slow.first + 1);
}

TEST(AutoSkip, NeverLeavesTheAllowedRange) {
  // Reversals, standstill at the peaks and 1900 counts/s in between.
  const sim::SineProfile profile(100.0, 3.0, 0.25);
  const auto batches = sim::simulate_batches(profile, 1.0, kTiming, 2000);
  for (std::uint32_t max_skip : {0u, 2u, 5u, 63u}) {
    auto estimator = make_auto(max_skip);
    std::set<std::uint32_t> seen;
    for (const Estimate& e : test::run(estimator, batches)) {
      ASSERT_LE(e.skip, max_skip);
      if (e.skip >= 3) {
        EXPECT_EQ((e.skip + 1) % 4, 0u) << "sigma " << e.skip;
      }
      seen.insert(e.skip);
    }
    EXPECT_EQ(*seen.begin(), 0u) << "max_skip " << max_skip << ": slow near the reversals";
    if (max_skip == 5) {
      EXPECT_EQ(*seen.rbegin(), 3u);
    }
    if (max_skip == 63) {
      EXPECT_GE(*seen.rbegin(), 7u);
    }
  }
}

TEST(AutoSkip, SameEdgeSelectionCancelsDutyCycleAndPhaseErrors) {
  // Only the errors that differ between the four edges of a line: with σ+1 a multiple of 4
  // every event of K is the same edge type, newest included, so the slope is exact. Fixed
  // σ = 3 (eq. (5) phase) puts a different edge type first three times out of four.
  const sim::EncoderModel model(100, sim::EncoderErrors{0.0, 7.0, 2.0, 0.0, 1});
  const double rad_per_s = 1000.0 / model.counts_per_rad();  // 1000 counts/s
  const sim::ConstantVelocityProfile profile(rad_per_s, 0.01);
  const auto batches = sim::simulate_batches(profile, model, kTiming, 1000);
  const Axis axis{kClockHz, 1.0 / model.counts_per_rad()};
  TimeStampingConfig automatic;
  automatic.auto_skip = true;
  TimeStampingEstimator auto_estimator(axis, automatic);
  TimeStampingEstimator fixed_estimator(axis, TimeStampingConfig{5, 2, 3});
  const auto with_auto = test::run(auto_estimator, batches);
  const auto with_fixed = test::run(fixed_estimator, batches);
  double auto_error = 0.0;
  double fixed_error = 0.0;
  for (std::size_t k = 200; k < batches.size(); ++k) {
    ASSERT_EQ((with_auto[k].skip + 1) % 4, 0u);
    EXPECT_EQ(with_auto[k].events_used, 5u);
    EXPECT_EQ(with_fixed[k].skip, 3u);
    auto_error = std::fmax(auto_error, std::fabs(with_auto[k].velocity - rad_per_s));
    fixed_error = std::fmax(fixed_error, std::fabs(with_fixed[k].velocity - rad_per_s));
  }
  EXPECT_LT(auto_error, 1e-3 * rad_per_s);
  EXPECT_GT(fixed_error, 10.0 * auto_error);
}

TEST(AutoSkip, ParametersAreCheckedAtCreation) {
  const Axis axis{kClockHz, 1e-3};
  const auto error = [&](const std::vector<edgestamp_param>& params) -> std::string {
    try {
      return create_strategy("time_stamping", axis, params.data(), params.size()) ? "" : "null";
    } catch (const std::exception& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error({{"skip", "auto"}}), "");
  EXPECT_EQ(error({{"skip", "auto"}, {"max_skip", "7"}}), "");
  EXPECT_EQ(error({{"skip", "auto"}, {"edge_error_counts", "0.05"}, {"max_window_s", "1"}}), "");
  EXPECT_NE(error({{"edge_error_counts", "0.05"}}).find("need 'skip' = auto"), std::string::npos);
  EXPECT_NE(error({{"max_window_s", "1"}}).find("need 'skip' = auto"), std::string::npos);
  EXPECT_NE(error({{"skip", "3"}, {"max_skip", "7"}}).find("need 'skip' = auto"),
            std::string::npos);
  EXPECT_NE(error({{"skip", "auto"}, {"max_skip", "1001"}}).find("'max_skip'"), std::string::npos);
  EXPECT_NE(error({{"skip", "auto"}, {"edge_error_counts", "0"}}).find("'edge_error_counts'"),
            std::string::npos);
  EXPECT_NE(error({{"skip", "auto"}, {"window_s", "0.05"}}), "");  // the rate rule's key is gone
}

// A deterministic stream with reversals, four speeds and per-edge jitter, integers only.
std::vector<Sample> golden_stream(std::vector<std::vector<Event>>& store) {
  std::vector<Sample> samples;
  store.assign(3000, {});
  std::int64_t ticks = 0;
  std::int64_t count = 0;
  int direction = 1;
  int run = 0;
  std::uint64_t k = 0;
  for (std::size_t s = 0; s < store.size(); ++s) {
    const std::int64_t sample_ticks = static_cast<std::int64_t>(s + 1) * 20000;
    while (true) {
      const std::int64_t slow = 1 + static_cast<std::int64_t>((k / 700) % 4);
      const std::int64_t dt = slow * (1500 + static_cast<std::int64_t>((k * 7919) % 2001)) +
                              ((k % 4) == 1 ? 173 : 0) - ((k % 4) == 3 ? 91 : 0);
      if (ticks + dt > sample_ticks) break;
      ticks += dt;
      count += direction;
      store[s].push_back({ticks, count});
      ++k;
      if (++run >= (direction > 0 ? 57 + static_cast<int>(k % 13) : 31)) {
        direction = -direction;
        run = 0;
      }
    }
    samples.push_back({sample_ticks, count, store[s].data(),
                       static_cast<std::uint32_t>(store[s].size()), 0, 0, 0});
  }
  return samples;
}

// FNV-1a over every field of every estimate, bit for bit.
std::uint64_t digest(Estimator& estimator, const std::vector<Sample>& samples) {
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xff;
      h *= 1099511628211ull;
    }
  };
  for (const Sample& sample : samples) {
    const Estimate e = estimator.update(sample);
    mix(std::bit_cast<std::uint64_t>(e.position));
    mix(std::bit_cast<std::uint64_t>(e.velocity));
    mix(std::bit_cast<std::uint64_t>(e.acceleration));
    mix((std::uint64_t{e.status} << 32) | e.events_used);
    mix((std::uint64_t{e.skip} << 32) | e.events_rejected);
  }
  return h;
}

TEST(AutoSkip, FixedSkipIsBitIdenticalToTheEstimatorBeforeAutoSkip) {
  // Digests of the fixed-skip path, locked when skip: auto and calibration were added beside
  // it (same stream and digest at -O0 and -O3 alike), and taken again when the standstill
  // bound became conditional on the fit leaving the count interval (time_stamping.cpp,
  // bound_to_count_interval): a change here must be a deliberate change of that path.
  struct Golden {
    std::uint32_t events, order, skip;
    std::uint64_t digest;
  };
  const Golden golden[] = {{5, 2, 0, 0x5dee29bdb3c47793ull}, {5, 2, 1, 0xf44c43174d2f9837ull},
                           {5, 2, 3, 0x3afe37ef4fdef1b7ull}, {5, 2, 7, 0xd2eafa435dcad2b0ull},
                           {8, 3, 3, 0xa97b3382ee7f1da3ull}, {5, 1, 20, 0x9ec9748eed677b36ull}};
  std::vector<std::vector<Event>> store;
  const auto samples = golden_stream(store);
  for (const Golden& g : golden) {
    TimeStampingEstimator estimator(Axis{20e6, 1e-3},
                                    TimeStampingConfig{g.events, g.order, g.skip});
    EXPECT_EQ(digest(estimator, samples), g.digest)
        << "n " << g.events << " m " << g.order << " sigma " << g.skip;
  }
}

}  // namespace
}  // namespace edgestamp
