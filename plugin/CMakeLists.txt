# The estimator library: the strategies, compiled once into a static library (linked directly
# by tests and benchmarks) and into the loadable plugin that exports one C entry point.

add_library(edgestamp_strategies STATIC
  src/auto_skip.cpp
  src/edge_error_pattern.cpp
  src/edge_calibration.cpp
  src/edge_kalman.cpp
  src/edge_time.cpp
  src/naive_difference.cpp
  src/parameters.cpp
  src/pll_tracker.cpp
  src/strategy_registry.cpp
  src/time_stamping.cpp
)
add_library(edgestamp::strategies ALIAS edgestamp_strategies)
target_include_directories(edgestamp_strategies
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
target_link_libraries(edgestamp_strategies PRIVATE edgestamp_skip_window Eigen3::Eigen)
set_target_properties(edgestamp_strategies PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
edgestamp_set_warnings(edgestamp_strategies)

# Internal headers shared with the simulated card (the paper's eq. (5) register file), never
# installed: linked privately, inside the build only.
add_library(edgestamp_skip_window INTERFACE)
target_include_directories(edgestamp_skip_window INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(edgestamp_skip_window INTERFACE edgestamp_interface)

# Header-only public interface (C ABI + C++ view of it), for hosts and third-party plugins.
add_library(edgestamp_interface INTERFACE)
add_library(edgestamp::interface ALIAS edgestamp_interface)
target_include_directories(edgestamp_interface INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The plugin, built by the kit third-party plugins use (cmake/EdgestampPluginKit.cmake): hidden
# visibility, a version script that makes the entry point the only exported symbol (whatever
# template instantiations the standard library would otherwise export), --no-undefined, and
# the post-build check of its dynamic symbols.
include(${PROJECT_SOURCE_DIR}/cmake/EdgestampPluginKit.cmake)
edgestamp_add_estimator_plugin(edgestamp_estimators SOURCES src/plugin_entry.cpp)
target_link_libraries(edgestamp_estimators PRIVATE edgestamp_strategies)
target_include_directories(edgestamp_estimators PRIVATE src)
target_compile_definitions(edgestamp_estimators PRIVATE
  EDGESTAMP_PLUGIN_VERSION="${PROJECT_VERSION}")
edgestamp_set_warnings(edgestamp_estimators)
