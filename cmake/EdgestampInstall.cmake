# Install rules and the exported CMake package (find_package(edgestamp)).
#
# The install tree mirrors the build tree, because the CLI finds its plugin at ../lib and its
# plot script at ../share/edgestamp relative to itself. GNUInstallDirs would pick
# lib/<multiarch> for a /usr prefix and break that, so the destinations are fixed here.
set(edgestamp_install_bindir bin)
set(edgestamp_install_libdir lib)
set(edgestamp_install_includedir include)
set(edgestamp_install_datadir share/edgestamp)
set(edgestamp_install_cmakedir ${edgestamp_install_libdir}/cmake/edgestamp)

# The targets' INSTALL_INTERFACE include paths were written with CMAKE_INSTALL_INCLUDEDIR;
# if that was overridden, the exported targets would point away from the installed headers.
if(NOT CMAKE_INSTALL_INCLUDEDIR STREQUAL edgestamp_install_includedir)
  message(FATAL_ERROR "edgestamp installs its headers to '${edgestamp_install_includedir}'; "
                      "CMAKE_INSTALL_INCLUDEDIR='${CMAKE_INSTALL_INCLUDEDIR}' is not supported")
endif()

# The application and its plugin. The plugin is loaded by path, never linked, so it is not
# part of the export set; edgestampConfig.cmake hands out its location as edgestamp_PLUGIN.
install(TARGETS edgestamp RUNTIME DESTINATION ${edgestamp_install_bindir})
install(TARGETS edgestamp_estimators LIBRARY DESTINATION ${edgestamp_install_libdir})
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
install(TARGETS edgestamp_interface edgestamp_core edgestamp_sim edgestamp_config
                edgestamp_runtime edgestamp_idl
        EXPORT edgestampTargets
        ARCHIVE DESTINATION ${edgestamp_install_libdir})

# The C ABIs (estimator plugins, and card drivers once card_abi.h exists) and the C++ view.
set(edgestamp_public_abi_headers
    ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/plugin_abi.h
    ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/estimator.hpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/card_abi.h)
  list(APPEND edgestamp_public_abi_headers ${PROJECT_SOURCE_DIR}/plugin/include/edgestamp/card_abi.h)
endif()
install(FILES ${edgestamp_public_abi_headers} DESTINATION ${edgestamp_install_includedir}/edgestamp)
foreach(layer core sim config)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/${layer}/include/edgestamp/${layer}
          DESTINATION ${edgestamp_install_includedir}/edgestamp
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
# Generated at build time, so taken from the target rather than a fixed list: another .idl
# added to edgestamp_idl is installed without touching this file.
get_target_property(edgestamp_idl_sources edgestamp_idl SOURCES)
list(FILTER edgestamp_idl_sources INCLUDE REGEX "\\.h$")
install(FILES ${edgestamp_idl_sources} DESTINATION ${edgestamp_install_includedir}/edgestamp/msg)

install(EXPORT edgestampTargets
        NAMESPACE edgestamp::
        DESTINATION ${edgestamp_install_cmakedir})

include(CMakePackageConfigHelpers)
set(edgestamp_plugin_file
    ${edgestamp_install_libdir}/${CMAKE_SHARED_MODULE_PREFIX}edgestamp_estimators${CMAKE_SHARED_MODULE_SUFFIX})
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/edgestampConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/edgestampConfig.cmake
  INSTALL_DESTINATION ${edgestamp_install_cmakedir}
  PATH_VARS edgestamp_plugin_file)
# The plugin ABI carries its own version check; SameMajorVersion covers the C++ libraries.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/edgestampConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/edgestampConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/edgestampConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/EdgestampPluginKit.cmake
        DESTINATION ${edgestamp_install_cmakedir})

# For builds without CMake: a plugin or driver needs only the headers (pkg-config --cflags
# edgestamp); the .pc file finds the prefix relative to itself, as the CMake package does.
configure_file(${PROJECT_SOURCE_DIR}/cmake/edgestamp.pc.in ${PROJECT_BINARY_DIR}/edgestamp.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/edgestamp.pc
        DESTINATION ${edgestamp_install_libdir}/pkgconfig)
