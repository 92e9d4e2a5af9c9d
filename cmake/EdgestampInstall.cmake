# Install rules and the exported CMake package (find_package(edgestamp [COMPONENTS dds])).
# The destinations and the executable's relative paths are in cmake/EdgestampLayout.cmake.

# The application and its plugin. The plugin is loaded by path, never linked, so it is not
# part of the export set; edgestampConfig.cmake hands out its location as edgestamp_PLUGIN.
install(TARGETS edgestamp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS edgestamp_estimators LIBRARY DESTINATION ${edgestamp_install_plugindir})
install(PROGRAMS ${PROJECT_BINARY_DIR}/share/edgestamp/plot_compare.py
                 ${PROJECT_BINARY_DIR}/share/edgestamp/plot_suite.py
        DESTINATION ${edgestamp_install_datadir})

# The libraries a host application embeds: the lower layers (docs/architecture.md).
# edgestamp_strategies stays internal: hosts reach the strategies through the plugin only,
# which is what keeps the ABI boundary real. compare, dds and the benchmarks are the
# application's, not an API. edgestamp::runtime, the name before the layers, stays as all of
# core, sim and config.
add_library(edgestamp_runtime INTERFACE)
target_link_libraries(edgestamp_runtime INTERFACE edgestamp_core edgestamp_sim edgestamp_config)
set_target_properties(edgestamp_interface PROPERTIES EXPORT_NAME interface)
foreach(layer core sim config runtime idl)
  set_target_properties(edgestamp_${layer} PROPERTIES EXPORT_NAME ${layer})
endforeach()
# Two export sets: the estimators' side needs no Fast DDS; the wire types (edgestamp::idl,
# fastddsgen's code) are the `dds` component, which brings Fast DDS in.
install(TARGETS edgestamp_interface edgestamp_core edgestamp_sim edgestamp_config
                edgestamp_runtime
        EXPORT edgestampTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS edgestamp_idl
        EXPORT edgestampDdsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The C ABIs (estimator plugins, and card drivers once card_abi.h exists) and the C++ view.
set(edgestamp_public_abi_headers
    ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/plugin_abi.h
    ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/estimator.hpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/card_abi.h)
  list(APPEND edgestamp_public_abi_headers ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/card_abi.h)
endif()
install(FILES ${edgestamp_public_abi_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/edgestamp)
foreach(layer core sim config)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/${layer}/include/edgestamp/${layer}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/edgestamp
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
# Generated at build time, so taken from the target rather than a fixed list: another .idl
# added to edgestamp_idl is installed without touching this file.
get_target_property(edgestamp_idl_sources edgestamp_idl SOURCES)
list(FILTER edgestamp_idl_sources INCLUDE REGEX "\\.h$")
install(FILES ${edgestamp_idl_sources} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/edgestamp/msg)

install(EXPORT edgestampTargets
        NAMESPACE edgestamp::
        DESTINATION ${edgestamp_install_cmakedir})
install(EXPORT edgestampDdsTargets
        NAMESPACE edgestamp::
        DESTINATION ${edgestamp_install_cmakedir})

include(CMakePackageConfigHelpers)
set(edgestamp_plugin_file
    ${edgestamp_install_plugindir}/${CMAKE_SHARED_MODULE_PREFIX}edgestamp_estimators${CMAKE_SHARED_MODULE_SUFFIX})
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/edgestampConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/edgestampConfig.cmake
  INSTALL_DESTINATION ${edgestamp_install_cmakedir}
  PATH_VARS edgestamp_plugin_file)
# The plugin and card ABIs carry their own version checks; this covers the C++ libraries.
# While the version is 0.x a minor release may break them, so 0.1 accepts 0.1.z only.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/edgestampConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/edgestampConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/edgestampConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/EdgestampPluginKit.cmake
        DESTINATION ${edgestamp_install_cmakedir})

# For builds without CMake: a plugin or driver needs only the headers (pkg-config --cflags
# edgestamp); the .pc file finds the prefix relative to itself, as the CMake package does.
file(RELATIVE_PATH edgestamp_pc_to_prefix /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" edgestamp_pc_to_prefix "${edgestamp_pc_to_prefix}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/edgestamp.pc.in ${PROJECT_BINARY_DIR}/edgestamp.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/edgestamp.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
