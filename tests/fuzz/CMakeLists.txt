# libFuzzer targets (EDGESTAMP_FUZZ=ON, clang). cmake/EdgestampSanitizers.cmake has already put
# ASan + UBSan and coverage instrumentation on every target; only these link libFuzzer's main.
# ./scripts/fuzz configures build-fuzz, builds the `fuzz` target and runs each with its corpus.

# fuzz_add_target(name sources... LIBS libraries...)
function(fuzz_add_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBS")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${arg_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  edgestamp_set_warnings(${name})
  add_dependencies(fuzz ${name})
endfunction()

add_custom_target(fuzz)

# The strategies are linked directly (as tests/plugin does): their code is then in the fuzz
# binary, with its coverage, and a finding's stack needs no plugin symbols.
fuzz_add_target(fuzz_decoder_estimators fuzz_decoder_estimators.cpp
                LIBS edgestamp_strategies edgestamp_config)
target_include_directories(fuzz_decoder_estimators PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src
                           ${PROJECT_SOURCE_DIR}/plugin/internal)

fuzz_add_target(fuzz_yaml_config fuzz_yaml_config.cpp LIBS edgestamp_dds edgestamp_compare)

fuzz_add_target(fuzz_replay_csv fuzz_replay_csv.cpp
                LIBS edgestamp_strategies edgestamp_config)
target_include_directories(fuzz_replay_csv PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src
                           ${PROJECT_SOURCE_DIR}/plugin/internal)

# The estimator host loads the real plugin, as `edgestamp host` does.
fuzz_add_target(fuzz_event_batch_cdr fuzz_event_batch_cdr.cpp LIBS edgestamp_dds)
target_include_directories(fuzz_event_batch_cdr PRIVATE ${PROJECT_SOURCE_DIR}/runtime/dds/src)
target_compile_definitions(fuzz_event_batch_cdr PRIVATE
  EDGESTAMP_PLUGIN_PATH="$<TARGET_FILE:edgestamp_estimators>")
add_dependencies(fuzz_event_batch_cdr edgestamp_estimators)

# The frames' direct codec against fastddsgen's code.
fuzz_add_target(fuzz_frame_cdr fuzz_frame_cdr.cpp LIBS edgestamp_dds)
target_include_directories(fuzz_frame_cdr PRIVATE ${PROJECT_SOURCE_DIR}/runtime/dds/src)

# Writes the binary seeds (decoder streams, serialized batches) from the simulator into
# tests/fuzz/corpus/; run by hand after a wire or format change, and commit what it writes:
#   cmake --build build-fuzz --target fuzz_make_corpus && build-fuzz/bin/fuzz_make_corpus
add_executable(fuzz_make_corpus make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE edgestamp_dds edgestamp_sim)
target_compile_definitions(fuzz_make_corpus PRIVATE
  EDGESTAMP_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
edgestamp_set_warnings(fuzz_make_corpus)
