# Sanitizer and fuzzing builds (EDGESTAMP_SANITIZE, EDGESTAMP_FUZZ; both set in the top-level
# CMakeLists.txt). Included before any target is created: the flags are directory-wide, so every
# target we compile (libraries, the plugin, the CLI, tests, test fixtures, the generated wire
# types) is instrumented and linked with the same runtime. A sanitizer only sees what was
# compiled with it; libraries from Debian (Fast DDS, yaml-cpp, libstdc++) are not instrumented.
#
#   EDGESTAMP_SANITIZE=address,undefined   ASan + UBSan (any comma-separated subset of the two)
#   EDGESTAMP_SANITIZE=thread              TSan (cannot be combined with address)
#   EDGESTAMP_FUZZ=ON                      clang only: libFuzzer coverage on every target and the
#                                          fuzz targets in tests/fuzz; implies address,undefined
#                                          unless EDGESTAMP_SANITIZE says otherwise
#
# EDGESTAMP_SANITIZER_FLAGS is left set to the compile/link flags, for code built outside this
# project against it (the install test builds examples/ against the instrumented libraries).

set(EDGESTAMP_SANITIZER_FLAGS "")
set(_edgestamp_sanitizers "${EDGESTAMP_SANITIZE}")

if(EDGESTAMP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR
      "EDGESTAMP_FUZZ=ON needs clang (libFuzzer is part of clang's compiler-rt), but the C++ "
      "compiler is ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}. Configure a fresh build "
      "directory with -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 (Debian: "
      "apt-get install clang-14 libclang-rt-14-dev), or use ./scripts/fuzz, which does.")
  endif()
  if(_edgestamp_sanitizers STREQUAL "")
    # A fuzzer finds bad memory accesses and undefined behaviour only if they abort.
    set(_edgestamp_sanitizers "address,undefined")
  endif()
endif()

if(NOT _edgestamp_sanitizers STREQUAL "")
  string(REPLACE "," ";" _edgestamp_list "${_edgestamp_sanitizers}")
  foreach(sanitizer IN LISTS _edgestamp_list)
    if(NOT sanitizer MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "EDGESTAMP_SANITIZE=${EDGESTAMP_SANITIZE}: unknown sanitizer "
                          "'${sanitizer}'; use address,undefined or thread")
    endif()
  endforeach()
  if("thread" IN_LIST _edgestamp_list AND "address" IN_LIST _edgestamp_list)
    message(FATAL_ERROR "EDGESTAMP_SANITIZE=${_edgestamp_sanitizers}: ThreadSanitizer and "
                        "AddressSanitizer cannot be combined; use two build directories")
  endif()
  if(EDGESTAMP_FUZZ AND "thread" IN_LIST _edgestamp_list)
    message(FATAL_ERROR "EDGESTAMP_FUZZ=ON runs under address,undefined, not thread")
  endif()

  # Frame pointers give ASan/TSan complete stacks from their fast unwinder.
  list(APPEND EDGESTAMP_SANITIZER_FLAGS "-fsanitize=${_edgestamp_sanitizers}"
       -fno-omit-frame-pointer)
  if("undefined" IN_LIST _edgestamp_list)
    # UBSan otherwise prints and carries on: the test would pass. Every report must fail.
    # Except that UBSan honours suppressions only for recoverable checks, and one is needed:
    # Fast DDS's data-sharing loans are only 4-byte aligned (tests/sanitizers/ubsan.supp).
    # Alignment stays fatal through UBSAN_OPTIONS=halt_on_error=1, which scripts/test sets.
    list(APPEND EDGESTAMP_SANITIZER_FLAGS -fno-sanitize-recover=all -fsanitize-recover=alignment)
  endif()
  add_compile_options(${EDGESTAMP_SANITIZER_FLAGS})
  add_link_options(${EDGESTAMP_SANITIZER_FLAGS})
  message(STATUS "edgestamp: sanitizers ${_edgestamp_sanitizers} on every target")

  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # clang links the sanitizer runtime into executables only; a shared library leaves the
    # __asan_*/__ubsan_* symbols to the executable that loads it. The plugin links with
    # -Wl,--no-undefined (plugin/CMakeLists.txt), which would refuse that, so -z undefs
    # (the later option wins) lifts it for sanitizer builds only. gcc links libasan into
    # shared libraries, so there the plugin keeps its check.
    function(_edgestamp_allow_sanitizer_runtime_symbols)
      if(TARGET edgestamp_estimators)
        target_link_options(edgestamp_estimators PRIVATE -Wl,-z,undefs)
      endif()
    endfunction()
    cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR}
                   CALL _edgestamp_allow_sanitizer_runtime_symbols)
  endif()
endif()

if(EDGESTAMP_FUZZ)
  # Coverage instrumentation for everything; only the fuzz targets link libFuzzer itself
  # (-fsanitize=fuzzer, tests/fuzz/CMakeLists.txt), as it brings its own main().
  add_compile_options(-fsanitize=fuzzer-no-link)
  list(APPEND EDGESTAMP_SANITIZER_FLAGS -fsanitize=fuzzer-no-link)
endif()
