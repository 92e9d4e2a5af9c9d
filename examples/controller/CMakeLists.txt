# A DDS control stack that consumes edgestamp estimates, built against an installed edgestamp
# the way a third-party project would: find_package and the exported targets, nothing else.
cmake_minimum_required(VERSION 3.25)
project(controller_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# The wire types are the package's dds component, which brings Fast DDS 2.9 in.
find_package(edgestamp 0.1 REQUIRED COMPONENTS dds)
find_package(fastrtps REQUIRED)

add_executable(controller main.cpp)
# edgestamp::idl is the generated Estimate type and its Fast DDS type support; the status bits
# come from headers only (edgestamp::interface), no estimator code is linked. The DDS code is
# the application's own, so it links Fast DDS directly.
target_link_libraries(controller PRIVATE edgestamp::idl edgestamp::interface fastrtps fastcdr)
