# A third-party estimator plugin built against an installed edgestamp: find_package and the
# package's edgestamp_add_estimator_plugin(), nothing else (README.md).
cmake_minimum_required(VERSION 3.25)
project(my_estimator LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(edgestamp REQUIRED)

# MODULE library libmy_estimator.so: hidden visibility, only edgestamp_plugin_v2 exported
# (checked after every build), --no-undefined.
edgestamp_add_estimator_plugin(my_estimator SOURCES my_estimator.cpp)
target_compile_options(my_estimator PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion)
