// The error types added for encoders nobody tuned for (issue 17): a random width per slit, a
// twice-per-revolution term, and capture-clock jitter. Each leaves every earlier disc and
// card bit for bit as it was when it is off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "edgestamp/sim/motion_profile.hpp"
#include "edgestamp/sim/simulated_card.hpp"
#include "expect_error.hpp"

namespace edgestamp::sim {
namespace {

constexpr double kDegPerCount = 90.0;

TEST(WiderErrors, NewTermsOffLeaveTheDiscBitForBit) {
  // The new terms left at their defaults (off) against them given as zero: the same table.
  EncoderErrors defaults;
  defaults.cycle_deg = 3.0;
  defaults.pulse_width_deg = 7.0;
  defaults.phase_deg = 2.0;
  defaults.eccentricity_arcmin = 10.0;
  defaults.seed = 4;
  const EncoderModel before(500, defaults);
  const EncoderModel now(500, EncoderErrors{3.0, 7.0, 2.0, 10.0, 4, 0.0, 0.0});
  EXPECT_EQ(before.edge_offsets_counts(), now.edge_offsets_counts());
  // With a slit width, the earlier draws (signs, phase, line offsets) are unchanged: the
  // rising edges of every line sit exactly where they did.
  EncoderErrors with_width{3.0, 7.0, 2.0, 10.0, 4, 0.0, 5.0};
  const EncoderModel wide(500, with_width);
  EXPECT_EQ(wide.pulse_sign_a(), before.pulse_sign_a());
  EXPECT_EQ(wide.eccentricity_phase_rad(), before.eccentricity_phase_rad());
  for (std::int64_t line = 0; line < 500; ++line) {
    for (std::int64_t k : {0, 1}) {
      const std::int64_t e = 4 * line + k;
      EXPECT_EQ(wide.edge_position_counts(e), before.edge_position_counts(e)) << e;
    }
  }
}

TEST(WiderErrors, SlitWidthMovesBothFallingEdgesOfALineTogetherWithinItsMagnitude) {
  const double w = 6.0;
  const EncoderModel base(2000, EncoderErrors{0.0, 0.0, 0.0, 0.0, 8, 0.0, 0.0});
  const EncoderModel model(2000, EncoderErrors{0.0, 0.0, 0.0, 0.0, 8, 0.0, w});
  double sum_squares = 0.0;
  double largest = 0.0;
  for (std::int64_t line = 0; line < model.lines(); ++line) {
    const std::int64_t e = 4 * line;
    EXPECT_EQ(model.edge_position_counts(e), base.edge_position_counts(e));          // A rising
    EXPECT_EQ(model.edge_position_counts(e + 1), base.edge_position_counts(e + 1));  // B rising
    const double a_fall_deg =
        (model.edge_position_counts(e + 2) - static_cast<double>(e + 2)) * kDegPerCount;
    const double b_fall_deg =
        (model.edge_position_counts(e + 3) - static_cast<double>(e + 3)) * kDegPerCount;
    EXPECT_NEAR(a_fall_deg, b_fall_deg, 1e-9) << "one slit, read by both channels";
    EXPECT_LE(std::fabs(a_fall_deg), w / 2.0 + 1e-9);
    sum_squares += a_fall_deg * a_fall_deg;
    largest = std::max(largest, std::fabs(a_fall_deg));
  }
  // Uniform in [-W/2, W/2): RMS W / sqrt(12), and it reaches near its bound.
  const double rms = std::sqrt(sum_squares / static_cast<double>(model.lines()));
  EXPECT_NEAR(rms, w / std::sqrt(12.0), 0.05 * w / std::sqrt(12.0));
  EXPECT_GT(largest, 0.45 * w);
}

TEST(WiderErrors, TheSecondEccentricityTermRepeatsTwicePerRevolution) {
  const double e2_arcmin = 8.0;
  const EncoderModel model(1000, EncoderErrors{0.0, 0.0, 0.0, 0.0, 3, e2_arcmin, 0.0});
  const std::vector<double>& offsets = model.edge_offsets_counts();
  const std::size_t half = offsets.size() / 2;
  int sign_changes = 0;
  double largest = 0.0;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    EXPECT_NEAR(offsets[i], offsets[(i + half) % offsets.size()], 1e-12) << i;
    if ((offsets[i] < 0.0) != (offsets[(i + 1) % offsets.size()] < 0.0)) ++sign_changes;
    largest = std::max(largest, std::fabs(offsets[i]));
  }
  EXPECT_EQ(sign_changes, 4);
  const double amplitude_counts =
      e2_arcmin * static_cast<double>(model.counts_per_rev()) / (360.0 * 60.0);
  EXPECT_NEAR(largest, amplitude_counts, 0.01 * amplitude_counts);
}

TEST(WiderErrors, OutOfRangeOrEdgeCrossingMagnitudesNameTheKey) {
  test::expect_error(
      [] {
        EncoderModel(100, EncoderErrors{0, 0, 0, 0, 1, 0.0, -1.0});
      },
      {"encoder: slit_width_deg = -1 is out of range (must be finite and >= 0)"});
  test::expect_error(
      [] {
        EncoderModel(100, EncoderErrors{0, 0, 0, 0, 1, NAN, 0.0});
      },
      {"encoder: eccentricity2_arcmin = nan is out of range"});
  test::expect_error(
      [] {
        EncoderModel(100, EncoderErrors{0, 0, 0, 0, 1, 0.0, 90.0});
      },
      {"edges would cross", "slit_width_deg = 90"});
}

std::vector<RawBatch> run_card(double jitter_ns, std::size_t samples = 4000) {
  SimulatedCardSettings s;
  s.lines = 500;
  s.rate_hz = 4000.0;
  s.clock_hz = 20e6;
  s.duration_s = static_cast<double>(samples) / s.rate_hz;
  s.clock_jitter_ns = jitter_ns;
  s.widths = {64, 64};
  SimulatedCard card(s, std::make_shared<SineProfile>(std::numbers::pi, 1.0, 0.0));
  std::vector<RawBatch> batches;
  for (RawBatch b; card.next(b);) batches.push_back(b);
  return batches;
}

TEST(WiderErrors, ClockJitterHasItsRmsKeepsOrderAndEverySampleItsOwnEvents) {
  const std::vector<RawBatch> exact = run_card(0.0);
  const std::vector<RawBatch> jittered = run_card(500.0);
  ASSERT_EQ(exact.size(), jittered.size());
  const std::int64_t ticks_per_sample = 5000;
  double sum_squares = 0.0;
  std::size_t events = 0;
  std::int64_t previous = -1;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    ASSERT_EQ(exact[k].events.size(), jittered[k].events.size()) << "sample " << k;
    EXPECT_EQ(exact[k].sample_count_raw, jittered[k].sample_count_raw);
    const auto sample_ticks = static_cast<std::int64_t>(jittered[k].sample_ticks_raw);
    for (std::size_t i = 0; i < exact[k].events.size(); ++i) {
      const auto t = static_cast<std::int64_t>(jittered[k].events[i].ticks);
      EXPECT_EQ(jittered[k].events[i].count, exact[k].events[i].count);
      EXPECT_GE(t, previous) << "in order";
      EXPECT_GT(t, sample_ticks - ticks_per_sample) << "after the previous sample";
      EXPECT_LE(t, sample_ticks);
      // 3 RMS = 1.5 us = 30 ticks, plus the latch's rounding.
      const auto d = static_cast<double>(t - static_cast<std::int64_t>(exact[k].events[i].ticks));
      EXPECT_LE(std::fabs(d), 31.0);
      sum_squares += d * d;
      ++events;
      previous = t;
    }
  }
  ASSERT_GT(events, 3000u);  // two revolutions of 2000 counts in the second
  // 500 ns = 10 ticks RMS (the clamps and the truncation at 3 RMS take a little off).
  EXPECT_NEAR(std::sqrt(sum_squares / static_cast<double>(events)), 10.0, 1.0);
  // The same seed, the same stream.
  const std::vector<RawBatch> again = run_card(500.0);
  for (std::size_t k = 0; k < again.size(); ++k) {
    for (std::size_t i = 0; i < again[k].events.size(); ++i) {
      ASSERT_EQ(again[k].events[i].ticks, jittered[k].events[i].ticks);
    }
  }
}

TEST(WiderErrors, ClockJitterOutOfRangeIsRefusedNamingTheKey) {
  test::expect_error([] { run_card(-1.0, 10); }, {"card.clock_jitter_ns = -1"});
  test::expect_error([] { run_card(2e6, 10); }, {"must be in [0, 1e6] (ns RMS)"});
}

}  // namespace
}  // namespace edgestamp::sim
