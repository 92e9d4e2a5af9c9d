# The host side: register decoding, plugin loading, the encoder simulator and the CLI.

add_library(edgestamp_runtime STATIC
  src/card_config.cpp
  src/config_node.cpp
  src/csv_reader.cpp
  src/estimator_spec.cpp
  src/event_log.cpp
  src/host_status.cpp
  src/plugin_loader.cpp
  src/register_decoder.cpp
  src/replay_card.cpp
  src/simulated_card.cpp
)
add_library(edgestamp::runtime ALIAS edgestamp_runtime)
target_include_directories(edgestamp_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(edgestamp_runtime
  PUBLIC edgestamp::interface edgestamp_sim yaml-cpp
  PRIVATE ${CMAKE_DL_LIBS})
edgestamp_set_warnings(edgestamp_runtime)

# Motion profiles and an encoder that turns them into exactly timed events.
add_library(edgestamp_sim STATIC
  sim/encoder_model.cpp
  sim/encoder_simulator.cpp
  sim/motion_profile.cpp
  sim/trapezoidal_move_profile.cpp
)
add_library(edgestamp::sim ALIAS edgestamp_sim)
target_include_directories(edgestamp_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sim/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# edgestamp::Error (header-only) for configuration errors, which callers catch.
target_include_directories(edgestamp_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgestamp_sim PUBLIC edgestamp::interface)
edgestamp_set_warnings(edgestamp_sim)

# `edgestamp compare`: scenarios, sweeps, references, metrics and reports.
add_library(edgestamp_compare STATIC
  compare/compare_config.cpp
  compare/compare_report.cpp
  compare/compare_runner.cpp
  compare/paper_reference.cpp
  compare/ranking.cpp
  compare/report_io.cpp
  compare/tuning.cpp
)
target_include_directories(edgestamp_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/compare)
target_link_libraries(edgestamp_compare PUBLIC edgestamp_runtime)
edgestamp_set_warnings(edgestamp_compare)

# The DDS nodes: card, estimator host, monitor, on Fast DDS with the generated wire types.
add_library(edgestamp_dds STATIC
  dds/axis_pipeline.cpp
  dds/card_node.cpp
  dds/dds_context.cpp
  dds/dds_settings.cpp
  dds/frames.cpp
  dds/estimate_monitor.cpp
  dds/shm_zombies.cpp
  dds/estimator_host.cpp
  dds/latency_bench.cpp
  dds/runtime_config.cpp
  dds/scale_bench.cpp
)
target_include_directories(edgestamp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dds)
target_link_libraries(edgestamp_dds PUBLIC edgestamp_compare edgestamp_runtime edgestamp_idl)
edgestamp_set_warnings(edgestamp_dds)

add_executable(edgestamp
  cli/main.cpp
  cli/compare_command.cpp
  cli/demo_command.cpp
  cli/latency_command.cpp
  cli/node_commands.cpp
  cli/plugins_command.cpp
  cli/real_time.cpp
  cli/scale_command.cpp
  cli/stop_signal.cpp
)
target_link_libraries(edgestamp PRIVATE edgestamp_dds edgestamp_compare edgestamp_runtime
                      edgestamp_sim CLI11::CLI11)
edgestamp_set_warnings(edgestamp)
# The CLI finds the plugin next to itself (../lib), in the build tree and when installed.
add_dependencies(edgestamp edgestamp_estimators)
# ... and the plot scripts in ../share/edgestamp (plot_compare.py imports plot_suite.py).
foreach(script plot_compare.py plot_suite.py)
  configure_file(${PROJECT_SOURCE_DIR}/scripts/${script}
                 ${PROJECT_BINARY_DIR}/share/edgestamp/${script} COPYONLY)
endforeach()
