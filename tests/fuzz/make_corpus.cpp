// Writes the binary seeds of fuzz_decoder_estimators, fuzz_event_batch_cdr and fuzz_frame_cdr
// from simulated
// cards (exact edges, datasheet errors, wrapping registers), so the fuzzers start from what a
// real card delivers. The text seeds (YAML, CSV) are written by hand. Run from build-fuzz:
//   cmake --build build-fuzz --target fuzz_make_corpus && build-fuzz/bin/fuzz_make_corpus
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "byte_stream.hpp"
#include "decoder_input.hpp"
#include "edgestamp/config/card_config.hpp"
#include "edgestamp/config/config_node.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/dds/card_node.hpp"
#include "edgestamp/dds/frames.hpp"
#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"

namespace {

namespace fs = std::filesystem;
using edgestamp::fuzz::ByteWriter;

std::vector<edgestamp::RawBatch> run_card(const std::string& yaml, std::size_t samples,
                                          edgestamp::CardProperties& properties) {
  const auto root = edgestamp::ConfigNode::from_string(yaml, "make_corpus.yaml");
  auto card = edgestamp::make_card(root.child("card"));
  properties = card->properties();
  std::vector<edgestamp::RawBatch> batches(samples);
  for (auto& batch : batches) {
    if (!card->next(batch)) throw edgestamp::Error("card ran out");
  }
  return batches;
}

void save(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(EDGESTAMP_FUZZ_CORPUS_DIR) / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  std::printf("%s/%s: %zu bytes\n", target.c_str(), name.c_str(), bytes.size());
}

std::uint8_t width_selector(unsigned bits) { return bits == 16 ? 0 : bits == 32 ? 1 : 2; }

std::uint8_t clock_selector(double clock_hz) {
  for (std::uint8_t i = 0; i < 8; ++i) {
    if (edgestamp::fuzz::kClocksHz[i] == clock_hz) return i;
  }
  throw edgestamp::Error("clock not in kClocksHz");
}

// decoder_input.hpp's header: time stamping with n = 5, m = 2 and the given skip.
void write_header(ByteWriter& w, const edgestamp::CardProperties& p, std::uint16_t skip) {
  w.write(width_selector(p.widths.counter_bits));
  w.write(width_selector(p.widths.timestamp_bits));
  w.write(clock_selector(p.clock_hz));
  w.write(static_cast<std::uint16_t>(p.counts_per_rev / 4 - 1));  // lines - 1
  w.write(std::uint8_t{0});                                       // positive direction
  w.write(std::uint8_t{2 - 1});                                   // order 2
  w.write(std::uint8_t{5 - 2 - 1});                               // events 5
  w.write(skip);
  w.write(std::uint8_t{64});  // out_capacity, as the host has
}

std::string decoder_absolute(const std::vector<edgestamp::RawBatch>& batches,
                             const edgestamp::CardProperties& p, std::uint16_t skip) {
  ByteWriter w;
  write_header(w, p, skip);
  for (const auto& b : batches) {
    std::uint8_t mode = edgestamp::fuzz::kModeAbsolute;
    if ((b.sample_flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0) {
      mode |= edgestamp::fuzz::kModeRegisterFile;
    }
    w.write(mode);
    w.write(b.sample_ticks_raw);
    w.write(b.sample_count_raw);
    w.write(static_cast<std::uint8_t>(b.events.size()));
    for (const auto& e : b.events) {
      w.write(e.ticks);
      w.write(e.count);
    }
    w.write(b.overflow_count);
    w.write(static_cast<std::uint8_t>(b.card_skip));
  }
  return w.data();
}

// Relative mode: steps from each reading to the next (the card's ticks must fit u16 steps).
std::string decoder_relative(const std::vector<edgestamp::RawBatch>& batches,
                             const edgestamp::CardProperties& p) {
  ByteWriter w;
  write_header(w, p, 1);
  std::uint64_t ticks = 0, count = 0;
  for (const auto& b : batches) {
    w.write(std::uint8_t{0});
    std::uint64_t newest_ticks = ticks, newest_count = count;
    if (!b.events.empty()) {
      newest_ticks = b.events.back().ticks;
      newest_count = b.events.back().count;
    }
    w.write(static_cast<std::uint32_t>(b.sample_ticks_raw - newest_ticks));
    w.write(static_cast<std::int8_t>(b.sample_count_raw - newest_count));
    w.write(static_cast<std::uint8_t>(b.events.size()));
    for (const auto& e : b.events) {
      w.write(static_cast<std::uint16_t>(e.ticks - ticks));
      w.write(static_cast<std::int8_t>(e.count - count));
      ticks = e.ticks;
      count = e.count;
    }
    w.write(b.overflow_count);
    w.write(std::uint8_t{0});
    ticks = b.sample_ticks_raw;
    count = b.sample_count_raw;
  }
  return w.data();
}

// Serialized payloads, each padded to the type's full size: fuzz_event_batch_cdr's framing.
std::string batches_cdr(const std::vector<edgestamp::RawBatch>& batches,
                        const edgestamp::CardProperties& p) {
  edgestamp::msg::EncoderEventBatchPubSubType type;
  std::string out;
  for (const auto& b : batches) {
    edgestamp::msg::EncoderEventBatch message;
    edgestamp::to_message(0, b, p, message);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
    if (!type.serialize(&message, &payload)) throw edgestamp::Error("serialize failed");
    std::string bytes(reinterpret_cast<const char*>(payload.data), payload.length);
    bytes.resize(type.m_typeSize, '\0');
    out += bytes;
  }
  return out;
}

// fuzz_frame_cdr's framing: a selector byte (0: event frame, 1: estimate frame), the payload.
template <typename Type, typename Message>
std::string frame_cdr(std::uint8_t selector, Message& message) {
  Type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  if (!type.serialize(&message, &payload)) throw edgestamp::Error("serialize failed");
  return std::string(1, static_cast<char>(selector)) +
         std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// One period of `batches.size()` axes as a card node sends it, and estimates of two
// estimators for each axis as the host answers.
void save_frames(const std::string& name, const std::vector<edgestamp::RawBatch>& batches,
                 const edgestamp::CardProperties& p) {
  edgestamp::msg::EncoderEventFrame events;
  events.card(7);
  events.sequence_number(batches.front().sequence);
  events.rate_hz(p.rate_hz);
  events.axes().resize(batches.size());
  edgestamp::msg::EstimateFrame estimates;
  edgestamp::set_estimator_names({"naive", "ts_skip3"}, estimates);
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const auto axis = static_cast<std::uint32_t>(7 + i);
    edgestamp::to_axis_events(axis, batches[i], p, events.axes()[i]);
    for (std::uint16_t e = 0; e < 2; ++e) {
      edgestamp::msg::AxisEstimate& out = estimates.estimates().emplace_back();
      out.axis(axis);
      out.estimator(e);
      out.events_used(static_cast<std::uint32_t>(batches[i].events.size()));
      out.position(0.25 * static_cast<double>(i));
      out.velocity(-3.5);
    }
  }
  save("fuzz_frame_cdr", name + "_events",
       frame_cdr<edgestamp::msg::EncoderEventFramePubSubType>(0, events));
  save("fuzz_frame_cdr", name + "_estimates",
       frame_cdr<edgestamp::msg::EstimateFramePubSubType>(1, estimates));
}

const char* const kSine16 = R"(
card:
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  counter_bits: 16
  timestamp_bits: 16
  counter_offset: 65500
  timestamp_offset: 60000
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 3}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 10}
)";

