// Online edge calibration: it recovers the simulator's injected HEDS-type edge errors, at the
// datasheet's typical values and maxima and from slow motion, corrects edges not crossed yet
// by their type's mean, leaves an ideal encoder alone, makes σ = 0 as good as skipping,
// survives a file round trip, and refuses a file that is not for this axis.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/sim/encoder_simulator.hpp"
#include "parameters.hpp"
#include "strategy_registry.hpp"
#include "time_stamping.hpp"
#include "trajectory_events.hpp"

namespace edgestamp {
namespace {

constexpr std::int64_t kLines = 100;
constexpr std::int64_t kCounts = 4 * kLines;
const sim::CardTiming kTiming{20e6, 1e3};
const Axis kAxis{20e6, 2.0 * M_PI / kCounts};  // counts_per_rev derived: 400

// Two revolutions per second (800 events/s) for `seconds`: every edge is crossed twice a
// second, always as the middle of a run of consecutive events.
std::vector<sim::Batch> turning(const sim::EncoderModel& model, double seconds) {
  const sim::ConstantVelocityProfile profile(4.0 * M_PI, 0.001);
  return sim::simulate_batches(profile, model, kTiming, static_cast<std::size_t>(seconds * 1e3));
}

std::unique_ptr<TimeStampingEstimator> make(std::vector<edgestamp_param> params) {
  params.push_back({"calibrate", "true"});
  auto estimator = create_strategy("time_stamping", kAxis, params.data(), params.size());
  return std::unique_ptr<TimeStampingEstimator>(
      dynamic_cast<TimeStampingEstimator*>(estimator.release()));
}

// The learned and the true table, both without their mean (a constant is unobservable).
struct TableError {
  double rms_true = 0.0;
  double rms_error = 0.0;
  double max_error = 0.0;
  double max_type_error = 0.0;   // of the mean over the lines of each of the 4 edge types
  double rms_within_line = 0.0;  // error minus its mean over the line's 4 edges
};

TableError compare(const EdgeCalibration& learned, const std::vector<double>& truth) {
  double true_mean = 0.0;
  for (double t : truth) true_mean += t / kCounts;
  TableError r;
  double type_error[4] = {0.0, 0.0, 0.0, 0.0};
  std::vector<double> errors;
  for (std::int64_t e = 0; e < kCounts; ++e) {
    const double t = truth[static_cast<std::size_t>(e)] - true_mean;
    const double error = learned.offset_counts(e) - t;
    r.rms_true += t * t / kCounts;
    r.rms_error += error * error / kCounts;
    r.max_error = std::fmax(r.max_error, std::fabs(error));
    type_error[e % 4] += error / kLines;
    errors.push_back(error);
  }
  for (std::size_t line = 0; line < kLines; ++line) {
    double mean = 0.0;
    for (std::size_t k = 0; k < 4; ++k) mean += errors[4 * line + k] / 4.0;
    for (std::size_t k = 0; k < 4; ++k) {
      const double d = errors[4 * line + k] - mean;
      r.rms_within_line += d * d / kCounts;
    }
  }
  r.rms_within_line = std::sqrt(r.rms_within_line);
  r.rms_true = std::sqrt(r.rms_true);
  r.rms_error = std::sqrt(r.rms_error);
  for (double t : type_error) r.max_type_error = std::fmax(r.max_type_error, std::fabs(t));
  return r;
}

double rms_velocity_error(const std::vector<Estimate>& estimates,
                          const std::vector<sim::Batch>& batches, std::size_t from) {
  double sum = 0.0;
  for (std::size_t k = from; k < batches.size(); ++k) {
    const double e = estimates[k].velocity - batches[k].truth.velocity_rad_s;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(batches.size() - from));
}

// What a learned table must meet: the true table's RMS above `rms_true`, the errors below
// the others (those marked as fractions of the true table's RMS).
struct TableBounds {
  double rms_true;
  double rms_within_line;  // fraction of rms_true
  double max_type_error;
  double rms_error;  // fraction of rms_true
  double max_error;
};

// Learns the table with the default settings from 6 s of turning on `model`, by when every
// edge has been calibrated, and checks it against the simulator's.
void expect_learned(const sim::EncoderModel& model, const TableBounds& bounds) {
  auto estimator = make({});
  test::run(*estimator, turning(model, 6.0));
  const EdgeCalibration& table = *estimator->calibration();
  EXPECT_EQ(table.calibrated_edges(), static_cast<std::size_t>(kCounts));
  const TableError r = compare(table, model.edge_offsets_counts());
  ASSERT_GT(r.rms_true, bounds.rms_true);
  EXPECT_LT(r.rms_within_line, bounds.rms_within_line * r.rms_true) << r.rms_within_line;
  EXPECT_LT(r.max_type_error, bounds.max_type_error);
  EXPECT_LT(r.rms_error, bounds.rms_error * r.rms_true) << r.rms_error;
  EXPECT_LT(r.max_error, bounds.max_error);
}

TEST(Calibration, RecoversTheSimulatorsEdgeErrors) {
  // Datasheet-typical errors: cycle 3 °e, pulse width 7 °e, phase 2 °e (0.04 counts RMS).
  // Duty-cycle and phase errors, which differ among the four edges of a line, to 5 %
  // (measured: 0.0011 counts RMS of 0.040). The line-spacing error only in part: its
  // components that are smooth over the 33 events of a learning fit look like motion to any
  // method without a reference (measured: 0.0066 counts RMS, 0.016 max).
  expect_learned(sim::EncoderModel(kLines, sim::EncoderErrors{}), {.rms_true = 0.03,
                                                                   .rms_within_line = 0.05,
                                                                   .max_type_error = 0.001,
                                                                   .rms_error = 0.2,
                                                                   .max_error = 0.02});
}

TEST(Calibration, RecoversTheDatasheetMaximumErrors) {
  // Cycle 5.5, pulse width 30, phase 15 degrees e: 0.2 counts RMS, up to 0.33 per edge. The
  // fit's residual is far above a smooth-motion gate of a few hundredths without the
  // per-type constants, which take up the duty-cycle and phase part. Duty-cycle and phase
  // to 2 % (measured: 0.0018 counts RMS of 0.19, type means 0.0007). What is left is the
  // smooth part of the line-spacing error, +-0.031 counts at C = 5.5 (measured: 0.012 counts
  // RMS, 0.030 max).
  expect_learned(sim::EncoderModel(kLines, sim::EncoderErrors{5.5, 30.0, 15.0, 0.0, 1}),
                 {.rms_true = 0.15,
                  .rms_within_line = 0.02,
                  .max_type_error = 0.002,
                  .rms_error = 0.1,
                  .max_error = 0.04});
}

TEST(Calibration, AnEdgeNotYetLearnedGetsItsTypesMean) {
  // 0.1 s at 2 rev/s crosses 80 of the 400 edges (about 48 learned, as the middle of 33);
  // the others are corrected by the mean of the learned edges of the same type, which
  // carries the duty-cycle and phase errors (the same on every line) to the whole
  // revolution at once.
  const sim::EncoderModel model(kLines, sim::EncoderErrors{5.5, 30.0, 15.0, 0.0, 1});
  auto estimator = make({});
  test::run(*estimator, turning(model, 0.1));
  const EdgeCalibration& table = *estimator->calibration();
  const std::vector<double>& truth = model.edge_offsets_counts();
  double true_mean = 0.0;
  for (double t : truth) true_mean += t / kCounts;
  double largest = 0.0;
  double square_sum = 0.0;
  double true_square_sum = 0.0;
  for (std::int64_t e = 200; e < kCounts; ++e) {
    const double t = truth[static_cast<std::size_t>(e)] - true_mean;
    largest = std::fmax(largest, std::fabs(table.offset_counts(e) - t));
    square_sum += (table.offset_counts(e) - t) * (table.offset_counts(e) - t);
    true_square_sum += t * t;
  }
  // Off by what the type mean does not hold, the line-spacing error (+-0.031 counts), and by
  // the error of a mean over ~12 first passes per type (measured: 0.043 max, 0.021 RMS of
  // 0.19).
  EXPECT_LT(largest, 0.06);
  EXPECT_LT(square_sum, 0.02 * true_square_sum);
}

TEST(Calibration, LearnsFromASlowSine) {
  // pi at 0.25 Hz: 33 events take up to 0.5 s near the ends of the stroke, where the speed
  // goes through zero; the fit's smooth-motion assumption holds there too.
  const sim::EncoderModel model(kLines, sim::EncoderErrors{});
  const sim::SineProfile profile(M_PI, 0.25, 0.0);
  const auto batches = sim::simulate_batches(profile, model, kTiming, 12000);
  auto calibrated = make({{"skip", "0"}});
  TimeStampingEstimator plain0(kAxis, TimeStampingConfig{5, 2, 0});
  const auto with_calibration = test::run(*calibrated, batches);
  const TableError r = compare(*calibrated->calibration(), model.edge_offsets_counts());
  const double rms_calibrated = rms_velocity_error(with_calibration, batches, 4000);
  const double rms0 = rms_velocity_error(test::run(plain0, batches), batches, 4000);
  // Three periods cross every edge 6 times; as well learned as at 2 rev/s (measured:
  // within-line 0.0011 counts RMS, whole table 0.0067 RMS, 0.016 max; velocity error 0.042
  // against 0.30 rad/s uncalibrated).
  EXPECT_LT(r.rms_within_line, 0.05 * r.rms_true) << r.rms_within_line;
  EXPECT_LT(r.rms_error, 0.2 * r.rms_true) << r.rms_error;
  EXPECT_LT(r.max_error, 0.02);
  EXPECT_LT(rms_calibrated, 0.2 * rms0) << rms_calibrated << " vs " << rms0;
}

TEST(Calibration, LearnsNothingFromADitherOverAFewEdges) {
  // A position loop holding still: 2 counts at 5 Hz crosses 4 edges, one of each type. One
  // constant per type then fits any motion with no residual, and before learning windows
  // had to span 8 edges the table "learned" +-0.5 counts here, which is the motion, not the
  // encoder (an ideal one).
  const sim::EncoderModel model = sim::EncoderModel::ideal(kLines);
  const sim::SineProfile profile(2.0 * 2.0 * M_PI / kCounts, 5.0, 0.0);
  auto estimator = make({});
  test::run(*estimator, sim::simulate_batches(profile, model, kTiming, 4000));
  const EdgeCalibration& table = *estimator->calibration();
  EXPECT_FALSE(table.learned_since_restore());
  for (std::int64_t e = -4; e <= 4; ++e) EXPECT_EQ(table.offset_counts(e), 0.0) << "edge " << e;
}

TEST(Calibration, LeavesAnIdealEncoderUncorrected) {
  const sim::EncoderModel model = sim::EncoderModel::ideal(kLines);
  auto estimator = make({});
  test::run(*estimator, turning(model, 6.0));
  const EdgeCalibration& table = *estimator->calibration();
  EXPECT_EQ(table.calibrated_edges(), static_cast<std::size_t>(kCounts));
  double largest = 0.0;
  for (std::int64_t e = 0; e < kCounts; ++e) {
    largest = std::fmax(largest, std::fabs(table.offset_counts(e)));
  }
  EXPECT_LT(largest, 1e-3);  // the 50 ns latch is 4e-5 counts at this speed
}

TEST(Calibration, SkipZeroCalibratedBeatsSkipThreeUncalibrated) {
  const sim::EncoderModel model(kLines, sim::EncoderErrors{});
  const sim::SineProfile profile(M_PI / 2.0, 1.0, 0.0);  // the paper's experiment
  const auto batches = sim::simulate_batches(profile, model, kTiming, 10000);
  auto calibrated = make({{"skip", "0"}});
  TimeStampingEstimator plain0(kAxis, TimeStampingConfig{5, 2, 0});
  TimeStampingEstimator plain3(kAxis, TimeStampingConfig{5, 2, 3});
  const auto with_calibration = test::run(*calibrated, batches);
  const std::size_t after = 5000;  // 5 s: 10 passes over every edge of the stroke
  const double rms_calibrated = rms_velocity_error(with_calibration, batches, after);
  const double rms0 = rms_velocity_error(test::run(plain0, batches), batches, after);
  const double rms3 = rms_velocity_error(test::run(plain3, batches), batches, after);
  EXPECT_LT(rms_calibrated, 0.3 * rms0);
  EXPECT_LT(rms_calibrated, rms3);
  std::size_t flagged = 0;
  for (std::size_t k = 0; k < batches.size(); ++k) {
    const bool bit = (with_calibration[k].status & status::kCalibrated) != 0;
    if (k < 2000) {
      EXPECT_FALSE(bit) << "sample " << k << ": 8 updates per edge take 4 s";
    }
    if (k >= after && bit) ++flagged;
  }
  EXPECT_GT(flagged, 9 * (batches.size() - after) / 10);
}

TEST(Calibration, LearnedStateRoundTripsAndNothingLearnedIsNothingToSave) {
  const sim::EncoderModel model(kLines, sim::EncoderErrors{});
  const auto batches = turning(model, 6.0);
  std::vector<double> learned(kCounts);
  std::string state;
  {
    auto first = make({});
    EXPECT_EQ(first->learned_state(), "") << "nothing learned yet: nothing to save";
    const auto estimates = test::run(*first, batches);
    EXPECT_FALSE(estimates[100].status & status::kCalibrated);
    for (std::int64_t e = 0; e < kCounts; ++e) {
      learned[static_cast<std::size_t>(e)] = first->calibration()->offset_counts(e);
    }
    state = first->learned_state();
  }
  ASSERT_EQ(state.rfind("edgestamp-edge-calibration 1\ncounts_per_rev 400\n", 0), 0u)
      << state.substr(0, 80);
  auto second = make({});
  EXPECT_EQ(second->restore_state(state), "");
  for (std::int64_t e = 0; e < kCounts; ++e) {
    EXPECT_NEAR(second->calibration()->offset_counts(e), learned[static_cast<std::size_t>(e)],
                1e-15);
  }
  EXPECT_EQ(second->calibration()->calibrated_edges(), static_cast<std::size_t>(kCounts));
  EXPECT_EQ(second->learned_state(), "") << "restored, nothing new: nothing to save";
  const auto estimates = test::run(*second, batches);
  EXPECT_TRUE(estimates[100].status & status::kCalibrated) << "calibrated from the start";
  EXPECT_NE(second->learned_state(), "") << "learned more: worth saving";
}

std::string creation_error(const std::vector<edgestamp_param>& params, const Axis& axis = kAxis) {
  try {
    create_strategy("time_stamping", axis, params.data(), params.size());
    return "";
  } catch (const ParameterError& e) {
    return e.what();
  }
}

TEST(Calibration, ABadOrMismatchedStateIsRefusedNamingTheLineAndChangesNothing) {
  std::string table = "edgestamp-edge-calibration 1\ncounts_per_rev 400\n";
  std::string half;
  for (int e = 0; e < 400; ++e) {
    table += std::to_string(e) + " 0.01 0.009 64\n";
    if (e == 199) half = table;
  }
  struct Case {
    std::string name, text, reason;
  };
  const std::vector<Case> cases = {
      {"good", table, ""},
      {"other", "a,b,c\n", "line 1: not an edge calibration file"},
      {"wrong_axis", "edgestamp-edge-calibration 1\ncounts_per_rev 404\n", "this axis has 400"},
      {"short", half, "ends after 200 of 400 edges"},
      {"bad_value", "edgestamp-edge-calibration 1\ncounts_per_rev 400\n0 x 0 1\n", "line 3"},
      {"too_far", "edgestamp-edge-calibration 1\ncounts_per_rev 400\n0 1.5 0 1\n", "|x| < 1"},
  };
  for (const Case& c : cases) {
    auto estimator = make({});
    const std::string message = estimator->restore_state(c.text);
    if (c.reason.empty()) {
      EXPECT_EQ(message, "") << c.name;
      EXPECT_EQ(estimator->calibration()->calibrated_edges(), 400u) << c.name;
      continue;
    }
    EXPECT_NE(message.find(c.reason), std::string::npos) << c.name << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(estimator->calibration()->calibrated_edges(), 0u) << c.name << ": unchanged";
  }
  // Without calibrate there is no table to restore.
  const std::vector<edgestamp_param> plain{{"skip", "0"}};
  auto uncalibrated = create_strategy("time_stamping", kAxis, plain.data(), plain.size());
  EXPECT_NE(uncalibrated->restore_state(table).find("keeps no learned state"), std::string::npos);
  EXPECT_EQ(uncalibrated->restore_state(""), "");
}

TEST(Calibration, LearnsFromAtMostTheConfiguredEventsPerUpdate) {
  // A full FIFO every sample (60 events per update): the cap, not the events, sets how fast
  // the table fills. An edge counts as calibrated after kMinUpdates learnings, so after U
  // updates at most U * cap / kMinUpdates edges can be.
  const sim::ConstantVelocityProfile profile(60000.0 * 2.0 * M_PI / kCounts, 0.001);
  const auto batches =
      sim::simulate_batches(profile, sim::EncoderModel(kLines, sim::EncoderErrors{}), kTiming, 200);
  const auto calibrated_after = [&](const char* learns) {
    auto estimator = make({{"calibration_learns_per_update", learns}});
    test::run(*estimator, batches);
    return estimator->calibration()->calibrated_edges();
  };
  const std::size_t one = calibrated_after("1");
  const std::size_t sixteen = calibrated_after("16");
  EXPECT_LE(one, 200u / EdgeCalibration::kMinUpdates);
  EXPECT_GT(sixteen, 8 * one);  // 16 times the learnings: the cap, not the motion, limits
}

TEST(Calibration, ACalibratedEdgeIsRelearnedAtMostOncePerUpdate) {
  // A full FIFO every sample: while the table is learned every update spends its budget of 4
  // learnings; once every edge is calibrated, keeping the table up to date takes at most
  // EdgeCalibration::kTrackingLearnsPerUpdate a sample. Before that budget, the 4 learnings
  // went to the first 4 events of every sample, and 60 events a sample on 400 edges brought
  // only 20 distinct first events round: 80 edges were ever calibrated, now all 400.
  const sim::ConstantVelocityProfile profile(60000.0 * 2.0 * M_PI / kCounts, 0.001);
  const auto batches = sim::simulate_batches(
      profile, sim::EncoderModel(kLines, sim::EncoderErrors{}), kTiming, 2000);
  auto estimator = make({});
  const EdgeCalibration& table = *estimator->calibration();
  std::size_t k = 0;
  for (; k < 100; ++k) estimator->update(batches[k].view());
  EXPECT_GE(table.learnings(), 3u * 100u);  // nearly 4 a sample (a few fits are refused)
  while (k < batches.size() && table.calibrated_edges() < static_cast<std::size_t>(kCounts)) {
    estimator->update(batches[k++].view());
  }
  ASSERT_EQ(table.calibrated_edges(), static_cast<std::size_t>(kCounts)) << "after " << k;
  ASSERT_LE(k + 500, batches.size());
  const std::uint64_t before = table.learnings();
  for (std::size_t end = k + 500; k < end; ++k) estimator->update(batches[k].view());
  EXPECT_LE(table.learnings() - before, 500u * EdgeCalibration::kTrackingLearnsPerUpdate);
  EXPECT_GE(table.learnings() - before, 400u);  // and it does keep learning
}

TEST(Calibration, ParametersAreCheckedAtCreation) {
  // 2 pi / rad_per_count = 6.28...: no whole number of counts per revolution to derive.
  EXPECT_NE(creation_error({{"calibrate", "true"}}, Axis{20e6, 1.0}).find("'counts_per_rev'"),
            std::string::npos);
  EXPECT_EQ(creation_error({{"calibrate", "true"}, {"counts_per_rev", "400"}}, Axis{20e6, 1.0}),
            "");
  EXPECT_NE(creation_error({{"counts_per_rev", "400"}}).find("need 'calibrate' = true"),
            std::string::npos);
  EXPECT_NE(creation_error({{"calibrate", "true"}, {"calibration_events", "32"}}).find("odd"),
            std::string::npos);
  // The fit has 8 terms (order 4 and 3 type constants): 13 events leave 4 degrees of freedom.
  const std::string too_few = creation_error({{"calibrate", "true"}, {"calibration_events", "11"}});
  EXPECT_NE(too_few.find("calibration_events"), std::string::npos) << too_few;
  EXPECT_EQ(creation_error({{"calibrate", "true"}, {"calibration_events", "13"}}), "");
  // The table's file is the host's to keep (ABI 2): the plugin does no file I/O.
  EXPECT_NE(creation_error({{"calibrate", "true"}, {"calibration_file", "t.csv"}})
                .find("'calibration_file'"),
            std::string::npos);
  EXPECT_NE(creation_error({{"calibrate", "yes"}}).find("not a boolean"), std::string::npos);
  for (const char* learns : {"0", "65"}) {
    const std::string message =
        creation_error({{"calibrate", "true"}, {"calibration_learns_per_update", learns}});
    EXPECT_NE(message.find("calibration_learns_per_update"), std::string::npos) << message;
  }
  EXPECT_NE(creation_error({{"calibration_learns_per_update", "2"}}).find("need 'calibrate'"),
            std::string::npos);
  auto derived = make({});
  EXPECT_EQ(derived->calibration()->counts_per_rev(), kCounts);
}

}  // namespace
}  // namespace edgestamp
