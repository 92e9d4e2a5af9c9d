include(GoogleTest)

# Test plugins for the loader: a shared library without the entry point, and a plugin that
# reports another ABI version. Built as their own libraries, as ros2_control does.
add_library(edgestamp_test_not_a_plugin MODULE fixtures/not_a_plugin.cpp)
add_library(edgestamp_test_wrong_abi MODULE fixtures/wrong_abi_plugin.cpp)
add_library(edgestamp_test_abi1 MODULE fixtures/abi1_plugin.cpp)
target_link_libraries(edgestamp_test_wrong_abi PRIVATE edgestamp::interface)
# Card drivers for the host's checks: one with every misbehaviour behind a `mode` parameter,
# and the same built for another card ABI.
add_library(edgestamp_test_card_driver MODULE fixtures/card_fixture_driver.cpp)
add_library(edgestamp_test_card_abi99 MODULE fixtures/card_fixture_driver.cpp)
target_compile_definitions(edgestamp_test_card_abi99 PRIVATE FIXTURE_CARD_ABI=99u)
foreach(fixture edgestamp_test_card_driver edgestamp_test_card_abi99)
  target_link_libraries(${fixture} PRIVATE edgestamp::interface)
  set_target_properties(${fixture} PROPERTIES CXX_VISIBILITY_PRESET hidden)
