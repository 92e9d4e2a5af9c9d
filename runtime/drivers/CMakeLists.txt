# Counter-card drivers: loadable modules of the card ABI (plugin/include/edgestamp/card_abi.h),
# each exporting edgestamp_card_v1 and nothing else. They use only the interface headers, the
# C/C++ standard library and POSIX, never a layer of the runtime: a driver is what a third
# party would write, built in the tree.

# edgestamp_add_bundled_card_driver(NAME SOURCES...): a driver shipped with edgestamp, built
# by the kit a third party uses (cmake/EdgestampPluginKit.cmake: MODULE, hidden visibility,
# edgestamp_card_v1 its only export, checked after the build), as edgestamp_card_NAME in lib/
# next to the estimator plugin, and installed beside it (lib/<multiarch>/edgestamp).
function(edgestamp_add_bundled_card_driver name)
  set(target edgestamp_card_${name})
  edgestamp_add_card_driver(${target} SOURCES ${ARGN})
  target_compile_definitions(${target} PRIVATE EDGESTAMP_DRIVER_VERSION="${PROJECT_VERSION}")
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  edgestamp_set_warnings(${target})
  install(TARGETS ${target} LIBRARY DESTINATION ${edgestamp_install_plugindir})
endfunction()

# The Linux kernel's Generic Counter character device (/dev/counterN), or a byte stream of
# its struct counter_event records recorded in a FIFO or a file (docs/plugins.md).
edgestamp_add_bundled_card_driver(linux_counter
  linux_counter/counter_card.cpp
  linux_counter/event_stream.cpp
  linux_counter/settings.cpp
)
