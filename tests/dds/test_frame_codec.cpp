// frame_codec.hpp against fastddsgen's code: the same bytes written, the same frame read, the
// same payloads refused (truncated, corrupted lengths), and other encapsulations (big-endian)
// still read by the generated code. The nodes' types (Guarded<...>) are what is tested.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "frame_codec.hpp"
#include "guarded_type.hpp"

namespace edgestamp {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

msg::EncoderEventFrame random_event_frame(std::mt19937_64& random, std::size_t axes) {
  msg::EncoderEventFrame f;
  f.card(static_cast<std::uint32_t>(random()));
  f.sequence_number(random());
  f.rate_hz(static_cast<double>(random() % 20000) + 0.5);
  f.publish_time_ns(static_cast<std::int64_t>(random()));
  f.axes().resize(axes);
  for (msg::AxisEvents& a : f.axes()) {
    a.axis(static_cast<std::uint32_t>(random()));
    a.sample_ticks(random());
    a.sample_count(random());
    a.clock_hz(1e6 * static_cast<double>(random() % 1000));
    a.counts_per_rev(static_cast<double>(random() % 100000));
    a.initial_position_rad(-1.5);
    a.counter_bits(static_cast<std::uint8_t>(random()));
    a.timestamp_bits(static_cast<std::uint8_t>(random()));
    a.reserved(static_cast<std::uint16_t>(random()));
    a.flags(static_cast<std::uint32_t>(random()));
    a.card_skip(static_cast<std::uint32_t>(random()));
    a.overflow_count(static_cast<std::uint32_t>(random()));
    a.events().resize(random() % 3 == 0 ? 0 : random() % 65);
    for (msg::RawEvent& e : a.events()) {
      e.ticks(random());
      e.count(random());
    }
  }
  return f;
}

msg::EstimateFrame random_estimate_frame(std::mt19937_64& random, std::size_t estimates) {
  msg::EstimateFrame f;
  f.card(static_cast<std::uint32_t>(random()));
  f.source_sequence_number(random());
  f.sample_time_s(static_cast<double>(random() % 100000) * 1e-3);
  f.source_publish_time_ns(static_cast<std::int64_t>(random()));
  f.host_processing_ns(static_cast<std::int64_t>(random() % 100000));
  f.estimators().resize(random() % 17);
  for (msg::EstimatorName& n : f.estimators()) {
    for (char& c : n.name()) c = static_cast<char>('a' + random() % 26);
  }
  f.estimates().resize(estimates);
  for (msg::AxisEstimate& e : f.estimates()) {
    e.axis(static_cast<std::uint32_t>(random()));
    e.estimator(static_cast<std::uint16_t>(random()));
    e.reserved(static_cast<std::uint16_t>(random()));
    e.status(static_cast<std::uint32_t>(random()));
    e.events_used(static_cast<std::uint32_t>(random()));
    e.skip(static_cast<std::uint32_t>(random()));
    e.events_rejected(static_cast<std::uint32_t>(random()));
    e.position(static_cast<double>(static_cast<std::int64_t>(random())) * 1e-12);
    e.velocity(-3.25);
    e.acceleration(static_cast<double>(random() % 1000) * 0.125);
  }
  return f;
}

// A payload of `size` bytes, zeroed (Fast CDR leaves padding as the buffer had it).
SerializedPayload_t zeroed(std::uint32_t size) {
  SerializedPayload_t payload(size);
  std::memset(payload.data, 0, size);
  return payload;
}

// What the generated code does with these bytes: the frame, or nothing when it refuses them.
template <typename Generated, typename Frame>
bool generated_reads(const std::vector<unsigned char>& bytes, Frame& out) {
  Generated type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size() + 1));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
}

template <typename Generated, typename Frame>
bool guarded_reads(const std::vector<unsigned char>& bytes, Frame& out) {
  Guarded<Generated> type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size() + 1));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  return type.deserialize(&payload, &out);
}

// Writes `frame` with both, checks that the bytes and sizes agree, returns the bytes.
template <typename Generated, typename Frame>
std::vector<unsigned char> same_bytes(Frame& frame) {
  Generated generated;
  Guarded<Generated> guarded;
  const std::uint32_t generated_size = generated.getSerializedSizeProvider(&frame)();
  const std::uint32_t size = guarded.getSerializedSizeProvider(&frame)();
  EXPECT_EQ(size, frame_codec::serialized_size(frame));
  EXPECT_LE(size, generated_size);
  SerializedPayload_t want = zeroed(generated_size + 16);
  SerializedPayload_t got = zeroed(size);
  EXPECT_TRUE(generated.serialize(&frame, &want));
  EXPECT_TRUE(guarded.serialize(&frame, &got));
  EXPECT_EQ(got.length, size);  // the size is exact: nothing is left over
  EXPECT_EQ(got.length, want.length);
  EXPECT_EQ(got.encapsulation, want.encapsulation);
  EXPECT_EQ(std::memcmp(got.data, want.data, std::min(got.length, want.length)), 0);
  return {want.data, want.data + want.length};
}

