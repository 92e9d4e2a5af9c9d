// Cost of the host's per-batch work outside the estimators: register decoding, and CDR
// serialization of the wire types (what Fast DDS does on every write and read).
#include <benchmark/benchmark.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <vector>

#include "edgestamp/core/register_decoder.hpp"
#include "edgestamp/msg/edgestamp_types.h"
#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "guarded_type.hpp"

namespace {

std::vector<edgestamp::RawEvent> raw_events(std::size_t n) {
  std::vector<edgestamp::RawEvent> events;
  for (std::size_t i = 0; i < n; ++i) events.push_back({1000 + 37 * i, 65530 + i});
  return events;
}

void BM_RegisterDecoder(benchmark::State& state) {
  const auto events = raw_events(static_cast<std::size_t>(state.range(0)));
  std::vector<edgestamp::Event> out(64);
  edgestamp::RegisterDecoder decoder({16, 16});
  const std::uint64_t sample_count = events.empty() ? 65530 : events.back().count;
  std::uint64_t ticks = 0;
  for (auto _ : state) {
    ticks += 20000;
    benchmark::DoNotOptimize(decoder.decode(ticks & 0xFFFF, sample_count, events.data(),
                                            events.size(), out.data(), out.size(), 0));
  }
}

// Serialize and deserialize into a reused message, as a reader's take into its own sample.
template <typename Message>
void serialize_round_trip(benchmark::State& state, Message& message) {
  const std::size_t bytes = Message::getCdrSerializedSize(message);
  std::vector<char> buffer(bytes + 64);
  Message copy;
  for (auto _ : state) {
    eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
    eprosima::fastcdr::Cdr out(fast);
    message.serialize(out);
    eprosima::fastcdr::Cdr in(fast);
    copy.deserialize(in);
    benchmark::DoNotOptimize(copy);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

void BM_CdrEventBatch(benchmark::State& state) {
  edgestamp::msg::EncoderEventBatch batch;
  batch.event_count(static_cast<std::uint32_t>(state.range(0)));
  serialize_round_trip(state, batch);
}

void BM_CdrEstimate(benchmark::State& state) {
  edgestamp::msg::Estimate estimate;
  serialize_round_trip(state, estimate);
}

// dds.samples: per_period. A frame of K axes with 4 events each (a 1 kHz sine of the demo's
// amplitude averages 0.4-4), and the estimate frame of 3 estimators on those K axes.
void BM_CdrEventFrame(benchmark::State& state) {
  edgestamp::msg::EncoderEventFrame frame;
  frame.axes().resize(static_cast<std::size_t>(state.range(0)));
  for (auto& axis : frame.axes()) axis.events().resize(4);
  serialize_round_trip(state, frame);
}

void BM_CdrEstimateFrame(benchmark::State& state) {
  edgestamp::msg::EstimateFrame frame;
  frame.estimators().resize(3);
  frame.estimates().resize(3 * static_cast<std::size_t>(state.range(0)));
  serialize_round_trip(state, frame);
}

// What a DataWriter and a DataReader run per frame: the size, serialize, deserialize into a
// reused sample; Type is fastddsgen's type or the nodes' Guarded one (frame_codec.hpp).
template <typename Type, typename Message>
void payload_round_trip(benchmark::State& state, Message& message) {
  Type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  Message copy;
  for (auto _ : state) {
    payload.max_size = type.getSerializedSizeProvider(&message)();
    type.serialize(&message, &payload);
    type.deserialize(&payload, &copy);
    benchmark::DoNotOptimize(copy);
  }
  state.counters["bytes"] = static_cast<double>(payload.length);
}
edgestamp::msg::EncoderEventFrame event_frame(std::size_t axes) {
  edgestamp::msg::EncoderEventFrame frame;
  frame.axes().resize(axes);
  for (auto& axis : frame.axes()) axis.events().resize(4);
  return frame;
}
edgestamp::msg::EstimateFrame estimate_frame(std::size_t axes) {
  edgestamp::msg::EstimateFrame frame;
  frame.estimators().resize(3);
  frame.estimates().resize(3 * axes);
  return frame;
}
// variant 0: fastddsgen's code; 1: the nodes' type.
void BM_PayloadEventFrame(benchmark::State& state) {
  auto frame = event_frame(static_cast<std::size_t>(state.range(0)));
  if (state.range(1) == 0) {
    payload_round_trip<edgestamp::msg::EncoderEventFramePubSubType>(state, frame);
  } else {
    payload_round_trip<edgestamp::Guarded<edgestamp::msg::EncoderEventFramePubSubType>>(state,
                                                                                        frame);
  }
}
void BM_PayloadEstimateFrame(benchmark::State& state) {
  auto frame = estimate_frame(static_cast<std::size_t>(state.range(0)));
  if (state.range(1) == 0) {
    payload_round_trip<edgestamp::msg::EstimateFramePubSubType>(state, frame);
  } else {
    payload_round_trip<edgestamp::Guarded<edgestamp::msg::EstimateFramePubSubType>>(state, frame);
  }
}
}  // namespace

BENCHMARK(BM_RegisterDecoder)->Arg(0)->Arg(1)->Arg(5)->Arg(64)->ArgName("events");
BENCHMARK(BM_CdrEventBatch)->Arg(1)->ArgName("events");
BENCHMARK(BM_CdrEstimate);
BENCHMARK(BM_CdrEventFrame)->Arg(16)->Arg(256)->ArgName("axes");
BENCHMARK(BM_CdrEstimateFrame)->Arg(16)->Arg(256)->ArgName("axes");
BENCHMARK(BM_PayloadEventFrame)->ArgsProduct({{256}, {0, 1}})->ArgNames({"axes", "direct"});
BENCHMARK(BM_PayloadEstimateFrame)->ArgsProduct({{256}, {0, 1}})->ArgNames({"axes", "direct"});
