# Embedding the edgestamp estimators in an application, built against an installed edgestamp
# the way a third-party project would: find_package and the exported targets, nothing else.
cmake_minimum_required(VERSION 3.25)
project(embed_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(edgestamp REQUIRED)

add_executable(embed_example main.cpp)
# edgestamp::core brings the plugin loader; the estimators themselves come from the plugin.
target_link_libraries(embed_example PRIVATE edgestamp::core)
# Default plugin when none is given on the command line: the one installed with the package.
target_compile_definitions(embed_example PRIVATE EDGESTAMP_PLUGIN_PATH="${edgestamp_PLUGIN}")
