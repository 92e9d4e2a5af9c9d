# The host side: register decoding, plugin loading, the encoder simulator and the CLI.

add_library(edgestamp_runtime STATIC
  src/estimator_spec.cpp
  src/plugin_loader.cpp
  src/register_decoder.cpp
)
add_library(edgestamp::runtime ALIAS edgestamp_runtime)
target_include_directories(edgestamp_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgestamp_runtime PUBLIC edgestamp::interface PRIVATE ${CMAKE_DL_LIBS})
edgestamp_set_warnings(edgestamp_runtime)

# Motion profiles and an encoder that turns them into exactly timed events.
add_library(edgestamp_sim STATIC
  sim/encoder_simulator.cpp
  sim/motion_profile.cpp
)
add_library(edgestamp::sim ALIAS edgestamp_sim)
target_include_directories(edgestamp_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/include)
target_link_libraries(edgestamp_sim PUBLIC edgestamp::interface)
edgestamp_set_warnings(edgestamp_sim)

add_executable(edgestamp
  cli/main.cpp
  cli/demo_command.cpp
  cli/plugins_command.cpp
)
target_link_libraries(edgestamp PRIVATE edgestamp_runtime edgestamp_sim CLI11::CLI11)
edgestamp_set_warnings(edgestamp)
# The CLI finds the plugin next to itself (../lib), in the build tree and when installed.
add_dependencies(edgestamp edgestamp_estimators)
