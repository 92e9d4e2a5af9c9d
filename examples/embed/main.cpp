// Embedding the edgestamp estimator plugin: open it, create estimators for an axis, and run
// them once per controller sample through the per-axis chain (edgestamp::AxisChain: register
// decoding, every estimator, the position offset), the same chain `edgestamp compare` and the
// DDS host run, on the raw, wrapping registers the counter card latched.
//
// The encoder here is synthetic: a shaft turning at a constant 5 rad/s, its edge crossings
// computed exactly, so the program also checks that time stamping recovers that velocity.
//
// usage: embed_example [path/to/libedgestamp_estimators.so]
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/estimator.hpp"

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

    // The card: a 20 MHz capture clock, 16-bit time-stamp and counter registers (they wrap
    // every 3.3 ms and 65536 counts; the chain unwraps them), a 1 kHz controller.
    edgestamp::CardProperties card;
    card.clock_hz = kClockHz;
    card.rate_hz = kClockHz / static_cast<double>(kSamplePeriod);
    card.counts_per_rev = kCountsPerRev;
    card.widths = {16, 16};
    const edgestamp::Axis axis = edgestamp::estimator_axis(card);
    std::vector<std::unique_ptr<edgestamp::Estimator>> estimators;
    estimators.push_back(plugin->create("naive", "naive_difference", axis, {}));
    estimators.push_back(plugin->create("stamping", "time_stamping", axis,
                                        {{"events", "5"}, {"order", "2"}, {"skip", "3"}}));
    edgestamp::AxisChain chain(card, std::move(estimators));

    // Position in counts is 0.5 + rate * t, so edge c is crossed at t = (c - 0.5) / rate; the
    // card latches its clock at each crossing, and the count after an up-crossing of edge c is c.
    const double rate = kVelocity / axis.rad_per_count;  // counts/s
    const auto crossing_ticks = [&](std::int64_t edge) {
      return static_cast<std::int64_t>(
          std::floor((static_cast<double>(edge) - 0.5) / rate * kClockHz));
    };
    const auto reg16 = [](std::int64_t value) {
      return static_cast<std::uint64_t>(value) & 0xFFFF;
    };

    std::int64_t next_edge = 1;
    std::vector<edgestamp::RawEvent> events;
    events.reserve(64);
    std::vector<edgestamp::Estimate> out(chain.size());
    std::printf("%8s %8s %16s %16s\n", "t [ms]", "count", "naive [rad/s]", "stamping [rad/s]");
    for (int k = 0; k <= kSamples; ++k) {
      const std::int64_t now = k * kSamplePeriod;
      events.clear();  // the events since the previous sample, oldest first
      for (; crossing_ticks(next_edge) <= now; ++next_edge) {
        events.push_back({reg16(crossing_ticks(next_edge)), reg16(next_edge)});
      }
      edgestamp::RawSample registers;
      registers.sample_ticks_raw = reg16(now);
      registers.sample_count_raw = reg16(next_edge - 1);
      registers.events = events.data();
      registers.event_count = events.size();
      const edgestamp::Sample& sample = chain.update(registers, out);
      if (k % 40 == 0) {
        std::printf("%8d %8lld %16.4f %16.4f\n", k, static_cast<long long>(sample.sample_count),
                    out[0].velocity, out[1].velocity);
      }
    }

    const edgestamp::Estimate& estimate = out[1];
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
