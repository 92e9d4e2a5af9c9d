# The layers above the estimator plugin, each a library of its own with one-way dependencies
# (docs/architecture.md; tests/architecture checks the graph):
#
#   core    errors, the card interface, register decoding, plugin loading, the per-axis chain
#   sim     simulated and replayed counter cards (and the encoder model behind them)
#   config  YAML -> typed settings: cards, estimators, axes, DDS
#   compare `edgestamp compare`: scenarios, sweeps, references, metrics, reports
#   dds     the DDS nodes: card, estimator host, monitor, on Fast DDS
#   cli     the `edgestamp` executable
#
# Each layer's public headers are in <layer>/include/edgestamp/<layer>/; headers in
# <layer>/src/ are internal and never installed.

# edgestamp_add_layer(NAME SOURCES... PUBLIC_LINK libs... PRIVATE_LINK libs...)
function(edgestamp_add_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;PUBLIC_LINK;PRIVATE_LINK")
  add_library(edgestamp_${name} STATIC ${arg_SOURCES})
  add_library(edgestamp::${name} ALIAS edgestamp_${name})
  target_include_directories(edgestamp_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src)
  target_link_libraries(edgestamp_${name} PUBLIC ${arg_PUBLIC_LINK} PRIVATE ${arg_PRIVATE_LINK})
  edgestamp_set_warnings(edgestamp_${name})
endfunction()

edgestamp_add_layer(core
  SOURCES
    core/src/axis_chain.cpp
    core/src/card_driver_library.cpp
    core/src/card_session.cpp
    core/src/in_tree_driver.cpp
    core/src/shared_library.cpp
    core/src/learned_state.cpp
    core/src/csv_reader.cpp
    core/src/elf_check.cpp
    core/src/executable_layout.cpp
    core/src/file_access.cpp
    core/src/estimator_spec.cpp
    core/src/host_status.cpp
    core/src/percentile.cpp
    core/src/plugin_loader.cpp
    core/src/register_decoder.cpp
  PUBLIC_LINK edgestamp::interface
  PRIVATE_LINK ${CMAKE_DL_LIBS})
# The executable's own layout (cmake/EdgestampLayout.cmake), on the one file that uses it.
set_source_files_properties(core/src/executable_layout.cpp PROPERTIES COMPILE_DEFINITIONS
  "EDGESTAMP_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";EDGESTAMP_BIN_TO_PLUGIN_DIR=\"${edgestamp_bin_to_plugindir}\";EDGESTAMP_BIN_TO_DATA_DIR=\"${edgestamp_bin_to_datadir}\"")

edgestamp_add_layer(sim
  SOURCES
    sim/src/encoder_model.cpp
    sim/src/encoder_simulator.cpp
    sim/src/event_log.cpp
    sim/src/motion_profile.cpp
    sim/src/replay_card.cpp
    sim/src/simulated_card.cpp
    sim/src/trapezoidal_move_profile.cpp
  PUBLIC_LINK edgestamp::core)
# The card's register file selects events by the paper's eq. (5), as the plugin's event
# window does: the one implementation is a plugin-internal header, never installed.
target_link_libraries(edgestamp_sim PRIVATE $<BUILD_INTERFACE:edgestamp_skip_window>)

edgestamp_add_layer(config
  SOURCES
    config/src/card_config.cpp
    config/src/config_node.cpp
    config/src/config_overrides.cpp
    config/src/dds_settings.cpp
    config/src/driver_card_config.cpp
    config/src/encoder_identity.cpp
    config/src/estimator_config.cpp
    config/src/runtime_config.cpp
  PUBLIC_LINK edgestamp::sim yaml-cpp)

edgestamp_add_layer(compare
  SOURCES
    compare/src/compare_config.cpp
    compare/src/compare_limits.cpp
    compare/src/compare_report.cpp
    compare/src/compare_runner.cpp
    compare/src/paper_reference.cpp
    compare/src/ranking.cpp
    compare/src/report_io.cpp
    compare/src/tuning.cpp
  PUBLIC_LINK edgestamp::config)

edgestamp_add_layer(dds
  SOURCES
    dds/src/axis_pipeline.cpp
    dds/src/axis_writers.cpp
    dds/src/wire_batch.cpp
    dds/src/card_node.cpp
    dds/src/chain_builder.cpp
    dds/src/dds_context.cpp
    dds/src/reader_thread.cpp
    dds/src/estimate_monitor.cpp
    dds/src/estimator_host.cpp
    dds/src/frames.cpp
    dds/src/frame_codec.cpp
    dds/src/monitor_format.cpp
    dds/src/recorder.cpp
    dds/src/recorder_metadata.cpp
    dds/src/recorder_writer.cpp
    dds/src/ros2_names.cpp
    dds/src/shm_zombies.cpp
  PUBLIC_LINK edgestamp::config edgestamp::idl)

# Card drivers (MODULE libraries of card_abi.h, loaded by path): interface headers only.
add_subdirectory(drivers)

# The cli layer: the executable, after the benchmarks' DDS tools it runs as subcommands.
add_executable(edgestamp
  cli/main.cpp
  cli/compare_command.cpp
  cli/demo_command.cpp
  cli/latency_command.cpp
  cli/node_commands.cpp
  cli/node_reports.cpp
  cli/plugins_command.cpp
  cli/real_time.cpp
  cli/record_command.cpp
  cli/scale_command.cpp
  cli/stop_signal.cpp
)
target_link_libraries(edgestamp PRIVATE edgestamp::compare edgestamp::dds
                      edgestamp::dds_benchmarks CLI11::CLI11)
edgestamp_set_warnings(edgestamp)
# `edgestamp --version` prints the project's version.
target_compile_definitions(edgestamp PRIVATE EDGESTAMP_VERSION="${PROJECT_VERSION}")
# The CLI finds the plugin from its own location (core/executable_layout.hpp): build/lib in
# the build tree, lib/<multiarch>/edgestamp when installed.
add_dependencies(edgestamp edgestamp_estimators)
# ... and the plot scripts in share/edgestamp (plot_compare.py imports plot_suite.py).
foreach(script plot_compare.py plot_suite.py)
  configure_file(${PROJECT_SOURCE_DIR}/scripts/${script}
                 ${PROJECT_BINARY_DIR}/share/edgestamp/${script} COPYONLY)
endforeach()
