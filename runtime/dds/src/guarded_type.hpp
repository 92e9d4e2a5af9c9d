// A generated TopicDataType whose deserialize never throws.
#pragma once

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace edgestamp {

// fastddsgen 2.3's deserialize catches only NotEnoughMemoryException: a payload with another
// encapsulation (XCDR2 from another vendor) or a corrupt length throws BadParamException
// through Fast DDS's take into the listener thread, and the node terminates. A sample that
// does not deserialize is refused instead, as Fast DDS does when deserialize returns false.
template <typename Generated>
class Guarded : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

}  // namespace edgestamp
