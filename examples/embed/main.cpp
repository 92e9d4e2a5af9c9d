// Embedding the edgestamp estimator plugin: open it, create estimators for an axis, and call
// update() once per controller sample with the events the counter card captured.
//
// The encoder here is synthetic: a shaft turning at a constant 5 rad/s, its edge crossings
// computed exactly, so the program also checks that time stamping recovers that velocity.
//
// usage: embed_example [path/to/libedgestamp_estimators.so]
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include "edgestamp/estimator.hpp"
#include "edgestamp/runtime/plugin_loader.hpp"

namespace {

constexpr double kClockHz = 20e6;              // capture clock of the card
constexpr double kCountsPerRev = 400.0;        // 100 lines, x4 decoding
constexpr double kVelocity = 5.0;              // rad/s
constexpr std::int64_t kSamplePeriod = 20000;  // ticks: a 1 kHz controller
constexpr int kSamples = 200;

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string path = argc > 1 ? argv[1] : EDGESTAMP_PLUGIN_PATH;
    const auto plugin = edgestamp::PluginLibrary::open(path);

    const edgestamp::Axis axis{kClockHz, 2.0 * std::numbers::pi / kCountsPerRev};
    const auto stamping = plugin->create("stamping", "time_stamping", axis,
                                         {{"events", "5"}, {"order", "2"}, {"skip", "3"}});
    const auto naive = plugin->create("naive", "naive_difference", axis, {});

    // Position in counts is 0.5 + rate * t, so edge c is crossed at t = (c - 0.5) / rate; the
    // card latches its clock at each crossing, and the count after an up-crossing of edge c is c.
    const double rate = kVelocity / axis.rad_per_count;  // counts/s
    const auto crossing_ticks = [&](std::int64_t edge) {
      return static_cast<std::int64_t>(
          std::floor((static_cast<double>(edge) - 0.5) / rate * kClockHz));
    };

    std::int64_t next_edge = 1;
    std::vector<edgestamp::Event> events;
    edgestamp::Estimate estimate{};
    std::printf("%8s %8s %16s %16s\n", "t [ms]", "count", "naive [rad/s]", "stamping [rad/s]");
    for (int k = 1; k <= kSamples; ++k) {
      const std::int64_t now = k * kSamplePeriod;
      events.clear();  // the events since the previous sample, oldest first
      for (; crossing_ticks(next_edge) <= now; ++next_edge) {
        events.push_back({crossing_ticks(next_edge), next_edge});
      }
      const edgestamp::Sample sample{
          now, next_edge - 1, events.data(), static_cast<std::uint32_t>(events.size()), 0, 0, 0};
      estimate = stamping->update(sample);
      const edgestamp::Estimate baseline = naive->update(sample);
      if (k % 40 == 0) {
        std::printf("%8d %8lld %16.4f %16.4f\n", k, static_cast<long long>(sample.sample_count),
                    baseline.velocity, estimate.velocity);
      }
    }

    const bool valid = (estimate.status & edgestamp::status::kValid) != 0;
    const double error = std::abs(estimate.velocity - kVelocity) / kVelocity;
    std::printf("time stamping: %.4f rad/s, %.4f %% from %.1f rad/s\n", estimate.velocity,
                100.0 * error, kVelocity);
    if (!valid || error > 0.01) {
      std::fprintf(stderr, "embed_example: time stamping is off by more than 1%%\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {  // edgestamp::Error: bad plugin path, unknown strategy...
    std::fprintf(stderr, "embed_example: %s\n", e.what());
    return 1;
  }
}
