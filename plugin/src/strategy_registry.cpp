#include "strategy_registry.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "edge_kalman.hpp"
#include "edge_time.hpp"
#include "naive_difference.hpp"
#include "parameters.hpp"
#include "pll_tracker.hpp"
#include "time_stamping.hpp"

namespace edgestamp {

namespace {

using Kind = ParameterKind;

// One entry per key, laid out as the table it is.
// clang-format off
// The keys of the online edge calibration (edge_calibration.hpp), read by
// read_calibration() for time_stamping and edge_kalman alike.
constexpr ParameterSpec kCalibrationParameters[] = {
    {.key = "counts_per_rev", .kind = Kind::kInteger, .min = 4, .max = 16'777'216,
     .shown_default = "2pi/rad_per_count",
     .meaning = "calibrate: edges per revolution"},
    {.key = "calibration_events", .kind = Kind::kInteger, .fallback = 33, .min = 13, .max = 129,
     .note = "odd",
     .meaning = "calibrate: consecutive events per learning fit"},
    {.key = "calibration_memory", .kind = Kind::kInteger, .fallback = 64, .min = 8,
     .max = 1'000'000,
     .meaning = "calibrate: updates per edge averaged"},
    {.key = "calibration_learns_per_update", .kind = Kind::kInteger, .fallback = 4, .min = 1,
     .max = 64,
     .meaning = "calibrate: events learned from per update (one for a calibrated edge)"},
};

constexpr ParameterSpec kTimeStampingOwnParameters[] = {
    {.key = "events", .kind = Kind::kInteger, .fallback = 5, .min = 2, .max = kMaxFitEvents,
     .note = "order + 1 .. 64", .derived = true,
     .meaning = "n, events in the fit"},
    {.key = "order", .kind = Kind::kInteger, .fallback = 2, .min = 1, .max = kMaxFitOrder,
     .meaning = "m, polynomial order"},
    {.key = "skip", .kind = Kind::kIntegerOrKeyword, .fallback = 0, .min = 0, .max = 1'000'000,
     .keyword = "auto",
     .meaning = "sigma, events skipped between stored events"},
    {.key = "edge_error_counts", .kind = Kind::kReal, .fallback = 0.15, .min = 1e-4, .max = 10.0,
     .meaning = "skip auto: RMS edge error e until measured from the events (0.005 with calibrate)"},
    {.key = "max_window_s", .kind = Kind::kReal, .fallback = 0.25, .min = 1e-4, .max = 100.0,
     .meaning = "skip auto: longest span T (motion without jerk)"},
    {.key = "max_skip", .kind = Kind::kInteger, .fallback = 63, .min = 0, .max = 1000,
     .meaning = "skip auto: largest sigma"},
    {.key = "calibrate", .kind = Kind::kBoolean, .fallback = 0,
     .meaning = "learn each edge's position offset online, correct events"},
};

constexpr ParameterSpec kPllParameters[] = {
    // 20 Hz is omega*T = 0.126 at 1 kHz: ODrive's default 1000 rad/s at its 8 kHz loop is
    // 0.125. The widest bound is rate_hz's largest at the lowest order (refused: kp*T < 1).
    {.key = "bandwidth_hz", .kind = Kind::kReal, .fallback = 20.0, .min = 1e-6,
     .max = 1e9 / (2.0 * std::numbers::pi * 2.0), .note = "[1e-06, rate_hz/(2*pi*order))",
     .derived = true,
     .meaning = "critically damped loop bandwidth"},
    {.key = "order", .kind = Kind::kInteger, .fallback = 2, .min = 2, .max = 3,
     .meaning = "3 adds an acceleration state"},
    {.key = "rate_hz", .kind = Kind::kReal, .fallback = 1000.0, .min = 1.0, .max = 1e9,
     .meaning = "controller rate, for the stability check (hosts pass the card's)"},
};

constexpr ParameterSpec kEdgeKalmanOwnParameters[] = {
    {.key = "edge_error_counts", .kind = Kind::kReal, .fallback = 0.05, .min = 1e-4, .max = 10.0,
     .meaning = "RMS edge error: start of the adapted one; fixed if adapt_edge_error false"},
    {.key = "calibrated_error_counts", .kind = Kind::kReal, .fallback = 0.02, .min = 1e-4,
     .max = 10.0,
     .meaning = "adapt_edge_error false: RMS error of a calibrated edge"},
    {.key = "time_error_ticks", .kind = Kind::kReal, .fallback = 0.5, .min = 0.0, .max = 1e6,
     .meaning = "RMS time-stamp error (quantisation, jitter)"},
    {.key = "q_min", .kind = Kind::kReal, .fallback = 1.0, .min = 1e-9, .max = 1e24,
     .meaning = "lowest jerk spectral density of the bank, counts^2/s^5"},
    {.key = "q_max", .kind = Kind::kReal, .fallback = 1e14, .min = 1e-9, .max = 1e24,
     .note = ">= q_min",
     .meaning = "highest jerk spectral density of the bank, counts^2/s^5"},
    {.key = "models", .kind = Kind::kInteger, .fallback = 12, .min = 1,
     .max = JerkFilterBank::kMaxModels,
     .meaning = "q levels, geometric from q_min to q_max, mixed by IMM"},
    {.key = "switch_s", .kind = Kind::kReal, .fallback = 1.0, .min = 1e-6, .max = 1e3,
     .meaning = "mean time the motion keeps one jerk level"},
    {.key = "max_gap_s", .kind = Kind::kReal, .fallback = 1.0, .min = 1e-6, .max = 3600.0,
     .meaning = "no edge for this long: start again at rest"},
    {.key = "adapt_edge_error", .kind = Kind::kBoolean, .fallback = 1,
     .meaning = "edge variance from the innovations; edge_error_counts only starts it"},
    {.key = "calibrate", .kind = Kind::kBoolean, .fallback = 1,
     .meaning = "learn each edge's position offset online, correct events"},
};

constexpr ParameterSpec kEdgeTimeParameters[] = {
    {.key = "timeout_s", .kind = Kind::kReal, .fallback = 0.5, .min = 1e-6, .max = 3600.0,
     .meaning = "no edge for this long: velocity 0"},
};
// clang-format on

// A strategy's own keys followed by a shared block, as one table.
template <std::size_t kOwn, std::size_t kShared>
constexpr std::array<ParameterSpec, kOwn + kShared> joined(const ParameterSpec (&own)[kOwn],
                                                           const ParameterSpec (&shared)[kShared]) {
  std::array<ParameterSpec, kOwn + kShared> table{};
  for (std::size_t i = 0; i < kOwn; ++i) table[i] = own[i];
  for (std::size_t i = 0; i < kShared; ++i) table[kOwn + i] = shared[i];
  return table;
}

constexpr auto kTimeStampingParameters = joined(kTimeStampingOwnParameters, kCalibrationParameters);
constexpr auto kEdgeKalmanParameters = joined(kEdgeKalmanOwnParameters, kCalibrationParameters);

void validate_axis(const Axis& axis) {
  if (!(std::isfinite(axis.clock_hz) && axis.clock_hz > 0.0)) {
    throw ParameterError("axis clock_hz = " + std::to_string(axis.clock_hz) +
                         " must be a finite frequency > 0");
  }
  if (!(std::isfinite(axis.rad_per_count) && axis.rad_per_count != 0.0)) {
    throw ParameterError("axis rad_per_count = " + std::to_string(axis.rad_per_count) +
                         " must be finite and non-zero");
  }
}

// The edge-calibration keys of a strategy with `calibrate` (time_stamping, edge_kalman).
// Without it they are refused, with `other_key` (the strategy's own key that needs it too, or
// null); with it, counts_per_rev comes from the axis unless given (a rotary axis of N counts
// per revolution has rad_per_count = 2 pi / N, the host's rule), `not_whole_hint` ending the
// message when it cannot.
void read_calibration(const Axis& axis, ParameterValues& values, bool calibrate,
                      const char* other_key, const char* not_whole_hint,
                      EdgeCalibrationConfig& calibration) {
  const bool counts_given = values.given("counts_per_rev");
  if (!calibrate) {
    std::vector<const char*> keys{"counts_per_rev", "calibration_events", "calibration_memory",
                                  "calibration_learns_per_update"};
    if (other_key != nullptr) keys.push_back(other_key);
    bool given = false;
    std::string listed;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      given = given || values.given(keys[i]);
      listed += std::string(i == 0                 ? ""
                            : i + 1 == keys.size() ? " and "
                                                   : ", ") +
                "'" + keys[i] + "'";
    }
    if (given) throw ParameterError("keys " + listed + " need 'calibrate' = true");
    return;
  }
  const ParameterSpec& counts = values.spec("counts_per_rev");
  const double derived = 2.0 * std::numbers::pi / std::fabs(axis.rad_per_count);
  const bool whole = std::fabs(derived - std::round(derived)) <= 1e-9 * derived &&
                     derived >= counts.min && derived <= counts.max;
  if (!counts_given && !whole) {
    throw ParameterError(
        "calibrate needs key 'counts_per_rev': 2 pi / rad_per_count = " + std::to_string(derived) +
        " is not a whole number of counts" + not_whole_hint);
  }
  calibration.counts_per_rev =
      counts_given ? values.integer("counts_per_rev") : std::llround(derived);
  calibration.window_events = static_cast<std::uint32_t>(values.integer("calibration_events"));
  if (calibration.window_events % 2 == 0) {
    throw ParameterError("key 'calibration_events' = " + std::to_string(calibration.window_events) +
                         " must be odd: the learned event is the middle one");
  }
  calibration.memory = static_cast<std::uint32_t>(values.integer("calibration_memory"));
  calibration.learns_per_update =
      static_cast<std::uint32_t>(values.integer("calibration_learns_per_update"));
}

std::unique_ptr<Estimator> make_time_stamping(const Axis& axis, ParameterValues& values) {
  TimeStampingConfig config;
  config.order = static_cast<std::uint32_t>(values.integer("order"));
  config.events =
      static_cast<std::uint32_t>(values.integer_within("events", config.order + 1, kMaxFitEvents));
  config.auto_skip = values.is_keyword("skip");
  config.skip = static_cast<std::uint32_t>(values.integer("skip"));
  const bool edge_error_given = values.given("edge_error_counts");
  if ((edge_error_given || values.given("max_window_s") || values.given("max_skip")) &&
      !config.auto_skip) {
    throw ParameterError(
        "keys 'edge_error_counts', 'max_window_s' and 'max_skip' need 'skip' = auto");
  }
  AutoSkipConfig& auto_skip = config.auto_skip_config;
  auto_skip.edge_error_counts = values.real("edge_error_counts");
  auto_skip.max_window_s = values.real("max_window_s");
  auto_skip.max_skip = static_cast<std::uint32_t>(values.integer("max_skip"));

  config.calibrate = values.boolean("calibrate");
  if (config.calibrate && !edge_error_given) {
    // What calibration leaves of the edge errors: the table's own error, about the
    // line-spacing error's RMS C / sqrt 12 (0.010 counts at a HEDS-5540's typical C = 3 °e).
    // Only until the events have shown their own (auto_skip.hpp); with the uncalibrated 0.15
    // the first windows were 5-9 times too long for corrected events (docs).
    auto_skip.edge_error_counts = AutoSkipConfig::kCalibratedEdgeErrorCounts;
  }
  // The learned table is kept by the host (calibration_file is a host key: docs/interface.md).
  read_calibration(axis, values, config.calibrate, nullptr, "", config.calibration);
  return std::make_unique<TimeStampingEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_pll(const Axis& axis, ParameterValues& values) {
  PllTrackerConfig config;
  config.order = static_cast<std::uint32_t>(values.integer("order"));
  config.rate_hz = values.real("rate_hz");
  // ODrive refuses gains with kp*T >= 1 (encoder.cpp, update_pll_gains). With k1 = order *
  // omega that is omega*T < 1/order, and it is exactly where the product of the discrete
  // poles, 1 - k1*T, stays positive: no pole on the negative real axis, so the loop does not
  // ring at half the sample rate. Instability itself comes later (kPllStableOmegaT*).
  const double limit_hz =
      config.rate_hz / (2.0 * std::numbers::pi * static_cast<double>(config.order));
  const double max_hz = std::nextafter(limit_hz, 0.0);
  char range[128];
  std::snprintf(range, sizeof range, "kp*T < 1: below rate_hz / (2*pi*order) = %g at order %u",
                limit_hz, config.order);
  const double min_hz = values.spec("bandwidth_hz").min;
  config.bandwidth_hz = values.real_within("bandwidth_hz", min_hz, max_hz, range);
  if (config.bandwidth_hz > max_hz) {  // only the default can get here: a value was checked
    char message[256];
    std::snprintf(message, sizeof message,
                  "key 'bandwidth_hz' = %g (the default) is out of range at rate_hz = %g; "
                  "allowed: [%g, %g] (%s)",
                  config.bandwidth_hz, config.rate_hz, min_hz, max_hz, range);
    throw ParameterError(message);
  }
  return std::make_unique<PllTrackerEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_edge_kalman(const Axis& axis, ParameterValues& values) {
  EdgeKalmanConfig config;
  config.edge_error_counts = values.real("edge_error_counts");
  config.calibrated_error_counts = values.real("calibrated_error_counts");
  config.time_error_ticks = values.real("time_error_ticks");
  config.q_min = values.real("q_min");
  config.q_max = values.real("q_max");
  if (config.q_max < config.q_min) {
    throw ParameterError("key 'q_max' = " + std::to_string(config.q_max) +
                         " must be >= q_min = " + std::to_string(config.q_min));
  }
  config.models = static_cast<std::uint32_t>(values.integer("models"));
  config.switch_s = values.real("switch_s");
  config.max_gap_s = values.real("max_gap_s");
  config.adapt_edge_error = values.boolean("adapt_edge_error");
  config.calibrate = values.boolean("calibrate");
  read_calibration(axis, values, config.calibrate, "calibrated_error_counts",
                   " (or set 'calibrate' = false)", config.calibration);
  return std::make_unique<EdgeKalmanEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_edge_time(const Axis& axis, ParameterValues& values) {
  EdgeTimeConfig config;
  config.timeout_s = values.real("timeout_s");
  return std::make_unique<EdgeTimeEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_naive_difference(const Axis& axis, ParameterValues&) {
  return std::make_unique<NaiveDifferenceEstimator>(axis);
}

struct Strategy {
  const char* name;
  const char* summary;
  std::span<const ParameterSpec> parameters;
  // Called with the parameters read and checked through the table; adds the cross-key rules.
  std::unique_ptr<Estimator> (*factory)(const Axis&, ParameterValues&);
};

// An alias's summary starts with "alias of <strategy>:" (docs/plugins.md): tools report what
// it resolves to (edgestamp plugins, parameters.csv). `recommended` is the default the README
// recommends ("Which to run"), so a config that wants the best default keeps working as the
// default improves; it resolves to that strategy with its defaults, and takes its keys.
constexpr std::array<Strategy, 6> kStrategies{{
    {"naive_difference",
     "counter sampled at the controller rate; backward differences for v and a",
     {},
     make_naive_difference},
    {"time_stamping",
     "least-squares polynomial through the last n (skipped) events (Merry et al. 2010)",
     kTimeStampingParameters, make_time_stamping},
    {"pll", "tracking loop on the counter (ODrive, moteus); order 2 reports acceleration 0",
     kPllParameters, make_pll},
    {"edge_time", "count change / time between the newest edges (LinuxCNC hostmot2 relative-time)",
     kEdgeTimeParameters, make_edge_time},
    {"edge_kalman",
     "Kalman filter on the time-stamped edges; jerk level mixed by IMM, count interval as a "
     "constraint",
     kEdgeKalmanParameters, make_edge_kalman},
    {"recommended",
     "alias of edge_kalman: the recommended default (README, \"Which to run\"), followed as it "
     "improves",
     kEdgeKalmanParameters, make_edge_kalman},
}};

const Strategy* find_strategy(std::string_view name) {
  for (const Strategy& strategy : kStrategies) {
    if (name == strategy.name) return &strategy;
  }
  return nullptr;
}

}  // namespace

std::span<const edgestamp_strategy_info> strategy_infos() {
  // Built once: the descriptor hands the listings' pointers out for the plugin's lifetime.
  static const std::array<std::string, kStrategies.size()> listings = [] {
    std::array<std::string, kStrategies.size()> built;
    for (std::size_t i = 0; i < kStrategies.size(); ++i) {
      built[i] = parameter_listing(kStrategies[i].parameters);
    }
    return built;
  }();
  static const std::array<edgestamp_strategy_info, kStrategies.size()> infos = [] {
    std::array<edgestamp_strategy_info, kStrategies.size()> built{};
    for (std::size_t i = 0; i < kStrategies.size(); ++i) {
      built[i] = {kStrategies[i].name, kStrategies[i].summary, listings[i].c_str()};
    }
    return built;
  }();
  return infos;
}

std::span<const ParameterSpec> strategy_parameters(std::string_view name) {
  const Strategy* strategy = find_strategy(name);
  return strategy != nullptr ? strategy->parameters : std::span<const ParameterSpec>{};
}

std::unique_ptr<Estimator> create_strategy(std::string_view name, const Axis& axis,
                                           const edgestamp_param* params, std::size_t count) {
  const Strategy* strategy = find_strategy(name);
  if (strategy == nullptr) return nullptr;
  validate_axis(axis);
  Parameters parameters(params, count);
  ParameterValues values(parameters, strategy->parameters);
  return strategy->factory(axis, values);
}

}  // namespace edgestamp
