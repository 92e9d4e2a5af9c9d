#include "strategy_registry.hpp"

#include <array>
#include <cmath>
#include <string>

#include "naive_difference.hpp"
#include "parameters.hpp"
#include "time_stamping.hpp"

namespace edgestamp {

namespace {

constexpr std::array<edgestamp_strategy_info, 2> kStrategies{{
    {"naive_difference", "counter sampled at the controller rate; backward differences for v and a",
     ""},
    {"time_stamping",
     "least-squares polynomial through the last n (skipped) events (Merry et al. 2010)",
     "events  5  [order+1, 64]  n, events in the fit\n"
     "order   2  [1, 4]         m, polynomial order\n"
     "skip    0  [0, 1000000]   sigma, events skipped between stored events\n"},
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
  config.skip = static_cast<std::uint32_t>(params.integer("skip", 0, 0, 1'000'000));
  params.reject_unknown();
  return std::make_unique<TimeStampingEstimator>(axis, config);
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
  if (factory == nullptr) return nullptr;
  validate_axis(axis);
  Parameters parameters(params, count);
  return factory(axis, parameters);
}

}  // namespace edgestamp
