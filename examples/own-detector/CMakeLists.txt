# An out-of-tree project evaluating its own detector and descriptor with an
# installed featbench: cmake -S . -B build -DCMAKE_PREFIX_PATH=<featbench prefix>
cmake_minimum_required(VERSION 3.22)
project(own-detector LANGUAGES C CXX)

find_package(featbench 0.1 REQUIRED)

# 1. A user-owned main: the user's featbench binary, every subcommand.
add_executable(my-featbench main.cpp own_components.cpp)
target_link_libraries(my-featbench PRIVATE featbench::featbench)

# 2. The same components as a run-time plugin for the stock featbench.
featbench_add_plugin(own_plugin plugin.cpp own_components.cpp)
