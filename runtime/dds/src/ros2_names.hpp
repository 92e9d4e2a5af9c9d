// The names a topic and its type have on the wire, in each dds.naming: the native ones, and
// those of ROS 2's rmw layers (rmw_fastrtps, rmw_cyclonedds) for the messages of the
// ros2/edgestamp_msgs package (docs/ros2.md).
#pragma once

#include <string>

#include "edgestamp/config/dds_settings.hpp"
#include "edgestamp/dds/dds_context.hpp"

namespace edgestamp {

// <prefix><suffix> (native), rt/<prefix><suffix> (ros2: ROS 2's topic /<prefix><suffix>).
std::string topic_name(const DdsSettings& settings, TopicKind topic);

// The ROS 2 type name of a topic's message, as rosidl_typesupport_fastrtps and rmw_cyclonedds
// register it: edgestamp_msgs::msg::dds_::Estimate_ for edgestamp_msgs/msg/Estimate.
const char* ros2_type_name(TopicKind topic);

}  // namespace edgestamp
