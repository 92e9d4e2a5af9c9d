// The simulator on real edges: crossings happen exactly at the model's edge positions, the
// count obeys pos(c) <= x < pos(c + 1), and no crossing is lost to a coarse step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "edgestamp/sim/encoder_model.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"
#include "edgestamp/sim/motion_profile.hpp"

namespace edgestamp::sim {
namespace {

static_assert(!std::is_constructible_v<EncoderSimulator, const MotionProfile&, EncoderModel&&,
                                       double, double>,
              "a temporary model would dangle");

// Strongly non-ideal, still strictly ordered: 1.5 + 15 + 10 + 0.5 < 45 °e.
EncoderErrors rough_errors(std::uint64_t seed) {
  return EncoderErrors{3.0, 30.0, 10.0, 20.0, seed};
}

double counts_at(const MotionProfile& profile, const EncoderModel& model, double t_s) {
  return profile.at(t_s).position_rad * model.counts_per_rad();
}

// Count consistent with the invariant, found by brute force around x.
bool invariant_holds(const EncoderModel& model, std::int64_t count, double x_counts) {
  return model.edge_position_counts(count) <= x_counts &&
         x_counts < model.edge_position_counts(count + 1);
}

// Runs the simulator sample by sample and checks every crossing and every sample's count.
// Returns the number of crossings.
std::size_t check_run(const MotionProfile& profile, const EncoderModel& model, double t_end_s,
                      double sample_period_s) {
  EncoderSimulator encoder(profile, model, 0.0, max_step_for(profile, sample_period_s));
  EXPECT_TRUE(invariant_holds(model, encoder.count(), counts_at(profile, model, 0.0)));
  std::int64_t count = encoder.count();
  double last_t = 0.0;
  std::size_t crossings_seen = 0;
  std::vector<Crossing> crossings;
  const auto samples = static_cast<int>(std::ceil(t_end_s / sample_period_s));
  for (int k = 1; k <= samples; ++k) {
    const double t_s = k * sample_period_s;
    crossings.clear();
    encoder.advance(t_s, crossings);
    for (const Crossing& c : crossings) {
      EXPECT_GE(c.t_s, last_t);
      EXPECT_LE(c.t_s, t_s);
      last_t = c.t_s;
      const double x = counts_at(profile, model, c.t_s);
      if (c.count_after == count + 1) {
        EXPECT_NEAR(x, model.edge_position_counts(c.count_after), 1e-9) << "up at " << c.t_s;
      } else if (c.count_after == count - 1) {
        EXPECT_NEAR(x, model.edge_position_counts(count), 1e-9) << "down at " << c.t_s;
      } else {
        ADD_FAILURE() << "count jumped from " << count << " to " << c.count_after;
      }
      count = c.count_after;
    }
    crossings_seen += crossings.size();
    EXPECT_EQ(encoder.count(), count);
    EXPECT_TRUE(invariant_holds(model, count, counts_at(profile, model, t_s)))
        << "sample " << k << " count " << count;
  }
  return crossings_seen;
}

TEST(EncoderSimulator, CrossesExactlyAtTheModelsEdgesForEveryProfile) {
  const EncoderModel model(100, rough_errors(3));
  const double rev_rad = 2.0 * std::acos(-1.0);
  // Several revolutions, so the table wraps, on both sides of zero.
  EXPECT_GT(check_run(SineProfile(1.5 * rev_rad, 2.0, -0.3), model, 1.0, 1e-3), 1000u);
  EXPECT_GT(check_run(ChirpProfile(0.05, 5.0, 100.0, 0.4, 1.0), model, 0.6, 1e-3), 100u);
  EXPECT_GT(check_run(TrapezoidalMoveProfile(3.0, 20.0, 400.0, 0.02, -2.0), model, 1.0, 1e-3),
            800u);
  EXPECT_GT(check_run(ConstantAccelerationProfile(-40.0, 20.0, 0.0), model, 1.0, 1e-3), 400u);
  // A vibration of about a count around an edge: a reversal next to an edge on every period.
  const double edge_rad = model.edge_position_counts(37) / model.counts_per_rad();
  const double count_rad = 1.0 / model.counts_per_rad();
  EXPECT_GT(check_run(VibrationProfile(0.7 * count_rad, 60.0, edge_rad), model, 0.5, 1e-3), 30u);
}

// Edges with x_from < pos(e) <= x_to (rising) or x_to < pos(e) <= x_from (falling).
std::int64_t edges_between(const EncoderModel& model, double x_from, double x_to) {
  const double lo = std::fmin(x_from, x_to);
  const double hi = std::fmax(x_from, x_to);
  std::int64_t n = 0;
  const auto last = static_cast<std::int64_t>(std::ceil(hi)) + 2;
  for (auto e = static_cast<std::int64_t>(std::floor(lo)) - 2; e <= last; ++e) {
    const double pos = model.edge_position_counts(e);
    if (pos > lo && pos <= hi) ++n;
  }
  return n;
}

TEST(EncoderSimulator, ConstantVelocityCrossesEveryEdgePassedOnce) {
  const EncoderModel model(250, rough_errors(8));
  for (double velocity_rad_s : {7.3, -7.3}) {
    const ConstantVelocityProfile profile(velocity_rad_s, 0.123);
    EncoderSimulator encoder(profile, model, 0.0, 1e-3);
    std::vector<Crossing> crossings;
    encoder.advance(2.0, crossings);
    const double x0 = counts_at(profile, model, 0.0);
    const double x1 = counts_at(profile, model, 2.0);
    EXPECT_EQ(static_cast<std::int64_t>(crossings.size()), edges_between(model, x0, x1));
    EXPECT_GT(crossings.size(), 2u * 1000u);  // more than two revolutions
    const std::int64_t step = velocity_rad_s > 0.0 ? 1 : -1;
    for (std::size_t i = 1; i < crossings.size(); ++i) {
      EXPECT_EQ(crossings[i].count_after, crossings[i - 1].count_after + step);
      EXPECT_GT(crossings[i].t_s, crossings[i - 1].t_s);
    }
    EXPECT_TRUE(invariant_holds(model, encoder.count(), x1));
  }
}

TEST(EncoderSimulator, IdealModelReproducesTheCountsPerRadOverload) {
  const EncoderModel model = EncoderModel::ideal(100);
  const SineProfile profile(3.0, 4.0, 0.2);
  const CardTiming timing{20e6, 1e3};
  const auto real = simulate_batches(profile, model, timing, 500);
  const auto ideal = simulate_batches(profile, model.counts_per_rad(), timing, 500);
  ASSERT_EQ(real.size(), ideal.size());
  std::size_t events = 0;
  for (std::size_t k = 0; k < real.size(); ++k) {
    EXPECT_EQ(real[k].sample_count, ideal[k].sample_count);
    ASSERT_EQ(real[k].events.size(), ideal[k].events.size());
    for (std::size_t i = 0; i < real[k].events.size(); ++i) {
      EXPECT_EQ(real[k].events[i].ticks, ideal[k].events[i].ticks);
      EXPECT_EQ(real[k].events[i].count, ideal[k].events[i].count);
    }
    events += real[k].events.size();
  }
  EXPECT_GT(events, 1000u);
}

TEST(EncoderSimulator, RealEdgesShiftTheEventsAndKeepSampleCountsConsistent) {
  const EncoderModel model(100, rough_errors(21));
  const SineProfile profile(3.0, 4.0, 0.2);
  const CardTiming timing{20e6, 1e3};
  const auto real = simulate_batches(profile, model, timing, 500);
  const auto ideal = simulate_batches(profile, model.counts_per_rad(), timing, 500);
  std::size_t shifted = 0;
  for (std::size_t k = 0; k < real.size(); ++k) {
    const double x = real[k].truth.position_rad * model.counts_per_rad();
    EXPECT_TRUE(invariant_holds(model, real[k].sample_count, x)) << "sample " << k;
    for (std::size_t i = 0; i < std::min(real[k].events.size(), ideal[k].events.size()); ++i) {
      if (real[k].events[i].ticks != ideal[k].events[i].ticks) ++shifted;
    }
  }
  EXPECT_GT(shifted, 500u);
}

std::size_t reference_crossings(const MotionProfile& profile, const EncoderModel& model,
                                double t_end_s) {
  EncoderSimulator fine(profile, model, 0.0, 1e-6);
  std::vector<Crossing> crossings;
  fine.advance(t_end_s, crossings);
  return crossings.size();
}

TEST(EncoderSimulator, SimulateBatchesStepsBelowTheShortestPeriod) {
  // A 10 Hz controller would step 12.5 ms, 5 periods of a 400 Hz vibration.
  const EncoderModel model(500, rough_errors(2));
  const double count_rad = 1.0 / model.counts_per_rad();
  const VibrationProfile vibration(2.6 * count_rad, 400.0, 0.01);
  const ChirpProfile chirp(3.0 * count_rad, 1.0, 100.0, 0.8, 0.0);
  const CardTiming timing{20e6, 10.0};
  for (const MotionProfile* profile :
       {static_cast<const MotionProfile*>(&vibration), static_cast<const MotionProfile*>(&chirp)}) {
    const auto batches = simulate_batches(*profile, model, timing, 11);
    std::size_t events = 0;
    for (const Batch& b : batches) events += b.events.size();
    EXPECT_EQ(events, reference_crossings(*profile, model, batches.back().t_s));
    EXPECT_GT(events, 100u);
  }
  EXPECT_DOUBLE_EQ(max_step_for(vibration, 0.1), 1.0 / (16.0 * 400.0));
  EXPECT_DOUBLE_EQ(max_step_for(vibration, 1e-3), 1e-3 / 8.0);
  EXPECT_DOUBLE_EQ(max_step_for(ConstantVelocityProfile(1.0, 0.0), 0.1), 0.1 / 8.0);
}

}  // namespace
}  // namespace edgestamp::sim
