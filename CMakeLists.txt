cmake_minimum_required(VERSION 3.25)
project(edgestamp VERSION 0.1.0 DESCRIPTION "Encoder velocity and acceleration by time stamping"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The user-facing layout: build/bin/edgestamp, build/lib/libedgestamp_estimators.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(EDGESTAMP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EDGESTAMP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(EDGESTAMP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(EDGESTAMP_SANITIZE "" CACHE STRING
    "Sanitizers on every target: empty (none), address,undefined or thread")
set_property(CACHE EDGESTAMP_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")
option(EDGESTAMP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)

include(GNUInstallDirs)
include(cmake/EdgestampLayout.cmake)
include(cmake/EdgestampWarnings.cmake)
include(cmake/EdgestampSanitizers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

add_subdirectory(idl)
add_subdirectory(plugin)
add_subdirectory(runtime)
add_subdirectory(benchmarks)

if(EDGESTAMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EDGESTAMP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/EdgestampInstall.cmake)
# The target graph, for the layer check (docs/architecture.md, tests/architecture).
include(cmake/EdgestampTargetGraph.cmake)
