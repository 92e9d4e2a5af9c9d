// skip: auto: the rule (a shorter window at higher jerk, larger σ at higher event rates for the
// same motion shape, within [0, max_skip], σ+1 1, 2 or a multiple of 4, hysteresis), the
// reported σ, and fixed σ left bit for bit as it was before automatic skip existed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include "auto_skip.hpp"
#include "edge_error_pattern.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "strategy_registry.hpp"
#include "time_stamping.hpp"
#include "trajectory_events.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 20e6;
const sim::CardTiming kTiming{kClockHz, 1e3};

// The estimates of time stamping with skip: auto (at most `max_skip`) on `profile` over
// `samples` periods of a 1 kHz controller, with the batches they came from.
struct AutoRun {
  std::vector<sim::Batch> batches;
  std::vector<Estimate> estimates;
};
AutoRun run_auto(const sim::EncoderModel& model, const sim::MotionProfile& profile,
                 std::size_t samples, std::uint32_t max_skip = AutoSkipConfig{}.max_skip) {
  AutoRun run{sim::simulate_batches(profile, model, kTiming, samples), {}};
  TimeStampingConfig config;
  config.auto_skip = true;
  config.auto_skip_config.max_skip = max_skip;
  TimeStampingEstimator estimator(Axis{kClockHz, 1.0 / model.counts_per_rad()}, config);
  run.estimates = test::run(estimator, run.batches);
  return run;
}

// σ reported over the second half of a run at a constant `counts_per_s` on a disc of 100
// lines with `errors`.
std::set<std::uint32_t> steady_skips(const sim::EncoderErrors& errors, double counts_per_s,
                                     std::size_t samples,
                                     std::uint32_t max_skip = AutoSkipConfig{}.max_skip) {
  const sim::EncoderModel model(100, errors);
  const sim::ConstantVelocityProfile profile(counts_per_s / model.counts_per_rad(), 0.3);
  const AutoRun run = run_auto(model, profile, samples, max_skip);
  std::set<std::uint32_t> skips;
  for (std::size_t k = samples / 2; k < run.estimates.size(); ++k) {
    skips.insert(run.estimates[k].skip);
  }
  return skips;
}

// σ over the second half of 1 s at constant velocity, typical HEDS-5540 errors.
std::set<std::uint32_t> steady_skips(double counts_per_s, std::uint32_t max_skip) {
  return steady_skips(sim::EncoderErrors{}, counts_per_s, 1000, max_skip);  // cycle 3, pw 7, ph 2
}

AutoSkipConfig with_max_skip(std::uint32_t max_skip) {
  AutoSkipConfig config;
  config.max_skip = max_skip;
  return config;
}

// σ over the second half of 3 s at a constant `counts_per_s` with `errors` (every other 0).
std::set<std::uint32_t> steady_skips_with(const sim::EncoderErrors& errors, double counts_per_s) {
  return steady_skips(errors, counts_per_s, 3000);
}

sim::EncoderErrors only(double cycle_deg, double pulse_width_deg, double phase_deg) {
  sim::EncoderErrors errors;
  errors.cycle_deg = cycle_deg;
  errors.pulse_width_deg = pulse_width_deg;
  errors.phase_deg = phase_deg;
  return errors;
}

// Which stride cancels the encoder's errors is read from the events, not assumed (issue 17).
// At 50 events/s T_max = 0.25 s holds 12 events: (n-1) s + 1 <= 13 allows σ+1 = 1, 2 or 3.
// An A/B phase error moves every second edge: σ+1 = 2 (one channel) cancels it, 3 does not.
TEST(AutoSkip, PicksSigmaOneWhenTheEdgeErrorRepeatsEverySecondEdge) {
  EXPECT_EQ(steady_skips_with(only(0.0, 0.0, 20.0), 50.0), (std::set<std::uint32_t>{1}));
  // Random line errors only, the same for a line's four edges: nothing to cancel, the longer
  // span wins (the rule before issue 17 never allowed σ+1 = 3).
  EXPECT_EQ(steady_skips_with(only(6.0, 0.0, 0.0), 50.0), (std::set<std::uint32_t>{2}));
}

// At 100 events/s T_max holds 25 events: σ+1 up to 6. A duty-cycle error moves the falling
// edges against the rising ones, period 4: only σ+1 = 4 cancels it. A phase error alone is
// cancelled by every even stride: 6 spans longer.
TEST(AutoSkip, PicksAMultipleOfFourForADutyCycleErrorAndAnyEvenStrideForAPhaseError) {
  EXPECT_EQ(steady_skips_with(only(0.0, 14.0, 0.0), 100.0), (std::set<std::uint32_t>{3}));
  EXPECT_EQ(steady_skips_with(only(0.0, 0.0, 20.0), 100.0), (std::set<std::uint32_t>{5}));
}

