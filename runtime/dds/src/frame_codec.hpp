// The CDR of the per-period frames (EncoderEventFrame, EstimateFrame), written and read
// directly instead of one Fast CDR call per field (issue 18, part 4).
//
// fastddsgen's code makes an out-of-line call, with its own bounds and alignment checks, for
// every field of every axis: at 256 axes that was 9 us to read an event frame, 11 us to write
// the estimate frame and 4 us to size it, about a fifth of the host thread. The bytes are the
// generated code's, bit for bit (XCDR1, the same alignment and padding), so Cyclone DDS, ROS 2
// and older nodes read and write them as before: tests/dds/test_frame_codec.cpp compares
// both ways on random and on mutated frames.
//
// Only little-endian plain CDR on a little-endian machine takes this path; every other
// payload (big-endian, parameter lists, another encapsulation) is left to the generated code,
// which then behaves exactly as before. A payload that is too short fails here exactly when
// it fails there: a read past the end.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>

#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp::frame_codec {

// The serialized size with the 4-byte encapsulation: what serialize() writes.
std::uint32_t serialized_size(const msg::EncoderEventFrame& frame) noexcept;
std::uint32_t serialized_size(const msg::EstimateFrame& frame) noexcept;

// False when the payload's max_size is too small (nothing else can fail).
bool serialize(const msg::EncoderEventFrame& frame,
               eprosima::fastrtps::rtps::SerializedPayload_t& payload) noexcept;
bool serialize(const msg::EstimateFrame& frame,
               eprosima::fastrtps::rtps::SerializedPayload_t& payload) noexcept;

enum class Read {
  kDone,
  kTooShort,   // a read past the payload's end: the generated code refuses it too
  kNotHandled  // not little-endian plain CDR on this machine: use the generated code
};
// Reads into `frame`, reusing its sequences' storage. After kTooShort, `frame` is partly
// overwritten (as after the generated code's failure).
Read deserialize(const eprosima::fastrtps::rtps::SerializedPayload_t& payload,
                 msg::EncoderEventFrame& frame);
Read deserialize(const eprosima::fastrtps::rtps::SerializedPayload_t& payload,
                 msg::EstimateFrame& frame);

}  // namespace edgestamp::frame_codec
