# Wire types: fastddsgen (2.3, paired with Fast DDS 2.9) generates the C++ types and their
# TopicDataTypes at build time into the build tree; nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(idl ${CMAKE_CURRENT_SOURCE_DIR}/edgestamp_types.idl)
set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/edgestamp/msg)
set(generated
  ${out}/edgestamp_types.cxx ${out}/edgestamp_types.h
  ${out}/edgestamp_typesPubSubTypes.cxx ${out}/edgestamp_typesPubSubTypes.h)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
  COMMAND ${FASTDDSGEN} -replace -d ${out} ${idl}
  DEPENDS ${idl}
  COMMENT "fastddsgen edgestamp_types.idl"
  VERBATIM)

add_library(edgestamp_idl STATIC ${generated})
add_library(edgestamp::idl ALIAS edgestamp_idl)
target_include_directories(edgestamp_idl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgestamp_idl PUBLIC fastrtps fastcdr)
# Generated code: no project warnings applied to it.