// 1 MHz keeps event-to-event steps within u16 for the relative seed.
const char* const kSlow32 = R"(
card:
  lines: 500
  clock_hz: 1e6
  rate_hz: 1000
  errors: {seed: 5}
  profile: {type: trapezoid, distance_rad: 0.5, v_max_rad_s: 20, a_max_rad_s2: 2000}
)";

const char* const kHardwareSkip = R"(
card:
  lines: 1000
  clock_hz: 50e6
  rate_hz: 1000
  counter_bits: 64
  timestamp_bits: 32
  timestamp_offset: 4294000000
  hardware_skip: {skip: 3, registers: 5}
  profile: {type: constant_acceleration, acceleration_rad_s2: 200, initial_velocity_rad_s: -5}
)";

}  // namespace

int main() {
  try {
    edgestamp::CardProperties p;
    const auto sine = run_card(kSine16, 40, p);
    save("fuzz_decoder_estimators", "sine_16bit_wraps", decoder_absolute(sine, p, 3));
    const std::vector<edgestamp::RawBatch> sine_head(sine.begin(), sine.begin() + 4);
    save("fuzz_event_batch_cdr", "sine_16bit_wraps", batches_cdr(sine_head, p));

    const auto slow = run_card(kSlow32, 40, p);
    save("fuzz_decoder_estimators", "trapezoid_relative", decoder_relative(slow, p));
    const std::vector<edgestamp::RawBatch> slow_head(slow.begin() + 10, slow.begin() + 13);
    save("fuzz_event_batch_cdr", "trapezoid_32bit", batches_cdr(slow_head, p));

    const auto skip = run_card(kHardwareSkip, 20, p);
    save("fuzz_decoder_estimators", "hardware_skip_register_file", decoder_absolute(skip, p, 0));
    const std::vector<edgestamp::RawBatch> skip_head(skip.begin() + 5, skip.begin() + 8);
    save("fuzz_event_batch_cdr", "hardware_skip_register_file", batches_cdr(skip_head, p));

    const auto frame_axes = run_card(kSine16, 12, p);
    save_frames("sine_12_axes", frame_axes, p);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