TEST(FrameCodec, WritesTheGeneratedBytesAndReadsThemBack) {
  std::mt19937_64 random(17);
  for (const std::size_t n : {0u, 1u, 2u, 3u, 7u, 256u}) {
    msg::EncoderEventFrame events = random_event_frame(random, n);
    const auto event_bytes = same_bytes<msg::EncoderEventFramePubSubType>(events);
    msg::EncoderEventFrame events_back = random_event_frame(random, 3);  // reused storage
    ASSERT_TRUE((guarded_reads<msg::EncoderEventFramePubSubType>(event_bytes, events_back)));
    EXPECT_TRUE(events_back == events) << n << " axes";

    msg::EstimateFrame estimates = random_estimate_frame(random, 3 * n);
    const auto estimate_bytes = same_bytes<msg::EstimateFramePubSubType>(estimates);
    msg::EstimateFrame estimates_back = random_estimate_frame(random, 5);
    ASSERT_TRUE((guarded_reads<msg::EstimateFramePubSubType>(estimate_bytes, estimates_back)));
    EXPECT_TRUE(estimates_back == estimates) << 3 * n << " estimates";
  }
}

TEST(FrameCodec, WritingFailsWhenThePayloadIsTooSmall) {
  std::mt19937_64 random(3);
  msg::EstimateFrame frame = random_estimate_frame(random, 10);
  SerializedPayload_t payload = zeroed(frame_codec::serialized_size(frame) - 1);
  EXPECT_FALSE(frame_codec::serialize(frame, payload));
  Guarded<msg::EstimateFramePubSubType> type;
  EXPECT_FALSE(type.serialize(&frame, &payload));  // nor does the generated code manage
}

// Truncations and corrupted bytes: the codec refuses exactly what the generated code refuses
// and reads the same frame from everything else.
template <typename Generated, typename Frame>
void same_verdicts(const std::vector<unsigned char>& valid, std::mt19937_64& random,
                   std::size_t& refused) {
  std::vector<std::vector<unsigned char>> inputs;
  for (std::size_t length = 0; length <= valid.size(); ++length) {
    inputs.emplace_back(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(length));
  }
  for (int i = 0; i < 3000; ++i) {
    std::vector<unsigned char> bytes = valid;
    const int flips = 1 + static_cast<int>(random() % 4);
    for (int k = 0; k < flips; ++k) {
      bytes[random() % bytes.size()] = static_cast<unsigned char>(random());
    }
    if (random() % 2 == 0) bytes.resize(random() % (bytes.size() + 1));
    inputs.push_back(std::move(bytes));
  }
  for (const auto& bytes : inputs) {
    Frame want;
    Frame got;
    const bool generated = generated_reads<Generated>(bytes, want);
    const bool guarded = guarded_reads<Generated>(bytes, got);
    ASSERT_EQ(guarded, generated) << bytes.size() << " bytes";
    if (generated) {
      ASSERT_TRUE(got == want) << bytes.size() << " bytes";
    } else {
      ++refused;
    }
  }
}

TEST(FrameCodec, RefusesWhatTheGeneratedCodeRefuses) {
  std::mt19937_64 random(5);
  std::size_t refused = 0;
  msg::EncoderEventFrame events = random_event_frame(random, 6);
  same_verdicts<msg::EncoderEventFramePubSubType, msg::EncoderEventFrame>(
      same_bytes<msg::EncoderEventFramePubSubType>(events), random, refused);
  msg::EstimateFrame estimates = random_estimate_frame(random, 18);
  same_verdicts<msg::EstimateFramePubSubType, msg::EstimateFrame>(
      same_bytes<msg::EstimateFramePubSubType>(estimates), random, refused);
  EXPECT_GT(refused, 1000u);  // the inputs do reach the refusals
}

TEST(FrameCodec, ABigEndianPayloadIsReadByTheGeneratedCode) {
  std::mt19937_64 random(9);
  msg::EncoderEventFrame frame = random_event_frame(random, 4);
  std::vector<char> buffer(msg::EncoderEventFrame::getCdrSerializedSize(frame) + 64);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::BIG_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  frame.serialize(cdr);
  const std::vector<unsigned char> bytes(
      buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(cdr.getSerializedDataLength()));
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  msg::EncoderEventFrame back;
  EXPECT_EQ(frame_codec::deserialize(payload, back), frame_codec::Read::kNotHandled);
  ASSERT_TRUE((guarded_reads<msg::EncoderEventFramePubSubType>(bytes, back)));
  EXPECT_TRUE(back == frame);
}

}  // namespace
}  // namespace edgestamp
