# ROS 2 interface package of edgestamp's wire types (docs/ros2.md). Built by colcon on a ROS 2
# machine, not by edgestamp's own build: `colcon build --packages-select edgestamp_msgs`.
cmake_minimum_required(VERSION 3.8)
project(edgestamp_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

# The .msg files are the interface; rosidl_adapter turns each into the msg/*.idl beside it (the
# committed .idl files are that output, for DDS vendors' tools and edgestamp's Cyclone test).
# Nested messages first: rosidl resolves them within the package.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/RawEvent.msg"
  "msg/EncoderEventBatch.msg"
  "msg/Estimate.msg"
  "msg/GroundTruth.msg"
  "msg/AxisEvents.msg"
  "msg/EncoderEventFrame.msg"
  "msg/EstimatorName.msg"
  "msg/AxisEstimate.msg"
  "msg/EstimateFrame.msg"
  "msg/AxisTruth.msg"
  "msg/GroundTruthFrame.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
