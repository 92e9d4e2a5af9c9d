# Measurements, never part of ctest's pass/fail.
#
# dds/: `edgestamp latency` (end-to-end DDS latency, pipeline against a raw relay in the same
# run) and `edgestamp scale` (the largest axis count one host carries). Built always: they
# are subcommands of the CLI. Their reports are JSON through nlohmann::json (header-only).
# GLOBAL: the tests that parse the reports see it through the PUBLIC link below.
find_package(nlohmann_json 3 REQUIRED GLOBAL)
add_library(edgestamp_dds_benchmarks STATIC dds/demo_config.cpp dds/latency_bench.cpp
                                            dds/report_json.cpp dds/scale_bench.cpp)
add_library(edgestamp::dds_benchmarks ALIAS edgestamp_dds_benchmarks)
target_include_directories(edgestamp_dds_benchmarks
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/dds)
target_link_libraries(edgestamp_dds_benchmarks PUBLIC edgestamp::dds nlohmann_json::nlohmann_json)
edgestamp_set_warnings(edgestamp_dds_benchmarks)

# allocation_counter/: counts the process's heap allocations by replacing malloc, for
# edgestamp-bench (allocations per update) and test_realtime (none in update()). Built
# always: the tests link it with or without the benchmarks.
add_library(edgestamp_allocation_counter STATIC allocation_counter/allocation_counter.cpp)
target_include_directories(edgestamp_allocation_counter
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/allocation_counter)
edgestamp_set_warnings(edgestamp_allocation_counter)

# cost/: estimator cost per update (Google Benchmark).
if(EDGESTAMP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(edgestamp-bench cost/estimator_cost.cpp cost/wire_cost.cpp)
  target_link_libraries(edgestamp-bench PRIVATE edgestamp_strategies edgestamp::sim
                        edgestamp::dds edgestamp_allocation_counter benchmark::benchmark)
  target_include_directories(edgestamp-bench PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src
                             ${PROJECT_SOURCE_DIR}/plugin/internal
                             ${PROJECT_SOURCE_DIR}/runtime/dds/src)
  target_compile_definitions(edgestamp-bench PRIVATE
    EDGESTAMP_PLUGIN_PATH="$<TARGET_FILE:edgestamp_estimators>")
  add_dependencies(edgestamp-bench edgestamp_estimators)
  edgestamp_set_warnings(edgestamp-bench)
endif()
