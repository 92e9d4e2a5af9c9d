# Estimator cost per update (Google Benchmark). Measures and reports; never part of ctest.
add_executable(edgestamp-bench estimator_cost.cpp wire_cost.cpp allocation_counter.cpp)
target_link_libraries(edgestamp-bench PRIVATE edgestamp_strategies edgestamp_runtime
                      edgestamp_sim edgestamp_idl benchmark::benchmark)
target_include_directories(edgestamp-bench PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
target_compile_definitions(edgestamp-bench PRIVATE
  EDGESTAMP_PLUGIN_PATH="$<TARGET_FILE:edgestamp_estimators>")
add_dependencies(edgestamp-bench edgestamp_estimators)
edgestamp_set_warnings(edgestamp-bench)
