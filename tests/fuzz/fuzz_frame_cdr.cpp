// Bytes as received frame payloads -> the nodes' types (guarded_type.hpp, whose frames take
// frame_codec.hpp) against fastddsgen's own deserialize. The first byte picks the type (even:
// EncoderEventFrame, odd: EstimateFrame), the rest is the payload. A finding: a crash or a
// sanitizer report, a different verdict (one refuses what the other reads), a different
// frame read, or bytes written back that are not the generated code's.
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "frame_codec.hpp"
#include "guarded_type.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

[[noreturn]] void finding(const char* what, std::size_t size) {
  std::fprintf(stderr, "fuzz_frame_cdr: %s (payload of %zu bytes)\n", what, size);
  std::abort();
}

// The generated code's bytes for `frame`, padding zeroed.
template <typename Generated, typename Frame>
std::vector<unsigned char> generated_bytes(Frame& frame, std::size_t size) {
  Generated type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&frame)() + 16);
  std::memset(payload.data, 0, payload.max_size);
  if (!type.serialize(&frame, &payload)) finding("the generated code could not write it", size);
  return {payload.data, payload.data + payload.length};
}

template <typename Generated, typename Frame>
void check(const std::uint8_t* data, std::size_t size) {
  SerializedPayload_t payload(static_cast<std::uint32_t>(size + 1));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  Frame want;
  bool generated = false;
  try {
    Generated type;
    generated = type.deserialize(&payload, &want);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    generated = false;
  }
  Frame got;
  edgestamp::Guarded<Generated> guarded;
  const bool ours = guarded.deserialize(&payload, &got);
  if (ours != generated) finding(ours ? "read what the generated code refuses" : "refused", size);
  if (!ours) return;
  // The same frame, bit for bit (operator== would call two NaNs different): the generated
  // code writes both the same way.
  const std::vector<unsigned char> want_bytes = generated_bytes<Generated>(want, size);
  if (generated_bytes<Generated>(got, size) != want_bytes) finding("a different frame read", size);

  // Written back: the generated code's bytes, in a payload of exactly the size announced.
  const std::uint32_t length = guarded.getSerializedSizeProvider(&got)();
  SerializedPayload_t mine(length);
  std::memset(mine.data, 0, length);
  if (!guarded.serialize(&got, &mine) || mine.length != length) finding("not written", size);
  if (std::vector<unsigned char>(mine.data, mine.data + mine.length) != want_bytes) {
    finding("written bytes differ from the generated code's", size);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] % 2 == 0) {
    check<edgestamp::msg::EncoderEventFramePubSubType, edgestamp::msg::EncoderEventFrame>(data + 1,
                                                                                          size - 1);
  } else {
    check<edgestamp::msg::EstimateFramePubSubType, edgestamp::msg::EstimateFrame>(data + 1,
                                                                                  size - 1);
  }
  return 0;
}
