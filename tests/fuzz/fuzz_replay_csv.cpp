// Bytes as a replay CSV -> ReplayCard (which reads its files by path, so the input is written
// to a scratch file first) -> every batch through RegisterDecoder and time stamping. An input
// that starts with the truth header is the truth CSV of a fixed, valid event log; anything
// else is the event log itself, replayed with three card set-ups (16, 32, 64-bit registers).
// Bad files must be refused with edgestamp::Error (caught); anything else is a finding.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "edgestamp/sim/replay_card.hpp"
#include "strategy_registry.hpp"

namespace {

// A log of ~2^64 ticks replays for ~2^50 samples; the first ones show all the reader does.
constexpr std::uint64_t kMaxBatches = 2000;

const std::filesystem::path& scratch_dir() {
  // One directory per process: libFuzzer's -fork/-jobs workers run side by side.
  static const std::filesystem::path dir = [] {
    auto path = std::filesystem::temp_directory_path() /
                ("edgestamp_fuzz_replay_" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    return path;
  }();
  return dir;
}

std::string write_file(const char* name, std::string_view bytes) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

void replay(const edgestamp::ReplaySettings& settings) {
  std::unique_ptr<edgestamp::ReplayCard> card;
  try {
    card = std::make_unique<edgestamp::ReplayCard>(settings);
  } catch (const edgestamp::Error&) {
    return;  // a refused file: the documented outcome
  }
  const edgestamp::CardProperties& p = card->properties();
  edgestamp::RegisterDecoder decoder(p.widths);
  const edgestamp::Axis axis{p.clock_hz, 2.0 * std::numbers::pi / p.counts_per_rev};
  auto estimator = edgestamp::create_strategy("time_stamping", axis, nullptr, 0);
  std::vector<edgestamp::Event> out(64);
  edgestamp::RawBatch batch;
  for (std::uint64_t k = 0; k < kMaxBatches && card->next(batch); ++k) {
    const edgestamp::Sample sample =
        decoder.decode(batch.sample_ticks_raw, batch.sample_count_raw, batch.events.data(),
                       batch.events.size(), out.data(), out.size(), batch.overflow_count);
    const edgestamp::Estimate e = estimator->update(sample);
    if (!(std::isfinite(e.position) && std::isfinite(e.velocity) &&
          std::isfinite(e.acceleration)) &&
        (e.status & edgestamp::status::kBadInput) == 0) {
      std::fprintf(stderr, "fuzz_replay_csv: sample %llu: non-finite estimate, status 0x%x\n",
                   static_cast<unsigned long long>(k), e.status);
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (input.starts_with("t,position,velocity,acceleration")) {
    // Ten samples at 1 kHz, one event in each: the truth file must have exactly ten rows.
    static const std::string events = write_file(
        "fixed_events.csv",
        "ticks,count\n1,1\n1001,2\n2001,3\n3001,4\n4001,5\n5001,6\n6001,7\n7001,8\n8001,9\n"
        "9001,10\n");
    edgestamp::ReplaySettings s;
    s.events_path = events;
    s.truth_path = write_file("truth.csv", input);
    s.clock_hz = 1e6;
    s.rate_hz = 1e3;
    s.counts_per_rev = 400;
    replay(s);
    return 0;
  }

  const std::string events = write_file("events.csv", input);
  edgestamp::ReplaySettings s;
  s.events_path = events;
  s.counts_per_rev = 400;

  // 16-bit registers wrap every 65536 ticks; ten ticks per sample, a FIFO of four.
  s.counter_bits = s.timestamp_bits = 16;
  s.clock_hz = 1e4;
  s.rate_hz = 1e3;
  s.fifo_depth = 4;
  replay(s);

  // 32-bit registers, 20 MHz at 1 kHz, no FIFO limit, a first sample well into the clock.
  s.counter_bits = s.timestamp_bits = 32;
  s.clock_hz = 20e6;
  s.fifo_depth = 0;
  s.first_sample_ticks = 4'000'000'000u;
  s.initial_count = 0xFFFFFFF0u;
  replay(s);

  // 64-bit registers, one tick per sample, a fixed number of samples.
  s.counter_bits = s.timestamp_bits = 64;
  s.clock_hz = s.rate_hz = 1e3;
  s.first_sample_ticks = 0;
  s.initial_count = 0;
  s.samples = 50;
  replay(s);
  return 0;
}