endforeach()
foreach(fixture edgestamp_test_not_a_plugin edgestamp_test_wrong_abi edgestamp_test_abi1
        edgestamp_test_card_driver edgestamp_test_card_abi99)
  set_target_properties(${fixture} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
endforeach()

# Shared test helpers: exact event streams from analytic trajectories.
add_library(edgestamp_test_support STATIC support/trajectory_events.cpp)
target_include_directories(edgestamp_test_support PUBLIC support)
target_link_libraries(edgestamp_test_support PUBLIC edgestamp::interface edgestamp::sim)
edgestamp_set_warnings(edgestamp_test_support)

# edgestamp_add_test(name [SERIAL] sources... [LIBS layers...]): SERIAL tests run alone
# (RUN_SERIAL). Every test sees the strategies and the plugin's internal headers (tests may
# compare against them) and the internal headers of the layers it links.
function(edgestamp_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "SERIAL" "" "LIBS")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE edgestamp_strategies edgestamp::core ${arg_LIBS}
                        edgestamp_test_support Eigen3::Eigen GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src
                             ${PROJECT_SOURCE_DIR}/plugin/internal)
  foreach(lib IN LISTS arg_LIBS)
    get_target_property(internal ${lib} INCLUDE_DIRECTORIES)
    list(FILTER internal INCLUDE REGEX "/src$")
    target_include_directories(${name} PRIVATE ${internal})
  endforeach()
  target_compile_definitions(${name} PRIVATE
    EDGESTAMP_PLUGIN_PATH="$<TARGET_FILE:edgestamp_estimators>"
    EDGESTAMP_TEST_NOT_A_PLUGIN="$<TARGET_FILE:edgestamp_test_not_a_plugin>"
    EDGESTAMP_TEST_WRONG_ABI="$<TARGET_FILE:edgestamp_test_wrong_abi>"
    EDGESTAMP_TEST_ABI1="$<TARGET_FILE:edgestamp_test_abi1>"
    EDGESTAMP_TEST_CARD_DRIVER="$<TARGET_FILE:edgestamp_test_card_driver>"
    EDGESTAMP_TEST_CARD_ABI99="$<TARGET_FILE:edgestamp_test_card_abi99>"
    EDGESTAMP_CARD_LINUX_COUNTER="$<TARGET_FILE:edgestamp_card_linux_counter>"
    EDGESTAMP_CLI_PATH="$<TARGET_FILE:edgestamp>"
    EDGESTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} edgestamp_estimators edgestamp_test_not_a_plugin
                   edgestamp_test_wrong_abi edgestamp_test_abi1 edgestamp_test_card_driver
                   edgestamp_test_card_abi99 edgestamp_card_linux_counter edgestamp)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  edgestamp_set_warnings(${name})
  # A hang (a Fast DDS deadlock) fails its test in 5 min instead of ctest's default 25.
  if(arg_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

# tests/<layer>/ mirrors the layers; one binary per layer.
edgestamp_add_test(test_plugin
  plugin/test_auto_skip.cpp
  plugin/test_calibration.cpp
  plugin/test_edge_calibration_fit.cpp
  plugin/test_edge_kalman.cpp
  plugin/test_edge_time.cpp
  plugin/test_event_window.cpp
  plugin/test_naive_difference.cpp
  plugin/test_parameters.cpp
  plugin/test_pll.cpp
  plugin/test_pll_bounds.cpp
  plugin/test_polynomial_fit.cpp
  plugin/test_sliding_fit.cpp
  plugin/test_time_stamping.cpp
)
# Allocation counting replaces malloc for the whole process: its own binary.
edgestamp_add_test(test_realtime plugin/test_no_allocation.cpp
  LIBS edgestamp::sim edgestamp_allocation_counter)
edgestamp_add_test(test_core
  core/test_card_driver.cpp
  core/test_estimator_spec.cpp
  core/test_learned_state.cpp
  core/test_learned_state_envelope.cpp
  core/test_percentile.cpp
  core/test_plugin_loader.cpp
  core/test_register_decoder.cpp
)
edgestamp_add_test(test_sim
  sim/test_encoder_errors.cpp
  sim/test_wider_errors.cpp
  sim/test_encoder_simulator.cpp
  sim/test_motion_profiles.cpp
  sim/test_replay_card.cpp
  LIBS edgestamp::sim)
edgestamp_add_test(test_config config/test_axis_estimators.cpp config/test_bad_input_events.cpp
  config/test_config_files.cpp config/test_driver_card_config.cpp config/test_names_and_limits.cpp
  config/test_ros2_naming.cpp
  LIBS edgestamp::compare)
edgestamp_add_test(test_compare
  compare/test_compare.cpp
  compare/test_estimator_plugins.cpp
  compare/test_golden.cpp
  compare/test_learned_tables.cpp
  compare/test_paper_experiment.cpp
  compare/test_paper_reference.cpp
  compare/test_ranking.cpp
  compare/test_suite.cpp
  LIBS edgestamp::compare)
edgestamp_add_test(test_dds
  dds/test_axis_pipeline.cpp
  dds/test_driver_cards.cpp
  dds/test_bad_input_batches.cpp
  dds/test_dds_nodes.cpp
  dds/test_frames.cpp
  dds/test_frame_codec.cpp
  dds/test_latency_window.cpp
  dds/test_low_latency.cpp
  dds/test_per_axis.cpp
  dds/test_recording_writer.cpp
  dds/test_ros2_naming.cpp
  dds/test_shm_zombies.cpp
  dds/test_stale.cpp
  LIBS edgestamp::dds edgestamp::compare)
# Real-time runs that want the machine to themselves.
edgestamp_add_test(test_node_processes SERIAL dds/test_node_processes.cpp dds/test_faults.cpp
  dds/test_late.cpp dds/test_driver_hang.cpp dds/test_record.cpp
  LIBS edgestamp::dds edgestamp::compare)
edgestamp_add_test(test_benchmarks benchmarks/test_latency_bench.cpp
  LIBS edgestamp::dds_benchmarks)
edgestamp_add_test(test_benchmarks_scale SERIAL benchmarks/test_scale_bench.cpp
  LIBS edgestamp::dds_benchmarks)
edgestamp_add_test(test_cli cli/test_cli.cpp cli/test_bad_input_config.cpp
  cli/test_learned_state_cli.cpp cli/test_cli_conventions.cpp cli/test_config_overrides.cpp
  cli/test_output_formats.cpp
  LIBS edgestamp::dds)

# Card drivers, through their C entry point only (dlopen of the built module, as the card node
# loads them): they link no layer, so this binary builds without the rest of the project.
add_executable(test_drivers
  drivers/test_linux_counter_driver.cpp
  drivers/test_linux_counter_live.cpp
  drivers/test_linux_counter_streams.cpp
)
# The allocation counter replaces malloc in the whole binary: read() must not allocate.
target_link_libraries(test_drivers PRIVATE edgestamp::interface edgestamp_allocation_counter
                      GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(test_drivers PRIVATE
  EDGESTAMP_CARD_LINUX_COUNTER="$<TARGET_FILE:edgestamp_card_linux_counter>")
add_dependencies(test_drivers edgestamp_card_linux_counter)
set_target_properties(test_drivers PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
edgestamp_set_warnings(test_drivers)
gtest_discover_tests(test_drivers DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The plugin's dynamic symbol table holds the entry point and nothing else of ours.
add_test(NAME PluginExportsOnlyTheEntryPoint
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-plugin-symbols
                 $<TARGET_FILE:edgestamp_estimators>)
# The package's post-build check (cmake/EdgestampPluginKit.cmake run as a script) refuses a
# library whose exports are not exactly the entry point: the ABI 1 fixture exports another.
add_test(NAME PluginKit.TheSymbolCheckRefusesALibraryExportingAnotherSymbol
         COMMAND ${CMAKE_COMMAND} -DEDGESTAMP_CHECK_LIBRARY=$<TARGET_FILE:edgestamp_test_abi1>
                 -DEDGESTAMP_CHECK_ENTRY_POINT=edgestamp_plugin_v2 -DEDGESTAMP_NM=${CMAKE_NM}
                 -P ${PROJECT_SOURCE_DIR}/cmake/EdgestampPluginKit.cmake)
set_tests_properties(PluginKit.TheSymbolCheckRefusesALibraryExportingAnotherSymbol PROPERTIES
  PASS_REGULAR_EXPRESSION "exactly[ \n]+edgestamp_plugin_v2,[ \n]+it[ \n]+exports:[ \n]+edgestamp_plugin_v1")

# The installed package, used as a third party would: install, then build examples/ against it.
add_test(NAME InstalledPackageBuildsEmbedExample
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
                 -P ${PROJECT_SOURCE_DIR}/tests/install/build_examples.cmake)
# Serial: it compiles four projects (50 s under the sanitizers), which starved the real-time
# DDS tests running beside it on a 2-core machine.
set_tests_properties(InstalledPackageBuildsEmbedExample PROPERTIES TIMEOUT 300 LABELS install
                     RUN_SERIAL TRUE)
if(EDGESTAMP_SANITIZER_FLAGS)
  # The examples link the installed, instrumented static libraries: they need the same
  # sanitizer runtime. CMake takes CXXFLAGS/LDFLAGS from the environment on first configure.
  list(JOIN EDGESTAMP_SANITIZER_FLAGS " " sanitizer_flags)
  set_property(TEST InstalledPackageBuildsEmbedExample APPEND PROPERTY ENVIRONMENT
               "CXXFLAGS=${sanitizer_flags}" "LDFLAGS=${sanitizer_flags}")
endif()

# Card, host and controller on three "machines": network namespaces on a bridge, each with its
# own /dev/shm, UDP only, discovery by unicast initial peers; every estimate must arrive in
# order. Needs root and iproute2; skipped (exit 77) otherwise.
add_test(NAME MultiHostOverNetworkNamespaces
         COMMAND ${PROJECT_SOURCE_DIR}/tests/netns/multi_host.sh
                 $<TARGET_FILE:edgestamp> $<TARGET_FILE:edgestamp_estimators> peers 3)
set_tests_properties(MultiHostOverNetworkNamespaces PROPERTIES
                     RUN_SERIAL TRUE SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS netns)
# The same three machines, discovery through a Fast DDS discovery server instead
# (dds.transport: xml with examples/deployment/discovery_server_client.xml).
add_test(NAME MultiHostThroughDiscoveryServer
         COMMAND ${PROJECT_SOURCE_DIR}/tests/netns/multi_host.sh
                 $<TARGET_FILE:edgestamp> $<TARGET_FILE:edgestamp_estimators> server 3)
set_tests_properties(MultiHostThroughDiscoveryServer PROPERTIES
                     RUN_SERIAL TRUE SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS netns)

# The layers of docs/architecture.md against the real target graph and includes.
find_program(EDGESTAMP_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME Architecture.LayersHaveOneWayDependencies
         COMMAND ${EDGESTAMP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
                 ${PROJECT_SOURCE_DIR}/docs/architecture.md
                 ${PROJECT_BINARY_DIR}/architecture/targets.txt ${PROJECT_SOURCE_DIR})
add_test(NAME Architecture.CheckFindsViolations
         COMMAND ${EDGESTAMP_PYTHON} -m unittest -v test_check_layers
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/architecture)

# The Python package (python/edgestamp, docs/python.md) on this build's plugin and CLI: its
# estimates equal compare's traces, its refusals the CLI's lines. Under ASan (g++) the
# instrumented plugin needs the ASan runtime first in the uninstrumented python3: preloaded,
# with libstdc++ (a C program has none at start-up, and ASan's __cxa_throw interceptor then
# fails its CHECK at the plugin's first exception), and leak checking off (CPython's own
# allocations at exit are not ours; the C++ suite checks the plugin's). Other sanitizer builds
# (clang's fuzz build, TSan) do not run it.
if(NOT EDGESTAMP_SANITIZER_FLAGS OR
   (CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND EDGESTAMP_SANITIZE MATCHES "address"))
  add_test(NAME Python.Pytest
           COMMAND ${EDGESTAMP_PYTHON} -m pytest tests/python -q -p no:cacheprovider
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Python.Pytest PROPERTIES TIMEOUT 300 LABELS python ENVIRONMENT
    "EDGESTAMP_PLUGIN=$<TARGET_FILE:edgestamp_estimators>;EDGESTAMP_CLI=$<TARGET_FILE:edgestamp>;EDGESTAMP_TEST_NOT_A_PLUGIN=$<TARGET_FILE:edgestamp_test_not_a_plugin>;EDGESTAMP_TEST_WRONG_ABI=$<TARGET_FILE:edgestamp_test_wrong_abi>;EDGESTAMP_TEST_ABI1=$<TARGET_FILE:edgestamp_test_abi1>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  if(EDGESTAMP_SANITIZER_FLAGS)
    foreach(runtime libasan.so libstdc++.so.6)
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime}
                      OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
      file(REAL_PATH "${path}" path)
      list(APPEND edgestamp_python_preload "${path}")
    endforeach()
    list(JOIN edgestamp_python_preload " " edgestamp_python_preload)
    set_property(TEST Python.Pytest APPEND PROPERTY ENVIRONMENT
                 "LD_PRELOAD=${edgestamp_python_preload}"
                 "ASAN_OPTIONS=detect_leaks=0:new_delete_type_mismatch=0")
  endif()
endif()

# dds.naming ros2: the ROS 2 messages against the native types, and a Cyclone DDS reader.
add_subdirectory(ros2)
