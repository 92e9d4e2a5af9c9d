// Raw card registers -> RegisterDecoder -> update() of every strategy: the real-time path of
// a host. Any crash, sanitizer report, or estimate that is NaN or infinite without
// EDGESTAMP_STATUS_BAD_INPUT is a finding (decoder_input.hpp has the input layout).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "byte_stream.hpp"
#include "decoder_input.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "strategy_registry.hpp"

namespace {

using edgestamp::Estimate;
using edgestamp::fuzz::ByteReader;

unsigned width(std::uint8_t selector) {
  switch (selector % 4) {
    case 0:
      return 16;
    case 1:
      return 32;
    case 2:
      return 64;
    default:
      return selector;  // 16, 32 or 64 only by chance: mostly refused
  }
}

void check(const Estimate& e, const char* estimator, std::size_t sample) {
  const bool finite =
      std::isfinite(e.position) && std::isfinite(e.velocity) && std::isfinite(e.acceleration);
  if (!finite && (e.status & edgestamp::status::kBadInput) == 0) {
    std::fprintf(stderr,
                 "fuzz_decoder_estimators: %s, sample %zu: non-finite estimate without "
                 "BAD_INPUT: position %g velocity %g acceleration %g status 0x%x\n",
                 estimator, sample, e.position, e.velocity, e.acceleration, e.status);
    std::abort();
  }
}

struct Strategy {
  std::string label;
  std::unique_ptr<edgestamp::Estimator> estimator;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const edgestamp::RegisterWidths widths{width(in.read<std::uint8_t>()),
                                         width(in.read<std::uint8_t>())};
  std::unique_ptr<edgestamp::RegisterDecoder> decoder;
  try {
    decoder = std::make_unique<edgestamp::RegisterDecoder>(widths);
  } catch (const edgestamp::Error&) {
    return 0;  // the documented refusal of a width other than 16, 32, 64
  }

  const double clock_hz = edgestamp::fuzz::kClocksHz[in.read<std::uint8_t>() % 8];
  const double lines = 1.0 + in.read<std::uint16_t>();
  const double sign = (in.read<std::uint8_t>() & 1) != 0 ? -1.0 : 1.0;
  const edgestamp::Axis axis{clock_hz, sign * 2.0 * std::numbers::pi / (4.0 * lines)};
  const unsigned order = 1 + in.read<std::uint8_t>() % edgestamp::kMaxFitOrder;
  const unsigned events = order + 1 + in.read<std::uint8_t>() % (edgestamp::kMaxFitEvents - order);
  const unsigned skip = in.read<std::uint16_t>();
  const std::size_t out_capacity = in.read<std::uint8_t>() % 65;

  const std::string order_text = std::to_string(order), events_text = std::to_string(events),
                    skip_text = std::to_string(skip);
  const std::array<edgestamp_param, 3> fitted{{{"order", order_text.c_str()},
                                               {"events", events_text.c_str()},
                                               {"skip", skip_text.c_str()}}};
  const std::array<edgestamp_param, 1> paper{{{"skip", "3"}}};  // n = 5, m = 2, sigma = 3
  std::vector<Strategy> strategies;
  strategies.push_back(
      {"naive_difference", edgestamp::create_strategy("naive_difference", axis, nullptr, 0)});
  strategies.push_back(
      {"time_stamping(fuzzed)",
       edgestamp::create_strategy("time_stamping", axis, fitted.data(), fitted.size())});
  strategies.push_back(
      {"time_stamping(skip=3)",
       edgestamp::create_strategy("time_stamping", axis, paper.data(), paper.size())});
  const std::string counts_text = std::to_string(static_cast<long long>(4.0 * lines));
  const std::array<edgestamp_param, 2> adaptive{{{"skip", "auto"}, {"max_skip", "63"}}};
  const std::array<edgestamp_param, 2> calibrated{
      {{"calibrate", "true"}, {"counts_per_rev", counts_text.c_str()}}};
  const std::array<edgestamp_param, 1> pll3{{{"order", "3"}}};
  strategies.push_back(
      {"time_stamping(auto)",
       edgestamp::create_strategy("time_stamping", axis, adaptive.data(), adaptive.size())});
  strategies.push_back(
      {"time_stamping(calibrate)",
       edgestamp::create_strategy("time_stamping", axis, calibrated.data(), calibrated.size())});
  strategies.push_back({"pll", edgestamp::create_strategy("pll", axis, nullptr, 0)});
  strategies.push_back({"pll(order=3)", edgestamp::create_strategy("pll", axis, pll3.data(), 1)});
  strategies.push_back({"edge_time", edgestamp::create_strategy("edge_time", axis, nullptr, 0)});
  const std::array<edgestamp_param, 1> counts{{{"counts_per_rev", counts_text.c_str()}}};
  strategies.push_back(
      {"edge_kalman", edgestamp::create_strategy("edge_kalman", axis, counts.data(), 1)});

  std::vector<edgestamp::RawEvent> raw;
  std::vector<edgestamp::Event> out(out_capacity);
  std::uint64_t ticks = 0, count = 0;  // the registers as of the last reading, unmasked
  for (std::size_t k = 0; !in.exhausted(); ++k) {
    const auto mode = in.read<std::uint8_t>();
    const bool absolute = (mode & edgestamp::fuzz::kModeAbsolute) != 0;
    if ((mode & edgestamp::fuzz::kModeReset) != 0) {
      decoder->reset();
      for (Strategy& s : strategies) s.estimator->reset();
    }
    std::uint64_t sample_ticks = 0, sample_count = 0;
    std::uint32_t sample_dt = 0;
    std::int8_t sample_step = 0;
    if (absolute) {
      sample_ticks = in.read<std::uint64_t>();
      sample_count = in.read<std::uint64_t>();
    } else {
      sample_dt = in.read<std::uint32_t>();
      sample_step = in.read<std::int8_t>();
    }
    raw.resize(in.read<std::uint8_t>() % (edgestamp::fuzz::kMaxEventsPerSample + 1));
    for (edgestamp::RawEvent& event : raw) {
      if (absolute) {
        event.ticks = in.read<std::uint64_t>();
        event.count = in.read<std::uint64_t>();
      } else {
        ticks += in.read<std::uint16_t>();
        count += static_cast<std::uint64_t>(std::int64_t{in.read<std::int8_t>()});
        event = {ticks, count};
      }
    }
    if (!absolute) {
      // The sample comes after its events: relative to the newest of them.
      sample_ticks = ticks + sample_dt;
      sample_count = count + static_cast<std::uint64_t>(std::int64_t{sample_step});
    }
    const auto overflow_count = in.read<std::uint32_t>();
    const auto card_skip = in.read<std::uint8_t>();
    ticks = sample_ticks;
    count = sample_count;

    edgestamp::Sample sample = decoder->decode(sample_ticks, sample_count, raw.data(), raw.size(),
                                               out.data(), out.size(), overflow_count);
    if ((mode & edgestamp::fuzz::kModeRegisterFile) != 0) {
      sample.flags = EDGESTAMP_SAMPLE_REGISTER_FILE;
      sample.card_skip = card_skip;
    }
    for (Strategy& s : strategies) check(s.estimator->update(sample), s.label.c_str(), k);
  }
  return 0;
}
