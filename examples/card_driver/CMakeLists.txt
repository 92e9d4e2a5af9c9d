# A third-party counter-card driver, built against the installed edgestamp package only:
#
#   cmake -S examples/card_driver -B build-card-driver -DCMAKE_PREFIX_PATH=<edgestamp prefix>
#   cmake --build build-card-driver
#   edgestamp run examples/card_driver/card.yaml --seconds 2 --monitor
cmake_minimum_required(VERSION 3.16)
project(edgestamp_card_driver_example CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(edgestamp REQUIRED)

# MODULE library, hidden visibility, only edgestamp_card_v1 exported (checked after the build).
edgestamp_add_card_driver(constant_speed_card SOURCES constant_speed_card.cpp)
target_compile_options(constant_speed_card PRIVATE -Wall -Wextra -Wpedantic -Wconversion)
