// `edgestamp demo`: naive differencing against time stamping on a simulated sine, through
// the plugin exactly as a host loads it. The full comparison tool (`compare`) builds on this.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "edgestamp/core/estimator_spec.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/sim/encoder_simulator.hpp"

namespace edgestamp {
namespace {

struct DemoOptions {
  std::string plugin;
  double seconds = 10.0;
  double amplitude_rad = std::numbers::pi / 2.0;
  double frequency_hz = 1.0;
  int lines = 100;
  std::vector<std::string> estimators;  // NAME=STRATEGY[:KEY=VALUE,...]; empty: the default set
};

struct Errors {
  double position = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

void run_demo(const DemoOptions& options) {
  const auto library = PluginLibrary::open(resolve_plugin_path(options.plugin));

  const double counts_per_rev = 4.0 * options.lines;
  const double counts_per_rad = counts_per_rev / (2.0 * std::numbers::pi);
  const sim::CardTiming timing{20e6, 1e3};
  const Axis axis{timing.clock_hz, 1.0 / counts_per_rad};
  const sim::SineProfile profile(options.amplitude_rad, options.frequency_hz, 0.3 / counts_per_rad);
  const auto samples = static_cast<std::size_t>(options.seconds * timing.rate_hz);
  const auto batches = sim::simulate_batches(profile, counts_per_rad, timing, samples);

  std::vector<EstimatorSpec> specs;
  for (const std::string& text : options.estimators) specs.push_back(parse_estimator_spec(text));
  if (specs.empty()) {
    specs = {
        {"naive", "naive_difference", {}},
        {"ts_skip0", "time_stamping", {{"events", "5"}, {"order", "2"}, {"skip", "0"}}},
        {"ts_skip3", "time_stamping", {{"events", "5"}, {"order", "2"}, {"skip", "3"}}},
    };
  }
  // Create every estimator before running any, so a bad parameter fails before output.
  std::vector<std::unique_ptr<Estimator>> estimators;
  for (const EstimatorSpec& spec : specs) {
    estimators.push_back(
        library->create_for_host(spec.name, spec.strategy, axis, spec.parameters, timing.rate_hz));
  }

  std::printf("Sine A = %.4f rad, f = %.2f Hz; %d lines x4 (ideal), 50 ns clock, 1 kHz, %.1f s\n",
              options.amplitude_rad, options.frequency_hz, options.lines, options.seconds);
  std::printf("plugin: %s\n\n", library->path().c_str());
  std::printf("%-10s %14s %14s %16s %10s\n", "estimator", "rms pos [rad]", "rms vel [rad/s]",
              "rms acc [rad/s2]", "vel vs 1st");
  double first_velocity = 0.0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    Estimator& estimator = *estimators[i];
    Errors sum;
    std::size_t n = 0;
    for (const sim::Batch& batch : batches) {
      const Estimate e = estimator.update(batch.view());
      if (batch.t_s < 1.0) continue;  // warm-up excluded, as compare does
      sum.position += std::pow(e.position - batch.truth.position_rad, 2);
      sum.velocity += std::pow(e.velocity - batch.truth.velocity_rad_s, 2);
      sum.acceleration += std::pow(e.acceleration - batch.truth.acceleration_rad_s2, 2);
      ++n;
    }
    const double count = static_cast<double>(n);
    const Errors rms{std::sqrt(sum.position / count), std::sqrt(sum.velocity / count),
                     std::sqrt(sum.acceleration / count)};
    if (i == 0) first_velocity = rms.velocity;
    std::printf("%-10s %14.3e %14.3e %16.3e %9.1fx\n", specs[i].name.c_str(), rms.position,
                rms.velocity, rms.acceleration, first_velocity / rms.velocity);
  }
}

}  // namespace
}  // namespace edgestamp

void add_demo_command(CLI::App& app) {
  auto options = std::make_shared<edgestamp::DemoOptions>();
  CLI::App* demo = app.add_subcommand("demo", "Naive differencing vs time stamping on a sine");
  demo->add_option("--plugin", options->plugin, "Estimator plugin (default: next to the binary)");
  demo->add_option("--seconds", options->seconds, "Simulated duration")
      ->check(edgestamp::number_check(2.0, 3600.0, false, false));
  demo->add_option("--amplitude", options->amplitude_rad, "Sine amplitude [rad]")
      ->check(edgestamp::number_check(0.0, 1e6, true, false));
  demo->add_option("--frequency", options->frequency_hz, "Sine frequency [Hz]")
      ->check(edgestamp::number_check(0.01, 100.0, false, false));
  demo->add_option("--lines", options->lines, "Encoder lines per revolution")
      ->check(edgestamp::whole_number(1, 1000000));
  demo->add_option(
      "--estimator", options->estimators,
      "NAME=STRATEGY[:KEY=VALUE,...], repeatable (default: naive, ts_skip0, ts_skip3)");
  demo->callback([options] { edgestamp::run_demo(*options); });
}