TEST(AutoSkipRule, TheStrideAtMostDoublesPerUpdateAndFallsAtOnce) {
  // The derivative is measured at the current stride, so a noisy estimate at one stride
  // could ask for a much longer one, which measures differently again: a calibrated axis
  // went 3 -> 11 -> 3 -> 19 -> 3 in five samples (0.39 rad/s error at one). Growing at most
  // twofold per update takes that out; falling stays immediate, the safe direction.
  EventHistory fast;  // 100 000 events/s for 10 ms, an ideal disc: T_max wants the cap
  fast.configure(4 * 64 + 1);
  for (std::int64_t k = 0; k < 1000; ++k) fast.push({k * 200, k});
  AutoSkip rule(5, 2, with_max_skip(63));
  std::vector<std::uint32_t> strides;
  for (int i = 0; i < 7; ++i) strides.push_back(rule.update(fast, kClockHz) + 1);
  for (std::size_t i = 1; i < strides.size(); ++i) {
    EXPECT_LE(strides[i], 2 * strides[i - 1]) << i;
  }
  EXPECT_EQ(strides.back(), 64u);
  EventHistory slow;  // 40 events/s: at most σ+1 = 2 spans T_max
  slow.configure(4 * 64 + 1);
  for (std::int64_t k = 0; k < 100; ++k) slow.push({k * 500'000, k});
  const std::uint32_t fallen = rule.update(slow, kClockHz) + 1;
  EXPECT_LE(fallen, 2u);
  EXPECT_LE(rule.update(fast, kClockHz) + 1, 2 * fallen);  // and up again one doubling at a time
}

// The pattern itself: residuals by edge type, against offsets put there on purpose.
TEST(EdgeErrorPattern, MeasuresThePeriodicAndTheRandomPartsOfTheEdgeErrors) {
  // Edge c at c + a[c mod 4] + noise: a = (0.06, -0.02, 0.02, -0.06) is a period-2 part
  // 0.04 (0.06 - (-0.02) + 0.02 - (-0.06)) / 4 = 0.04, and a period-4 part with
  // ((a0 - a2)² + (a1 - a3)²) / 8 = (0.0016 + 0.0016) / 8 = 0.0004.
  const std::array<double, 4> offsets{0.06, -0.02, 0.02, -0.06};
  std::uint64_t state = 12345;
  const auto uniform = [&] {  // in [-0.5, 0.5)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1p-53 - 0.5;
  };
  const double noise_counts = 0.02;  // uniform of width 0.02 * sqrt 12: RMS 0.02
  EventHistory history;
  history.configure(64);
  EdgeErrorPattern pattern;
  const double counts_per_s = 1000.0;
  for (std::int64_t c = 1; c <= 4000; ++c) {
    const double x = static_cast<double>(c) + offsets[static_cast<std::size_t>(c & 3)] +
                     noise_counts * std::sqrt(12.0) * uniform();
    history.push({std::llround(x / counts_per_s * kClockHz), c});
    pattern.observe(history, kClockHz, nullptr);
  }
  ASSERT_TRUE(pattern.ready());
  const EdgeErrorPattern::StrideVariances v = pattern.variances();
  const double random = noise_counts * noise_counts;
  double mean_square = 0.0;
  for (double a : offsets) mean_square += a * a / 4.0;  // 0.002
  EXPECT_NEAR(v.four, random, 0.3 * random);
  EXPECT_NEAR(v.two, random + 0.0004, 0.3 * random);
  EXPECT_NEAR(v.odd, random + mean_square, 0.1 * (random + mean_square));
  EXPECT_LT(v.four, v.two);
  EXPECT_LT(v.two, v.odd);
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

TEST(AutoSkip, TheConfiguredEdgeErrorOnlyHoldsUntilTheEventsShowTheirOwn) {
  // edge_error_counts is the prior: with calibrate its default is what a table leaves
  // (0.005), identical to giving it; once the edge-error pattern is measured (about 36
  // events) the configured value no longer matters, whichever it was.
  const sim::EncoderModel model(100, only(3.0, 7.0, 2.0));
  const sim::SineProfile profile(100.0 / model.counts_per_rad(), 1.0, 0.0);
  const auto batches = sim::simulate_batches(profile, model, kTiming, 2000);
  const auto skips = [&](std::vector<edgestamp_param> params) {
    params.push_back({"skip", "auto"});
    params.push_back({"calibrate", "true"});
    params.push_back({"counts_per_rev", "400"});
    auto estimator = create_strategy("time_stamping", Axis{kClockHz, 1.0 / model.counts_per_rad()},
                                     params.data(), params.size());
    std::vector<std::uint32_t> out;
    for (const Estimate& e : test::run(*estimator, batches)) out.push_back(e.skip);
    return out;
  };
  const auto calibrated_default = skips({});
  EXPECT_EQ(calibrated_default, skips({{"edge_error_counts", "0.005"}}));
  const auto raw = skips({{"edge_error_counts", "0.15"}});
  EXPECT_NE(calibrated_default, raw);  // the prior differs at the start...
  const std::vector<std::uint32_t> late_default(calibrated_default.begin() + 1000,
                                                calibrated_default.end());
  const std::vector<std::uint32_t> late_raw(raw.begin() + 1000, raw.end());
  EXPECT_EQ(late_default, late_raw);  // ...and not once the events have shown their errors
}

TEST(AutoSkip, PicksLargerSigmaAtHigherEventRates) {
  // At constant speed the cost falls with the span up to T_max (no jerk), so σ grows with the
  // event rate. It may move between strides whose costs differ by less than the measured
  // jerk's noise (at 1000 events/s: 31 to 63), all of them multiples of 4 where one fits: the
  // duty-cycle error dominates these errors (period 4).
  std::uint32_t previous = 0;
  for (double rate : {50.0, 200.0, 1000.0, 5000.0, 20000.0, 100000.0}) {
    const auto skips = steady_skips(rate, 63);
    ASSERT_FALSE(skips.empty());
    for (std::uint32_t skip : skips) {
      EXPECT_LE(skip, 63u);
      if (skip >= 3) {
        EXPECT_EQ((skip + 1) % 4, 0u) << rate << " events/s: sigma " << skip;
      }
    }
    EXPECT_GE(*skips.begin(), previous) << rate;
    previous = *skips.begin();
  }
  // No jerk: the window spans max_window_s, 0.25 s; at 50 events/s 12 events fall in it,
  // (n-1) s + 1 <= 13: σ+1 = 3 (4 does not fit, and 2 does not cancel a period-4 error).
  EXPECT_EQ(steady_skips(50.0, 63), (std::set<std::uint32_t>{2}));
  EXPECT_EQ(steady_skips(100000.0, 63), (std::set<std::uint32_t>{63}));  // capped
  EXPECT_GT(*steady_skips(1000.0, 63).begin(), *steady_skips(200.0, 63).rbegin());
}

// The median stride σ+1 over the samples near the velocity peaks (x = 0) of a sine of
// `counts` at `hz`, seconds 1 to 3. The HEDS-5540's typical errors: on an ideal disc the edge
// errors measured are the latch's rounding, and the best windows as short as the jerk allows.
double median_stride_at_peak_speed(double counts, double hz) {
  const sim::EncoderModel model(100, only(3.0, 7.0, 2.0));
  const sim::SineProfile profile(counts / model.counts_per_rad(), hz, 0.0);
  const AutoRun run = run_auto(model, profile, 3000);
  std::vector<std::uint32_t> strides;
  for (std::size_t k = 1000; k < run.estimates.size(); ++k) {
    const double half_cycles = 2.0 * hz * run.batches[k].t_s;
    if (std::fabs(half_cycles - std::round(half_cycles)) > 0.04) continue;
    strides.push_back(run.estimates[k].skip + 1);
  }
  std::sort(strides.begin(), strides.end());
  return strides.empty() ? 0.0 : strides[strides.size() / 2];
}

TEST(AutoSkip, PicksLargerSigmaAtHigherEventRatesForTheSameSine) {
  // The paper's case (Fig. 10): one frequency, larger amplitudes. Jerk and rate both grow
  // with the amplitude A; T ~ A^(-1/3), events in T ~ A^(2/3).
  const double small = median_stride_at_peak_speed(20.0, 1.0);
  const double medium = median_stride_at_peak_speed(80.0, 1.0);
  const double large = median_stride_at_peak_speed(320.0, 1.0);
  EXPECT_LT(small, medium);
  EXPECT_LT(medium, large);
}

TEST(AutoSkip, PicksAShorterWindowAtHigherJerkForTheSameEventRate) {
  // The same peak speed, 4021 counts/s, so the same event rate; the 4 Hz sine has 16 times
  // the jerk (A w^3) at the peak, and the fit window should be 16^(1/3) = 2.5 times shorter
  // (at a quarter of this speed both are at the shortest multiple of 4 the errors want).
  const double slow = median_stride_at_peak_speed(640.0, 1.0);
  const double fast = median_stride_at_peak_speed(160.0, 4.0);
  EXPECT_LE(2.0 * fast, slow) << fast << " " << slow;
}

TEST(AutoSkip, NeverLeavesTheAllowedRange) {
  // Reversals, standstill at the peaks and 1900 counts/s in between, typical errors.
  const sim::EncoderModel model(100, only(3.0, 7.0, 2.0));
  const sim::SineProfile profile(100.0 / model.counts_per_rad(), 3.0, 0.25);
  const auto batches = sim::simulate_batches(profile, model, kTiming, 2000);
  for (std::uint32_t max_skip : {0u, 2u, 5u, 63u}) {
    TimeStampingConfig config;
    config.auto_skip = true;
    config.auto_skip_config.max_skip = max_skip;
    TimeStampingEstimator estimator(Axis{kClockHz, 1.0 / model.counts_per_rad()}, config);
    std::set<std::uint32_t> seen;
    for (const Estimate& e : test::run(estimator, batches)) {
      ASSERT_LE(e.skip, max_skip);
      seen.insert(e.skip);
    }
    EXPECT_EQ(*seen.begin(), 0u) << "max_skip " << max_skip << ": slow near the reversals";
    if (max_skip == 5) {
      EXPECT_GE(*seen.rbegin(), 3u);
    }
    if (max_skip == 63) {
      EXPECT_GE(*seen.rbegin(), 5u);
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
  // bound_to_count_interval): a change here must be a deliberate change of that path. They
  // lock polynomial_fit.hpp's fit (power_sums: false); the power sums are held to it by
  // PowerSumsAgreeWithTheLockedFitWithin1e12 below.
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
    TimeStampingConfig config{g.events, g.order, g.skip};
    config.power_sums = false;
    TimeStampingEstimator estimator(Axis{20e6, 1e-3}, config);
    EXPECT_EQ(digest(estimator, samples), g.digest)
        << "n " << g.events << " m " << g.order << " sigma " << g.skip;
  }
}

TEST(AutoSkip, PowerSumsAgreeWithTheLockedFitWithin1e12) {
  // The power sums (sliding_fit.hpp) round differently from polynomial_fit.hpp: on the golden
  // stream every status, event count and skip is the same, and each estimate is within 1e-12
  // of the largest magnitude of its quantity over the stream (what compare's traces showed:
  // 1.5e-13). The sliding path (n >= 12) is in the same comparison.
  const std::uint32_t configs[][3] = {{5, 2, 0}, {5, 2, 1},  {5, 2, 3},  {5, 2, 7},
                                      {8, 3, 3}, {5, 1, 20}, {16, 2, 0}, {64, 3, 1}};
  std::vector<std::vector<Event>> store;
  const auto samples = golden_stream(store);
  for (const auto& c : configs) {
    TimeStampingConfig with_sums{c[0], c[1], c[2]};
    TimeStampingConfig locked = with_sums;
    locked.power_sums = false;
    TimeStampingEstimator sums(Axis{20e6, 1e-3}, with_sums);
    TimeStampingEstimator reference(Axis{20e6, 1e-3}, locked);
    std::vector<Estimate> got;
    std::vector<Estimate> want;
    std::array<double, 3> largest{1e-300, 1e-300, 1e-300};
    for (const Sample& sample : samples) {
      got.push_back(sums.update(sample));
      want.push_back(reference.update(sample));
      largest[0] = std::max(largest[0], std::fabs(want.back().position));
      largest[1] = std::max(largest[1], std::fabs(want.back().velocity));
      largest[2] = std::max(largest[2], std::fabs(want.back().acceleration));
    }
    std::array<double, 3> worst{};
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].status, want[i].status) << "sample " << i << ", n " << c[0];
      ASSERT_EQ(got[i].events_used, want[i].events_used) << "sample " << i << ", n " << c[0];
      ASSERT_EQ(got[i].skip, want[i].skip) << "sample " << i << ", n " << c[0];
      ASSERT_EQ(got[i].events_rejected, want[i].events_rejected) << "sample " << i;
      worst[0] = std::max(worst[0], std::fabs(got[i].position - want[i].position) / largest[0]);
      worst[1] = std::max(worst[1], std::fabs(got[i].velocity - want[i].velocity) / largest[1]);
      worst[2] =
          std::max(worst[2], std::fabs(got[i].acceleration - want[i].acceleration) / largest[2]);
    }
    for (std::size_t q = 0; q < 3; ++q) {
      EXPECT_LE(worst[q], 1e-12) << "n " << c[0] << " m " << c[1] << " sigma " << c[2]
                                 << ", quantity " << q;
    }
    std::printf("n %u m %u sigma %u: worst %.2g %.2g %.2g\n", c[0], c[1], c[2], worst[0], worst[1],
                worst[2]);
  }
}

}  // namespace
}  // namespace edgestamp
