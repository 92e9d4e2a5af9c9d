# ROS 2 on the wire (dds.naming: ros2, docs/ros2.md). No ROS 2 here: the ROS 2 messages of
# ros2/edgestamp_msgs are checked against the native IDL, and read by another vendor's DDS.
set(ros2_msg_dir ${PROJECT_SOURCE_DIR}/ros2/edgestamp_msgs/msg)

# Every message has the members, types, array sizes and bounds of its native struct: the same
# XCDR1 bytes for the same values. Needs only python3.
add_test(NAME Ros2Msgs.TheMessagesAreWireIdenticalToTheNativeTypes
         COMMAND ${EDGESTAMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dds_idl.py --check
                 ${PROJECT_SOURCE_DIR}/idl/edgestamp_types.idl ${ros2_msg_dir})

set(cyclone_test Ros2Wire.ACycloneDdsReaderOfTheRos2MessageGetsTheEstimatesBitForBit)
find_package(CycloneDDS CONFIG QUIET)
# Debian's package exports no idlc target: the compiler is cyclonedds-tools' /usr/bin/idlc.
find_program(EDGESTAMP_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT EDGESTAMP_IDLC)
  # Said, not hidden: ctest shows the test as skipped, with the reason in its output.
  message(STATUS "Cyclone DDS not found: ${cyclone_test} is skipped "
                 "(apt-get install cyclonedds-dev cyclonedds-tools, or scripts/deps)")
  add_test(NAME ${cyclone_test}
           COMMAND sh -c "echo 'SKIPPED: needs Cyclone DDS: cyclonedds-dev cyclonedds-tools (scripts/deps)'; exit 77")
  set_tests_properties(${cyclone_test} PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()

# The DDS types ROS 2 registers for the messages (module dds_, Estimate_: what
# rosidl_generator_dds_idl makes of msg/*.idl), then idlc's C for them.
file(GLOB ros2_msg_idl CONFIGURE_DEPENDS ${ros2_msg_dir}/*.idl)
set(cyclone_out ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${cyclone_out}/edgestamp_msgs_dds.idl
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_out}
  COMMAND ${EDGESTAMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dds_idl.py
          ${cyclone_out}/edgestamp_msgs_dds.idl ${ros2_msg_dir}
  DEPENDS ${ros2_msg_idl} ${CMAKE_CURRENT_SOURCE_DIR}/dds_idl.py
  COMMENT "dds_idl.py ros2/edgestamp_msgs/msg"
  VERBATIM)
add_custom_command(
  OUTPUT ${cyclone_out}/edgestamp_msgs_dds.c ${cyclone_out}/edgestamp_msgs_dds.h
  # -x final: rosidl's types are final (XCDR1 plain CDR), idlc's default said explicitly.
  COMMAND ${EDGESTAMP_IDLC} -x final -o${cyclone_out} ${cyclone_out}/edgestamp_msgs_dds.idl
  DEPENDS ${cyclone_out}/edgestamp_msgs_dds.idl
  COMMENT "idlc edgestamp_msgs_dds.idl"
  VERBATIM)
# Generated code: no project warnings applied to it.
add_library(edgestamp_test_cyclone_msgs STATIC ${cyclone_out}/edgestamp_msgs_dds.c)
target_include_directories(edgestamp_test_cyclone_msgs PUBLIC ${cyclone_out})
target_link_libraries(edgestamp_test_cyclone_msgs PUBLIC CycloneDDS::ddsc)

add_executable(edgestamp_test_cyclone_reader cyclone_reader.c)
target_link_libraries(edgestamp_test_cyclone_reader PRIVATE edgestamp_test_cyclone_msgs)
set_target_properties(edgestamp_test_cyclone_reader PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
edgestamp_set_warnings(edgestamp_test_cyclone_reader)

# Card, host and reader as processes at 1 kHz for 2 s: serial, as the other process tests.
edgestamp_add_test(test_ros2 SERIAL test_ros2_wire.cpp LIBS edgestamp::dds edgestamp::compare)
target_compile_definitions(test_ros2 PRIVATE
  EDGESTAMP_CYCLONE_READER="$<TARGET_FILE:edgestamp_test_cyclone_reader>")
add_dependencies(test_ros2 edgestamp_test_cyclone_reader)
