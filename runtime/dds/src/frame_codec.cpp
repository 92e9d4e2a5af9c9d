#include "frame_codec.hpp"

#include <bit>
#include <cstddef>
#include <cstring>
#include <type_traits>

namespace edgestamp::frame_codec {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// XCDR1 as Fast CDR writes it: the encapsulation {0, CDR_LE, options 0}, then every primitive
// aligned to its own size relative to the first byte after the encapsulation.
constexpr std::size_t kEncapsulationBytes = 4;
constexpr unsigned char kCdrLittleEndian = 0x01;

constexpr std::size_t padding(std::size_t position, std::size_t size) noexcept {
  return (size - position % size) % size;
}

// The layout without the values: the generated getters are calls into another translation
// unit, and the size is asked for before every write.
struct Sizer {
  std::size_t position = 0;
  template <typename T>
  void put() noexcept {
    position += padding(position, sizeof(T)) + sizeof(T);
  }
};

std::size_t payload_bytes(const msg::EncoderEventFrame& f) noexcept {
  Sizer s;
  s.put<std::uint32_t>();  // card
  s.put<std::uint64_t>();  // sequence_number
  s.put<double>();         // rate_hz
  s.put<std::int64_t>();   // publish_time_ns
  s.put<std::uint32_t>();  // axes' length
  for (const msg::AxisEvents& a : f.axes()) {
    s.put<std::uint32_t>();                              // axis
    for (int i = 0; i < 5; ++i) s.put<std::uint64_t>();  // sample_ticks ... initial_position_rad
    s.put<std::uint8_t>();
    s.put<std::uint8_t>();
    s.put<std::uint16_t>();
    for (int i = 0; i < 4; ++i) s.put<std::uint32_t>();  // flags ... events' length
    if (!a.events().empty()) {
      s.put<std::uint64_t>();
      s.position += 16 * a.events().size() - 8;  // contiguous once the first is aligned
    }
  }
  return s.position;
}

std::size_t payload_bytes(const msg::EstimateFrame& f) noexcept {
  Sizer s;
  s.put<std::uint32_t>();                              // card
  for (int i = 0; i < 4; ++i) s.put<std::uint64_t>();  // sequence ... host_processing_ns
  s.put<std::uint32_t>();                              // estimators' length
  s.position += msg::ESTIMATOR_NAME_SIZE * f.estimators().size();
  s.put<std::uint32_t>();  // estimates' length
  for (std::size_t i = 0; i < f.estimates().size(); ++i) {
    for (int k = 0; k < 6; ++k)
      s.put<std::uint32_t>();  // axis ... events_rejected (2 x u16
                               // as one u32: same bytes, aligned)
    for (int k = 0; k < 3; ++k) s.put<double>();
  }
  return s.position;
}

// The writing pass into a buffer already known to be large enough; padding is zeroed, so the
// bytes do not depend on what the buffer held.
struct Writer {
  unsigned char* data;
  std::size_t position = 0;
  template <typename T>
  void put(T value) noexcept {
    const std::size_t pad = padding(position, sizeof(T));
    std::memset(data + position, 0, pad);
    position += pad;
    std::memcpy(data + position, &value, sizeof(T));
    position += sizeof(T);
  }
  void put_bytes(const char* bytes, std::size_t n) noexcept {
    std::memcpy(data + position, bytes, n);
    position += n;
  }
};

// Reads fail, like Fast CDR's, when a field or its padding would go past the end.
struct Reader {
  const unsigned char* data;
  std::size_t end;
  std::size_t position = 0;
  bool ok = true;
  template <typename T>
  T get() noexcept {
    T value{};
    const std::size_t at = position + padding(position, sizeof(T));
    if (!ok || at > end || end - at < sizeof(T)) {
      ok = false;
      return value;
    }
    std::memcpy(&value, data + at, sizeof(T));
    position = at + sizeof(T);
    return value;
  }
  // A sequence's length, refused when its elements of at least min_bytes each cannot fit
  // (the generated code would fail on the way, after allocating them).
  std::uint32_t length(std::size_t min_bytes) noexcept {
    const auto n = get<std::uint32_t>();
    if (ok && (end - position) / min_bytes < n) ok = false;
    return ok ? n : 0;
  }
};

void put_frame(const msg::EncoderEventFrame& f, Writer& out) noexcept {
  out.put<std::uint32_t>(f.card());
  out.put<std::uint64_t>(f.sequence_number());
  out.put<double>(f.rate_hz());
  out.put<std::int64_t>(f.publish_time_ns());
  out.put<std::uint32_t>(static_cast<std::uint32_t>(f.axes().size()));
  for (const msg::AxisEvents& a : f.axes()) {
    out.put<std::uint32_t>(a.axis());
    out.put<std::uint64_t>(a.sample_ticks());
    out.put<std::uint64_t>(a.sample_count());
    out.put<double>(a.clock_hz());
    out.put<double>(a.counts_per_rev());
    out.put<double>(a.initial_position_rad());
    out.put<std::uint8_t>(a.counter_bits());
    out.put<std::uint8_t>(a.timestamp_bits());
    out.put<std::uint16_t>(a.reserved());
    out.put<std::uint32_t>(a.flags());
    out.put<std::uint32_t>(a.card_skip());
    out.put<std::uint32_t>(a.overflow_count());
    out.put<std::uint32_t>(static_cast<std::uint32_t>(a.events().size()));
    for (const msg::RawEvent& e : a.events()) {
      out.put<std::uint64_t>(e.ticks());
      out.put<std::uint64_t>(e.count());
    }
  }
}

void put_frame(const msg::EstimateFrame& f, Writer& out) noexcept {
  out.put<std::uint32_t>(f.card());
  out.put<std::uint64_t>(f.source_sequence_number());
  out.put<double>(f.sample_time_s());
  out.put<std::int64_t>(f.source_publish_time_ns());
  out.put<std::int64_t>(f.host_processing_ns());
  out.put<std::uint32_t>(static_cast<std::uint32_t>(f.estimators().size()));
  for (const msg::EstimatorName& name : f.estimators()) {
    out.put_bytes(name.name().data(), name.name().size());
  }
  out.put<std::uint32_t>(static_cast<std::uint32_t>(f.estimates().size()));
  for (const msg::AxisEstimate& e : f.estimates()) {
    out.put<std::uint32_t>(e.axis());
    out.put<std::uint16_t>(e.estimator());
    out.put<std::uint16_t>(e.reserved());
    out.put<std::uint32_t>(e.status());
    out.put<std::uint32_t>(e.events_used());
    out.put<std::uint32_t>(e.skip());
    out.put<std::uint32_t>(e.events_rejected());
    out.put<double>(e.position());
    out.put<double>(e.velocity());
    out.put<double>(e.acceleration());
  }
}

void get_frame(Reader& in, msg::EncoderEventFrame& f) {
  f.card(in.get<std::uint32_t>());
  f.sequence_number(in.get<std::uint64_t>());
  f.rate_hz(in.get<double>());
  f.publish_time_ns(in.get<std::int64_t>());
  constexpr std::size_t kAxisBytes = 64;  // an axis without events, at least
  auto& axes = f.axes();
  axes.resize(in.length(kAxisBytes));
  for (msg::AxisEvents& a : axes) {
    if (!in.ok) return;
    a.axis(in.get<std::uint32_t>());
    a.sample_ticks(in.get<std::uint64_t>());
    a.sample_count(in.get<std::uint64_t>());
    a.clock_hz(in.get<double>());
    a.counts_per_rev(in.get<double>());
    a.initial_position_rad(in.get<double>());
    a.counter_bits(in.get<std::uint8_t>());
    a.timestamp_bits(in.get<std::uint8_t>());
    a.reserved(in.get<std::uint16_t>());
    a.flags(in.get<std::uint32_t>());
    a.card_skip(in.get<std::uint32_t>());
    a.overflow_count(in.get<std::uint32_t>());
    auto& events = a.events();
    events.resize(in.length(16));
    for (msg::RawEvent& e : events) {
      e.ticks(in.get<std::uint64_t>());
      e.count(in.get<std::uint64_t>());
    }
  }
}

void get_frame(Reader& in, msg::EstimateFrame& f) {
  f.card(in.get<std::uint32_t>());
  f.source_sequence_number(in.get<std::uint64_t>());
  f.sample_time_s(in.get<double>());
  f.source_publish_time_ns(in.get<std::int64_t>());
  f.host_processing_ns(in.get<std::int64_t>());
  auto& names = f.estimators();
  names.resize(in.length(msg::ESTIMATOR_NAME_SIZE));
  for (msg::EstimatorName& name : names) {
    // length() made sure that every name's bytes are there.
    std::memcpy(name.name().data(), in.data + in.position, name.name().size());
    in.position += name.name().size();
  }
  constexpr std::size_t kEstimateBytes = 48;
  auto& estimates = f.estimates();
  estimates.resize(in.length(kEstimateBytes));
  for (msg::AxisEstimate& e : estimates) {
    e.axis(in.get<std::uint32_t>());
    e.estimator(in.get<std::uint16_t>());
    e.reserved(in.get<std::uint16_t>());
    e.status(in.get<std::uint32_t>());
    e.events_used(in.get<std::uint32_t>());
    e.skip(in.get<std::uint32_t>());
    e.events_rejected(in.get<std::uint32_t>());
    e.position(in.get<double>());
    e.velocity(in.get<double>());
    e.acceleration(in.get<double>());
  }
}

template <typename Frame>
std::uint32_t size_of(const Frame& frame) noexcept {
  return static_cast<std::uint32_t>(kEncapsulationBytes + payload_bytes(frame));
}

template <typename Frame>
bool write(const Frame& frame, SerializedPayload_t& payload) noexcept {
  if constexpr (std::endian::native != std::endian::little) return false;
  const std::uint32_t size = size_of(frame);
  if (payload.data == nullptr || size > payload.max_size) return false;
  payload.data[0] = 0;
  payload.data[1] = kCdrLittleEndian;
  payload.data[2] = 0;
  payload.data[3] = 0;
  Writer writer{payload.data + kEncapsulationBytes};
  put_frame(frame, writer);
  payload.encapsulation = CDR_LE;
  payload.length = size;
  return true;
}

template <typename Frame>
Read read(const SerializedPayload_t& payload, Frame& frame) {
  if constexpr (std::endian::native != std::endian::little) return Read::kNotHandled;
  if (payload.data == nullptr || payload.length < kEncapsulationBytes) return Read::kNotHandled;
  if (payload.data[0] != 0 || payload.data[1] != kCdrLittleEndian) return Read::kNotHandled;
  Reader reader{payload.data + kEncapsulationBytes, payload.length - kEncapsulationBytes};
  get_frame(reader, frame);
  return reader.ok ? Read::kDone : Read::kTooShort;
}

}  // namespace

std::uint32_t serialized_size(const msg::EncoderEventFrame& frame) noexcept {
  return size_of(frame);
}
std::uint32_t serialized_size(const msg::EstimateFrame& frame) noexcept { return size_of(frame); }

bool serialize(const msg::EncoderEventFrame& frame, SerializedPayload_t& payload) noexcept {
  return write(frame, payload);
}
bool serialize(const msg::EstimateFrame& frame, SerializedPayload_t& payload) noexcept {
  return write(frame, payload);
}

Read deserialize(const SerializedPayload_t& payload, msg::EncoderEventFrame& frame) {
  return read(payload, frame);
}
Read deserialize(const SerializedPayload_t& payload, msg::EstimateFrame& frame) {
  return read(payload, frame);
}

}  // namespace edgestamp::frame_codec
