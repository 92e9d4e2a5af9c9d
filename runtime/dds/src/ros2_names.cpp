#include "ros2_names.hpp"

#include <array>
#include <cstddef>

namespace edgestamp {

namespace {

constexpr std::array<const char*, kTopicKinds> kTopicSuffix{
    "events", "estimates", "truth", "event_frames", "estimate_frames", "truth_frames"};

// The messages of ros2/edgestamp_msgs/msg/, one per topic kind; the nested ones (RawEvent,
// AxisEvents, ...) travel inside them and have no name on the wire.
constexpr std::array<const char*, kTopicKinds> kRos2TypeName{
    "edgestamp_msgs::msg::dds_::EncoderEventBatch_",
    "edgestamp_msgs::msg::dds_::Estimate_",
    "edgestamp_msgs::msg::dds_::GroundTruth_",
    "edgestamp_msgs::msg::dds_::EncoderEventFrame_",
    "edgestamp_msgs::msg::dds_::EstimateFrame_",
    "edgestamp_msgs::msg::dds_::GroundTruthFrame_"};

}  // namespace

std::string topic_name(const DdsSettings& settings, TopicKind topic) {
  // rmw maps a ROS topic /name to the DDS topic rt/name ("rt": ROS topic).
  const std::string name = settings.topic_prefix + kTopicSuffix[static_cast<std::size_t>(topic)];
  return settings.ros2() ? "rt/" + name : name;
}

const char* ros2_type_name(TopicKind topic) {
  return kRos2TypeName[static_cast<std::size_t>(topic)];
}

}  // namespace edgestamp
