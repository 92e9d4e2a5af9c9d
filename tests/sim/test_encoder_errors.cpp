// The encoder error model: exactness when ideal, the configured magnitudes, the documented
// draw order, and configuration errors that name the key and the value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/sim/encoder_model.hpp"
#include "expect_error.hpp"

namespace edgestamp::sim {
namespace {

constexpr double kDegPerCount = 90.0;

double offset_deg(const EncoderModel& model, std::int64_t edge) {
  return (model.edge_position_counts(edge) - static_cast<double>(edge)) * kDegPerCount;
}

double span_deg(const EncoderModel& model, std::int64_t from_edge, std::int64_t to_edge) {
  return (model.edge_position_counts(to_edge) - model.edge_position_counts(from_edge)) *
         kDegPerCount;
}

using test::expect_error;

TEST(EncoderModel, ZeroErrorsGiveExactlyTheNominalEdges) {
  const EncoderModel model(100, EncoderErrors{0.0, 0.0, 0.0, 0.0, 42});
  const std::int64_t cpr = model.counts_per_rev();
  ASSERT_EQ(cpr, 400);
  std::int64_t mismatches = 0;
  for (std::int64_t e = -3 * cpr; e <= 3 * cpr; ++e) {
    if (model.edge_position_counts(e) != static_cast<double>(e)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  for (double offset : model.edge_offsets_counts()) {
    EXPECT_EQ(offset, 0.0);
    EXPECT_FALSE(std::signbit(offset));
  }
  const EncoderModel ideal = EncoderModel::ideal(100);
  EXPECT_EQ(ideal.edge_offsets_counts(), model.edge_offsets_counts());
  EXPECT_DOUBLE_EQ(ideal.counts_per_rad(), 400.0 / (2.0 * std::numbers::pi));
}

TEST(EncoderModel, CycleErrorStaysWithinItsMagnitudeWithTheUniformRms) {
  const double c = 3.0;
  const EncoderModel model(2000, EncoderErrors{c, 0.0, 0.0, 0.0, 7});
  double max_deviation = 0.0;
  double sum_squares = 0.0;
  for (std::int64_t line = 0; line < model.lines(); ++line) {
    const double deviation = span_deg(model, 4 * line, 4 * (line + 1)) - 360.0;
    EXPECT_LE(std::fabs(deviation), c + 1e-9) << "line " << line;
    max_deviation = std::fmax(max_deviation, std::fabs(deviation));
    sum_squares += deviation * deviation;
    // All four edges of a line move together.
    for (std::int64_t k = 1; k < 4; ++k) {
      EXPECT_NEAR(offset_deg(model, 4 * line + k), offset_deg(model, 4 * line), 1e-9);
    }
  }
  EXPECT_GT(max_deviation, 0.8 * c);
  // The difference of two independent uniforms on [-C/2, C/2] has variance C^2 / 6.
  const double rms = std::sqrt(sum_squares / static_cast<double>(model.lines()));
  EXPECT_NEAR(rms, c / std::sqrt(6.0), 0.1 * c / std::sqrt(6.0));
}

TEST(EncoderModel, PulseWidthErrorHasOneSignPerChannel) {
  const double p = 7.0;
  const EncoderModel model(2000, EncoderErrors{0.0, p, 0.0, 0.0, 3});
  const double width_a = 180.0 + model.pulse_sign_a() * p;
  const double width_b = 180.0 + model.pulse_sign_b() * p;
  for (std::int64_t line = 0; line < model.lines(); ++line) {
    const std::int64_t e = 4 * line;
    EXPECT_NEAR(span_deg(model, e, e + 2), width_a, 1e-9) << "A, line " << line;
    EXPECT_NEAR(span_deg(model, e + 1, e + 3), width_b, 1e-9) << "B, line " << line;
    EXPECT_NEAR(span_deg(model, e, e + 4), 360.0, 1e-9) << "cycle, line " << line;
  }
  // Over seeds, both signs occur on both channels.
  int positive_a = 0;
  int positive_b = 0;
  for (std::uint64_t seed = 1; seed <= 32; ++seed) {
    const EncoderModel m(1, EncoderErrors{0.0, p, 0.0, 0.0, seed});
    positive_a += m.pulse_sign_a() > 0 ? 1 : 0;
    positive_b += m.pulse_sign_b() > 0 ? 1 : 0;
  }
  EXPECT_GT(positive_a, 0);
  EXPECT_LT(positive_a, 32);
  EXPECT_GT(positive_b, 0);
  EXPECT_LT(positive_b, 32);
}

TEST(EncoderModel, PhaseErrorShiftsChannelBOnly) {
  const double phi = 2.0;
  const EncoderModel model(2000, EncoderErrors{0.0, 0.0, phi, 0.0, 11});
  const double expected = 90.0 + model.phase_sign() * phi;
  for (std::int64_t line = 0; line < model.lines(); ++line) {
    const std::int64_t e = 4 * line;
    EXPECT_NEAR(span_deg(model, e, e + 1), expected, 1e-9) << "rising, line " << line;
    EXPECT_NEAR(span_deg(model, e + 2, e + 3), expected, 1e-9) << "falling, line " << line;
    EXPECT_EQ(offset_deg(model, e), 0.0);
    EXPECT_EQ(offset_deg(model, e + 2), 0.0);
  }
}

TEST(EncoderModel, EccentricityIsOncePerRevolution) {
  const double e_arcmin = 10.0;
  const EncoderModel model(2000, EncoderErrors{0.0, 0.0, 0.0, e_arcmin, 5});
  const std::vector<double>& offsets = model.edge_offsets_counts();
  const double amplitude_counts =
      e_arcmin * static_cast<double>(model.counts_per_rev()) / (360.0 * 60.0);
  double max_abs = 0.0;
  int sign_changes = 0;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    max_abs = std::fmax(max_abs, std::fabs(offsets[i]));
    const double next = offsets[(i + 1) % offsets.size()];
    if ((offsets[i] < 0.0) != (next < 0.0)) ++sign_changes;
  }
  EXPECT_NEAR(max_abs, amplitude_counts, 0.01 * amplitude_counts);
  EXPECT_EQ(sign_changes, 2);
}

TEST(EncoderModel, TableRepeatsEveryRevolutionAlsoForNegativeEdges) {
  const EncoderModel model(50, EncoderErrors{3.0, 7.0, 2.0, 20.0, 9});
  const std::int64_t cpr = model.counts_per_rev();
  for (std::int64_t e = -3 * cpr; e < 3 * cpr; ++e) {
    const std::int64_t index = ((e % cpr) + cpr) % cpr;
    EXPECT_EQ(model.edge_position_counts(e),
              static_cast<double>(e) + model.edge_offsets_counts()[static_cast<std::size_t>(index)])
        << "edge " << e;
    EXPECT_LT(model.edge_position_counts(e), model.edge_position_counts(e + 1)) << "edge " << e;
  }
}

TEST(EncoderModel, FollowsTheDocumentedDrawOrder) {
  const EncoderErrors errors{3.0, 7.0, 2.0, 0.0, 1234};
  const EncoderModel model(3, errors);
  std::mt19937_64 generator(errors.seed);
  const auto sign = [&] { return (generator() >> 63) != 0 ? 1 : -1; };
  const auto unit = [&] { return static_cast<double>(generator() >> 11) * 0x1.0p-53; };
  EXPECT_EQ(model.pulse_sign_a(), sign());
  EXPECT_EQ(model.pulse_sign_b(), sign());
  EXPECT_EQ(model.phase_sign(), sign());
  EXPECT_EQ(model.eccentricity_phase_rad(), 2.0 * std::numbers::pi * unit());
  for (std::int64_t line = 0; line < 3; ++line) {
    const double eps_deg = errors.cycle_deg * (unit() - 0.5);
    const double a_rising_deg = eps_deg - model.pulse_sign_a() * errors.pulse_width_deg / 2.0;
    EXPECT_NEAR(offset_deg(model, 4 * line), a_rising_deg, 1e-12) << "line " << line;
  }
}

TEST(EncoderModel, SameSeedSameTableOtherSeedOtherTable) {
  const EncoderErrors errors{3.0, 7.0, 2.0, 10.0, 77};
  EncoderErrors other = errors;
  other.seed = 78;
  EXPECT_EQ(EncoderModel(500, errors).edge_offsets_counts(),
            EncoderModel(500, errors).edge_offsets_counts());
  EXPECT_NE(EncoderModel(500, errors).edge_offsets_counts(),
            EncoderModel(500, other).edge_offsets_counts());
}

TEST(EncoderModel, DrawsDoNotDependOnTheMagnitudes) {
  const EncoderModel small(400, EncoderErrors{3.0, 0.0, 0.0, 0.0, 5});
  const EncoderModel large(400, EncoderErrors{6.0, 0.0, 0.0, 0.0, 5});
  const EncoderModel all(400, EncoderErrors{3.0, 7.0, 2.0, 10.0, 5});
  for (std::size_t i = 0; i < small.edge_offsets_counts().size(); ++i) {
    // Scaling by two is exact in binary floating point, so the drawn eps_l are identical.
    EXPECT_EQ(large.edge_offsets_counts()[i], 2.0 * small.edge_offsets_counts()[i]);
  }
  EXPECT_EQ(all.pulse_sign_a(), small.pulse_sign_a());
  EXPECT_EQ(all.pulse_sign_b(), small.pulse_sign_b());
  EXPECT_EQ(all.phase_sign(), small.phase_sign());
  EXPECT_EQ(all.eccentricity_phase_rad(), small.eccentricity_phase_rad());
}

TEST(EncoderModel, ErrorsJustBelowTheBoundKeepEdgesStrictlyOrdered) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const EncoderModel model(200, EncoderErrors{30.0, 30.0, 14.0, 20.0, seed});
    for (std::int64_t e = -model.counts_per_rev(); e < model.counts_per_rev(); ++e) {
      ASSERT_LT(model.edge_position_counts(e), model.edge_position_counts(e + 1))
          << "seed " << seed << " edge " << e;
    }
  }
}

TEST(EncoderModel, RejectsOutOfRangeValuesNamingKeyAndValue) {
  const EncoderErrors ok;
  expect_error([&] { EncoderModel(0, ok); }, {"lines", "0", "[1, 10000000]"});
  expect_error([&] { EncoderModel(-5, ok); }, {"lines", "-5"});
  expect_error([&] { EncoderModel(10'000'001, ok); }, {"lines", "10000001"});
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  expect_error(
      [&] {
        EncoderModel(10, EncoderErrors{-1.0, 7.0, 2.0, 0.0, 1});
      },
      {"cycle_deg", "-1", ">= 0"});
  expect_error(
      [&] {
        EncoderModel(10, EncoderErrors{3.0, nan, 2.0, 0.0, 1});
      },
      {"pulse_width_deg", "nan"});
  expect_error(
      [&] {
        EncoderModel(10, EncoderErrors{3.0, 7.0, inf, 0.0, 1});
      },
      {"phase_deg", "inf"});
  expect_error(
      [&] {
        EncoderModel(10, EncoderErrors{3.0, 7.0, 2.0, -0.5, 1});
      },
      {"eccentricity_arcmin", "-0.5"});
  expect_error(
      [&] {
        EncoderModel(10, EncoderErrors{30.0, 40.0, 10.0, 0.0, 1});
      },
      {"edges would cross", "45", "cycle_deg = 30", "pulse_width_deg = 40"});
  EXPECT_NO_THROW(EncoderModel(1, ok));
}

}  // namespace
}  // namespace edgestamp::sim
