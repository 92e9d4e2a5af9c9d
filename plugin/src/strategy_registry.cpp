#include "strategy_registry.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "edge_time.hpp"
#include "naive_difference.hpp"
#include "parameters.hpp"
#include "pll_tracker.hpp"
#include "time_stamping.hpp"

namespace edgestamp {

namespace {

constexpr std::array<edgestamp_strategy_info, 4> kStrategies{{
    {"naive_difference", "counter sampled at the controller rate; backward differences for v and a",
     ""},
    {"time_stamping",
     "least-squares polynomial through the last n (skipped) events (Merry et al. 2010)",
     "events  5  [order+1, 64]  n, events in the fit\n"
     "order   2  [1, 4]         m, polynomial order\n"
     "skip    0  [0, 1000000]   sigma, events skipped between stored events, or auto\n"
     "edge_error_counts  0.15 [1e-4, 10]  skip auto: RMS edge error e (0.01 with calibrate); span "
     "T^(m+1)|x^(m+1)|=k e\n"
     "max_window_s  0.25  [1e-4, 100]  skip auto: longest span T (motion without jerk)\n"
     "max_skip  63  [0, 1000]  skip auto: largest sigma\n"
     "calibrate  false  bool      learn each edge's position offset online, correct events\n"
     "counts_per_rev  2pi/rad_per_count  [4, 16777216]  calibrate: edges per revolution\n"
     "calibration_file  none  path  calibrate: load at create if present, save at destroy\n"
     "calibration_events  33  odd [13, 129]  calibrate: consecutive events per learning fit\n"
     "calibration_memory  64  [8, 1000000]  calibrate: updates per edge averaged\n"
     "calibration_learns_per_update  4  [1, 64]  calibrate: events learned from per update\n"},
    {"pll", "tracking loop on the counter (ODrive, moteus); order 2 reports acceleration 0",
     "bandwidth_hz  20    (0, rate_hz/(2*pi*order))  critically damped loop bandwidth\n"
     "order         2     [2, 3]                     3 adds an acceleration state\n"
     "rate_hz       1000  [1, 1e9]                   controller rate, for the stability check\n"},
    {"edge_time", "count change / time between the newest edges (LinuxCNC hostmot2 relative-time)",
     "timeout_s  0.5  [1e-6, 3600]  no edge for this long: velocity 0\n"},
}};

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

std::unique_ptr<Estimator> make_time_stamping(const Axis& axis, Parameters& params) {
  TimeStampingConfig config;
  config.order = static_cast<std::uint32_t>(params.integer("order", 2, 1, kMaxFitOrder));
  config.events = static_cast<std::uint32_t>(
      params.integer("events", 5, config.order + 1, kMaxFitEvents, "order + 1 .. 64"));
  config.auto_skip = params.is("skip", "auto");
  if (!config.auto_skip) {
    config.skip = static_cast<std::uint32_t>(params.integer("skip", 0, 0, 1'000'000, "or auto"));
  }
  constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();
  const double edge_error = params.real("edge_error_counts", kAbsent, 1e-4, 10.0);
  const double max_window_s = params.real("max_window_s", kAbsent, 1e-4, 100.0);
  const std::int64_t max_skip = params.integer("max_skip", -1, 0, 1000);
  if ((!std::isnan(edge_error) || !std::isnan(max_window_s) || max_skip >= 0) &&
      !config.auto_skip) {
    throw ParameterError(
        "keys 'edge_error_counts', 'max_window_s' and 'max_skip' need 'skip' = auto");
  }
  if (!std::isnan(edge_error)) config.auto_skip_config.edge_error_counts = edge_error;
  if (!std::isnan(max_window_s)) config.auto_skip_config.max_window_s = max_window_s;
  if (max_skip >= 0) config.auto_skip_config.max_skip = static_cast<std::uint32_t>(max_skip);

  config.calibrate = params.boolean("calibrate", false);
  if (config.calibrate && std::isnan(edge_error)) {
    // What calibration leaves of the edge errors: the table's own error, about the
    // line-spacing error's RMS C / sqrt 12 (0.010 counts at a HEDS-5540's typical C = 3 °e).
    // With the uncalibrated 0.15, auto chose windows 5-9 times too long (docs).
    config.auto_skip_config.edge_error_counts = AutoSkipConfig::kCalibratedEdgeErrorCounts;
  }
  EdgeCalibrationConfig& calibration = config.calibration;
  const std::int64_t counts = params.integer("counts_per_rev", -1, 4, 16'777'216);
  calibration.file = params.text("calibration_file", "");
  const std::int64_t window_events = params.integer("calibration_events", -1, 13, 129, "odd");
  const std::int64_t memory = params.integer("calibration_memory", -1, 8, 1'000'000);
  const std::int64_t learns = params.integer("calibration_learns_per_update", -1, 1, 64);
  params.reject_unknown();
  if (!config.calibrate) {
    if (counts >= 0 || !calibration.file.empty() || window_events >= 0 || memory >= 0 ||
        learns >= 0) {
      throw ParameterError(
          "keys 'counts_per_rev', 'calibration_file', 'calibration_events', "
          "'calibration_memory' and 'calibration_learns_per_update' need 'calibrate' = true");
    }
    return std::make_unique<TimeStampingEstimator>(axis, config);
  }
  // A rotary axis of N counts per revolution has rad_per_count = 2 pi / N (the host's rule).
  const double derived = 2.0 * std::numbers::pi / std::fabs(axis.rad_per_count);
  const bool whole = std::fabs(derived - std::round(derived)) <= 1e-9 * derived && derived >= 4.0 &&
                     derived <= 16777216.0;
  if (counts < 0 && !whole) {
    throw ParameterError("calibrate needs key 'counts_per_rev': 2 pi / rad_per_count = " +
                         std::to_string(derived) + " is not a whole number of counts");
  }
  calibration.counts_per_rev = counts >= 0 ? counts : std::llround(derived);
  if (window_events >= 0) calibration.window_events = static_cast<std::uint32_t>(window_events);
  if (window_events >= 0 && window_events % 2 == 0) {
    throw ParameterError("key 'calibration_events' = " + std::to_string(window_events) +
                         " must be odd: the learned event is the middle one");
  }
  if (memory >= 0) calibration.memory = static_cast<std::uint32_t>(memory);
  if (learns >= 0) calibration.learns_per_update = static_cast<std::uint32_t>(learns);
  return std::make_unique<TimeStampingEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_pll(const Axis& axis, Parameters& params) {
  const PllTrackerConfig config = read_pll_config(params);
  params.reject_unknown();
  return std::make_unique<PllTrackerEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_edge_time(const Axis& axis, Parameters& params) {
  EdgeTimeConfig config;
  config.timeout_s = params.real("timeout_s", config.timeout_s, 1e-6, 3600.0);
  params.reject_unknown();
  return std::make_unique<EdgeTimeEstimator>(axis, config);
}

std::unique_ptr<Estimator> make_naive_difference(const Axis& axis, Parameters& params) {
  params.reject_unknown();
  return std::make_unique<NaiveDifferenceEstimator>(axis);
}

}  // namespace

std::span<const edgestamp_strategy_info> strategy_infos() { return kStrategies; }

std::unique_ptr<Estimator> create_strategy(std::string_view name, const Axis& axis,
                                           const edgestamp_param* params, std::size_t count) {
  using Factory = std::unique_ptr<Estimator> (*)(const Axis&, Parameters&);
  Factory factory = nullptr;
  if (name == "naive_difference") factory = make_naive_difference;
  if (name == "time_stamping") factory = make_time_stamping;
  if (name == "pll") factory = make_pll;
  if (name == "edge_time") factory = make_edge_time;
  if (factory == nullptr) return nullptr;
  validate_axis(axis);
  Parameters parameters(params, count);
  return factory(axis, parameters);
}

}  // namespace edgestamp
