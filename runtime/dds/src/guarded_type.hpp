// A generated TopicDataType whose deserialize never throws, and whose frames take the direct
// codec of frame_codec.hpp.
#pragma once

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <functional>
#include <type_traits>

#include "edgestamp/msg/edgestamp_typesPubSubTypes.h"
#include "frame_codec.hpp"

namespace edgestamp {

// The message type of the generated types frame_codec.hpp reads and writes (void: none).
template <typename Generated>
struct FrameOf {
  using type = void;
};
template <>
struct FrameOf<msg::EncoderEventFramePubSubType> {
  using type = msg::EncoderEventFrame;
};
template <>
struct FrameOf<msg::EstimateFramePubSubType> {
  using type = msg::EstimateFrame;
};

// fastddsgen 2.3's deserialize catches only NotEnoughMemoryException: a payload with another
// encapsulation (XCDR2 from another vendor) or a corrupt length throws BadParamException
// through Fast DDS's take into the listener thread, and the node terminates. A sample that
// does not deserialize is refused instead, as Fast DDS does when deserialize returns false.
template <typename Generated>
class Guarded : public Generated {
  using Frame = typename FrameOf<Generated>::type;

 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if constexpr (!std::is_void_v<Frame>) {
      switch (frame_codec::deserialize(*payload, *static_cast<Frame*>(data))) {
        case frame_codec::Read::kDone:
          payload->encapsulation = CDR_LE;
          return true;
        case frame_codec::Read::kTooShort:
          return false;
        case frame_codec::Read::kNotHandled:
          break;
      }
    }
    try {
      return Generated::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    if constexpr (!std::is_void_v<Frame>) {
      if (frame_codec::serialize(*static_cast<const Frame*>(data), *payload)) return true;
    }
    return Generated::serialize(data, payload);
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    if constexpr (!std::is_void_v<Frame>) {
      return [data]() { return frame_codec::serialized_size(*static_cast<const Frame*>(data)); };
    }
    return Generated::getSerializedSizeProvider(data);
  }
};

}  // namespace edgestamp
