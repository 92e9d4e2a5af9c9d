<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edgestamp_msgs</name>
  <version>0.1.0</version>
  <description>
    The messages edgestamp publishes with dds.naming: ros2 (encoder event batches, velocity and
    acceleration estimates, simulator truth, and their per-period frames), wire-identical to
    edgestamp's own DDS types, so that ROS 2 nodes subscribe to them directly.
  </description>
  <maintainer email="edgestamp@example.invalid">edgestamp maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
